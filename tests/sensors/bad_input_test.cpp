// Every bad sensor input gets an error naming the file and the problem, never a crash: missing,
// empty and truncated files, unknown formats, size mismatches, empty or depth-less data,
// malformed calibration and trajectories, and scene files with typos.
#include "sensors/intrinsics_io.h"
#include "sensors/lidar_input.h"
#include "sensors/pcd_input.h"
#include "sensors/rgbd_input.h"
#include "sensors/scene_description.h"
#include "sensors/trajectory.h"
#include "support/test_files.h"
#include "support/test_main.h"

#include <QtTest>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <sstream>

namespace bad_input_test {

using namespace gw;
using test::dataPath;
using test::tmpPath;
using test::writeBytes;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// calib.txt with one line replaced (or dropped when `replacement` is empty).
std::string calibWith(const std::string& key, const std::string& replacement) {
  std::istringstream in(readText(dataPath("kitti/000008/calib.txt")));
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) line = replacement;
    if (!line.empty()) out += line + "\n";
  }
  return out;
}

std::string scene(const nlohmann::json& j) { return j.dump(); }

nlohmann::json tumInput() {
  return {{"rgb", dataPath("tum/TUM_color.png")},
          {"depth", dataPath("tum/TUM_depth.png")},
          {"depth_scale", 5000},
          {"intrinsics", {525, 525, 319.5, 239.5}}};
}

template <typename PointT>
void savePcd(const std::string& name, const pcl::PointCloud<PointT>& cloud) {
  if (pcl::io::savePCDFileBinary(tmpPath(name), cloud) != 0)
    qFatal("cannot write %s", name.c_str());
}

void writePcdFiles() {
  const std::string milk = readText(dataPath("pcd/milk_cartoon_all_small_clorox.pcd"));
  const size_t dataLine = milk.find("DATA binary_compressed\n");
  writeBytes(tmpPath("header_only.pcd"), milk.substr(0, dataLine + 23));
  writeBytes(tmpPath("truncated.pcd"), milk.substr(0, 200000));
  // The compressed block's own size record claims 3 GB unpacked (PCL would allocate it).
  std::string unpacksTo3gb = milk;
  unpacksTo3gb.replace(dataLine + 23 + 4, 4, std::string("\x07\x20\x08\xbc", 4));
  writeBytes(tmpPath("unpacks_to_3gb.pcd"), unpacksTo3gb);
  writeBytes(tmpPath("empty_cloud.pcd"),
             "VERSION 0.7\nFIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
             "WIDTH 0\nHEIGHT 0\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  writeBytes(tmpPath("garbage.pcd"), "this is not a point cloud\n");
  // Issue 23: headers PCL reads differently from an exact-key, 1,000-line pre-check. A size of -4
  // wraps PCL's point step to 4 GB; FIELDS given twice makes PCL read field sizes it never kept.
  const std::string points = "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n";
  writeBytes(tmpPath("negative_size.pcd"), "FIELDS x y z rgb\nSIZE 4 4 4 -4\nTYPE F F F F\nCOUNT 1 1 1 1\n" + points);
  writeBytes(tmpPath("fields_twice.pcd"),
             "FIELDS x\nSIZE 4\nTYPE F\nFIELDS x y z rgb\nCOUNT 1 1 1 1\n" + points);
  writeBytes(tmpPath("heightx_lines.pcd"), std::string(5000, '\n') +
             "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTHS 640\nHEIGHTS 480\n"
             "POINTSS 307200\nDATA binary\n" + std::string(100, '\0'));
  writeBytes(tmpPath("ascii_header_only.pcd"),
             "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
             "WIDTH 64\nHEIGHT 48\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3072\nDATA ascii\n");
  pcl::PointCloud<pcl::PointXYZRGB> line(100, 1);
  for (auto& p : line) p.x = p.y = 0.1f, p.z = 1.0f;
  savePcd("unorganized.pcd", line);
  pcl::PointCloud<pcl::PointXYZ> grey(20, 10);
  for (auto& p : grey) p.x = p.y = 0.1f, p.z = 1.0f;
  savePcd("no_colour.pcd", grey);
  pcl::PointCloud<pcl::PointXYZRGBA> sparse(20, 10);
  for (size_t i = 0; i < sparse.size(); ++i) {
    auto& p = sparse[i];
    p.x = p.y = p.z = i < 50 ? 1.0f : std::nanf("");
  }
  savePcd("few_points.pcd", sparse);
}

void writeImageFiles() {
  cv::Mat depth16 = cv::imread(dataPath("tum/TUM_depth.png"), cv::IMREAD_ANYDEPTH);
  cv::Mat small(240, 320, CV_16U, cv::Scalar(1000));
  cv::imwrite(tmpPath("small_depth.png"), small);
  cv::imwrite(tmpPath("zero_depth.png"), cv::Mat(480, 640, CV_16U, cv::Scalar(0)));
  cv::imwrite(tmpPath("nan_depth.tiff"), cv::Mat(480, 640, CV_32F, cv::Scalar(std::nanf(""))));
  cv::imwrite(tmpPath("eight_bit_depth.png"), cv::Mat(480, 640, CV_8U, cv::Scalar(9)));
  test::copyPrefix(dataPath("tum/TUM_depth.png"), tmpPath("truncated_depth.png"), 3000);
  writeBytes(tmpPath("not_an_image.png"), "plain text, not a PNG\n");
}

void writeLidarFiles() {
  test::copyPrefix(dataPath("kitti/000008/velodyne.bin"), tmpPath("truncated.bin"), 1000);
  writeBytes(tmpPath("empty.bin"), "");
  writeBytes(tmpPath("scan.xyz"), "1 2 3\n");
  writeBytes(tmpPath("garbage.ply"), "ply\nformat nonsense\n");
  writeBytes(tmpPath("huge_count.ply"),
             "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
             "property float x\nproperty float y\nproperty float z\nend_header\n0123456789ab");
  writeBytes(tmpPath("calib_missing_key.txt"), calibWith("P2", ""));
  writeBytes(tmpPath("calib_wrong_count.txt"), calibWith("R0_rect", "R0_rect: 1 0 0 0 1 0 0 0"));
  writeBytes(tmpPath("calib_nan.txt"),
             calibWith("Tr_velo_to_cam", "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 nan 1 0 0 0"));
  writeBytes(tmpPath("calib_word.txt"), calibWith("P2", "P2: 721 0 609 44 0 721 abc 0 0 0 1 0"));
  writeBytes(tmpPath("calib_skew.txt"), calibWith("P2", "P2: 721 5 609 44 0 721 172 0 0 0 1 0"));
}

void writeSceneFiles() {
  const std::string traj = readText(dataPath("redwood_livingroom/trajectory.log"));
  size_t cut = 0;
  for (int lines = 0; lines < 5; ++lines) cut = traj.find('\n', cut) + 1;
  writeBytes(tmpPath("one_pose.log"), traj.substr(0, cut));
  writeBytes(tmpPath("four_lines.log"), traj.substr(0, traj.rfind('\n', cut - 2) + 1));
  writeBytes(tmpPath("bad_intrinsics.json"), R"({"width": 640, "height": 480,
      "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 319.5, 239.5]})");
  writeBytes(tmpPath("scene_unknown_key.json"), scene({{"inptu", tumInput()}}));
  nlohmann::json typo = tumInput();
  typo["depht_scale"] = 5000;
  writeBytes(tmpPath("scene_nested_typo.json"), scene({{"input", typo}}));
  writeBytes(tmpPath("scene_not_json.json"), "{\"input\": {\"pcd\": \"a.pcd\"");
  writeBytes(tmpPath("scene_both.json"),
             scene({{"input", tumInput()}, {"sequence", {{"rgb", {"a.png"}}}}}));
  writeBytes(tmpPath("scene_missing_file.json"), scene({{"input", {{"pcd", "nowhere.pcd"}}}}));
  writeBytes(tmpPath("scene_bad_pose.json"),
             scene({{"camera_to_base", {{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}},
                    {"input", tumInput()}}));
  nlohmann::json seq = {{"rgb",
                         {dataPath("redwood_livingroom/color/00000.jpg"),
                          dataPath("redwood_livingroom/color/00001.jpg")}},
                        {"depth",
                         {dataPath("redwood_livingroom/depth/00000.png"),
                          dataPath("redwood_livingroom/depth/00001.png")}},
                        {"depth_scale", 1000},
                        {"intrinsics", {525, 525, 319.5, 239.5}},
                        {"trajectory", tmpPath("one_pose.log")}};
  writeBytes(tmpPath("scene_short_trajectory.json"), scene({{"sequence", seq}}));
  writeBytes(tmpPath("scene_twice_labelled.json"),
             scene({{"input", tumInput()},
                    {"objects", {{{"label", 1}, {"name", "a"}}, {{"label", 1}, {"name", "b"}}}}}));
}

// Runs one loader by name; the rows below pick it.
std::string errorOf(const QString& loader, const std::string& a, const std::string& b) {
  Intrinsics K;
  K.fx = K.fy = 525, K.cx = 319.5, K.cy = 239.5;
  if (loader == "pcd") return sensors::loadOrganizedPcd(a).error();
  if (loader == "rgbd") return sensors::loadRgbd(a, b, 5000, K).error();
  if (loader == "lidar") return sensors::loadLidarScan(a).error();
  if (loader == "kitti_calib") return sensors::loadKittiCalib(a).error();
  if (loader == "lidar_camera") {
    auto calib = sensors::loadKittiCalib(dataPath("kitti/000008/calib.txt"));
    return calib ? sensors::loadLidarCamera(a, b, *calib).error() : calib.error();
  }
  if (loader == "scene") return sensors::loadSceneDescription(a).error();
  if (loader == "intrinsics_json") return sensors::loadIntrinsicsJson(a).error();
  if (loader == "trajectory") return sensors::loadTrajectoryLog(a).error();
  return "unknown loader in the test table";
}

// The table: loader, its file argument(s), the file the message must name, the problem.
void row(const char* name, const char* loader, const std::string& first, const std::string& second,
         const std::string& named, const char* problem) {
  QTest::newRow(name) << loader << QString::fromStdString(first) << QString::fromStdString(second)
                      << QString::fromStdString(named) << problem;
}

const std::string kRgb = dataPath("tum/TUM_color.png"), kDepth = dataPath("tum/TUM_depth.png");
const std::string kImage = dataPath("kitti/000008/image_2.png");
const std::string kBin = dataPath("kitti/000008/velodyne.bin");

std::string missing(const char* extension) { return tmpPath("does_not_exist") + extension; }

void addPcdRows() {
  row("pcd_missing", "pcd", missing(".pcd"), "", missing(".pcd"), "no such file");
  row("pcd_header_without_data", "pcd", tmpPath("header_only.pcd"), "", tmpPath("header_only.pcd"),
      "cannot read the point data");
  row("pcd_ascii_header_without_data", "pcd", tmpPath("ascii_header_only.pcd"), "",
      tmpPath("ascii_header_only.pcd"), "cannot read the point data");
  row("pcd_truncated", "pcd", tmpPath("truncated.pcd"), "", tmpPath("truncated.pcd"),
      "truncated or corrupt");
  row("pcd_compressed_block_claims_3gb", "pcd", tmpPath("unpacks_to_3gb.pcd"), "",
      tmpPath("unpacks_to_3gb.pcd"), "binary_compressed data unpacks to 3154649095 bytes");
  row("pcd_not_a_pcd", "pcd", tmpPath("garbage.pcd"), "", tmpPath("garbage.pcd"),
      "not a readable PCD file");
  row("pcd_negative_field_size", "pcd", tmpPath("negative_size.pcd"), "", tmpPath("negative_size.pcd"),
      "PCD header gives a field the size -4");
  row("pcd_fields_twice", "pcd", tmpPath("fields_twice.pcd"), "", tmpPath("fields_twice.pcd"),
      "PCD header gives FIELDS twice");
  row("pcd_prefixed_keys_after_5000_blank_lines", "pcd", tmpPath("heightx_lines.pcd"), "",
      tmpPath("heightx_lines.pcd"), "the header declares 4915200 bytes of points, more than the 100 bytes");
  row("pcd_empty_cloud", "pcd", tmpPath("empty_cloud.pcd"), "", tmpPath("empty_cloud.pcd"),
      "empty cloud");
  row("pcd_unorganized", "pcd", tmpPath("unorganized.pcd"), "", tmpPath("unorganized.pcd"),
      "not organized");
  row("pcd_without_colour", "pcd", tmpPath("no_colour.pcd"), "", tmpPath("no_colour.pcd"),
      "no rgb or rgba field");
  row("pcd_too_few_points", "pcd", tmpPath("few_points.pcd"), "", tmpPath("few_points.pcd"),
      "only 50 points have depth");
}

void addImageRows() {
  row("rgb_missing", "rgbd", missing(".png"), kDepth, missing(".png"), "no such file");
  row("depth_missing", "rgbd", kRgb, missing(".png"), missing(".png"), "no such file");
  row("rgb_depth_size_mismatch", "rgbd", kRgb, tmpPath("small_depth.png"),
      tmpPath("small_depth.png"), "sizes must match");
  row("depth_all_zero", "rgbd", kRgb, tmpPath("zero_depth.png"), tmpPath("zero_depth.png"),
      "every pixel is 0");
  row("depth_all_nan", "rgbd", kRgb, tmpPath("nan_depth.tiff"), tmpPath("nan_depth.tiff"),
      "every pixel is NaN");
  row("depth_eight_bit", "rgbd", kRgb, tmpPath("eight_bit_depth.png"),
      tmpPath("eight_bit_depth.png"), "must be 16-bit");
  row("depth_truncated", "rgbd", kRgb, tmpPath("truncated_depth.png"),
      tmpPath("truncated_depth.png"), "cannot decode");
  row("rgb_not_an_image", "rgbd", tmpPath("not_an_image.png"), kDepth, tmpPath("not_an_image.png"),
      "cannot decode as an image");
}

void addLidarRows() {
  row("bin_truncated", "lidar", tmpPath("truncated.bin"), "", tmpPath("truncated.bin"),
      "truncated");
  row("bin_empty", "lidar", tmpPath("empty.bin"), "", tmpPath("empty.bin"), "file is empty");
  row("bin_missing", "lidar", missing(".bin"), "", missing(".bin"), "no such file");
  row("lidar_unknown_extension", "lidar", tmpPath("scan.xyz"), "", tmpPath("scan.xyz"),
      "unknown LiDAR format '.xyz'");
  row("ply_garbage", "lidar", tmpPath("garbage.ply"), "", tmpPath("garbage.ply"),
      "not a readable PLY file");
  row("ply_vertex_count_beyond_file", "lidar", tmpPath("huge_count.ply"), "",
      tmpPath("huge_count.ply"), "more than the file can hold");
  row("lidar_image_missing", "lidar_camera", missing(".png"), kBin, missing(".png"),
      "no such file");
  row("lidar_scan_truncated", "lidar_camera", kImage, tmpPath("truncated.bin"),
      tmpPath("truncated.bin"), "truncated");
  row("calib_missing", "kitti_calib", missing(".txt"), "", missing(".txt"), "no such file");
  row("calib_missing_key", "kitti_calib", tmpPath("calib_missing_key.txt"), "",
      tmpPath("calib_missing_key.txt"), "missing key 'P2'");
  row("calib_wrong_count", "kitti_calib", tmpPath("calib_wrong_count.txt"), "",
      tmpPath("calib_wrong_count.txt"), "key 'R0_rect' has 8 numbers, expected 9");
  row("calib_nan", "kitti_calib", tmpPath("calib_nan.txt"), "", tmpPath("calib_nan.txt"),
      "key 'Tr_velo_to_cam' holds a non-finite value");
  row("calib_not_a_number", "kitti_calib", tmpPath("calib_word.txt"), "", tmpPath("calib_word.txt"),
      "key 'P2': 'abc' is not a number");
  row("calib_skewed_P2", "kitti_calib", tmpPath("calib_skew.txt"), "", tmpPath("calib_skew.txt"),
      "not a pinhole projection without skew");
}

void addSceneRows() {
  row("intrinsics_json_short_matrix", "intrinsics_json", tmpPath("bad_intrinsics.json"), "",
      tmpPath("bad_intrinsics.json"), "array of 9 numbers");
  row("trajectory_truncated", "trajectory", tmpPath("four_lines.log"), "",
      tmpPath("four_lines.log"), "truncated");
  row("scene_missing", "scene", missing(".json"), "", missing(".json"), "no such file");
  row("scene_unknown_key", "scene", tmpPath("scene_unknown_key.json"), "",
      tmpPath("scene_unknown_key.json"), "unknown key 'inptu'");
  row("scene_unknown_nested_key", "scene", tmpPath("scene_nested_typo.json"), "",
      tmpPath("scene_nested_typo.json"), "'input': unknown key 'depht_scale'");
  row("scene_not_json", "scene", tmpPath("scene_not_json.json"), "", tmpPath("scene_not_json.json"),
      "not valid JSON");
  row("scene_input_and_sequence", "scene", tmpPath("scene_both.json"), "",
      tmpPath("scene_both.json"), "exactly one of 'input' and 'sequence'");
  row("scene_names_a_missing_file", "scene", tmpPath("scene_missing_file.json"), "",
      tmpPath("nowhere.pcd"), "'input.pcd'");
  row("scene_pose_not_rigid", "scene", tmpPath("scene_bad_pose.json"), "",
      tmpPath("scene_bad_pose.json"), "camera_to_base: the rotation part is not a rotation");
  row("scene_trajectory_too_short", "scene", tmpPath("scene_short_trajectory.json"), "",
      tmpPath("one_pose.log"), "has 1 poses for 2 frames");
  row("scene_label_twice", "scene", tmpPath("scene_twice_labelled.json"), "",
      tmpPath("scene_twice_labelled.json"), "label 1 appears twice");
}

}  // namespace

class BadInputTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    writePcdFiles();
    writeImageFiles();
    writeLidarFiles();
    writeSceneFiles();
  }

  void bad_input_is_an_error_naming_the_file_and_the_problem_data() {
    QTest::addColumn<QString>("loader");
    QTest::addColumn<QString>("first");
    QTest::addColumn<QString>("second");
    QTest::addColumn<QString>("named");  // the file the message must name
    QTest::addColumn<QString>("problem");
    addPcdRows();
    addImageRows();
    addLidarRows();
    addSceneRows();
  }
  void bad_input_is_an_error_naming_the_file_and_the_problem() {
    QFETCH(QString, loader);
    QFETCH(QString, first);
    QFETCH(QString, second);
    QFETCH(QString, named);
    QFETCH(QString, problem);
    const QString error =
        QString::fromStdString(errorOf(loader, first.toStdString(), second.toStdString()));
    QVERIFY2(!error.isEmpty(), "the loader accepted bad input");
    if (qEnvironmentVariableIsSet("GW_SHOW_ERRORS")) qInfo("%s", qPrintable(error));
    QVERIFY2(error.contains(named), qPrintable("does not name " + named + ": " + error));
    QVERIFY2(error.contains(problem), qPrintable("does not say '" + problem + "': " + error));
  }
};

GW_TEST_APPLESS_MAIN(BadInputTest)

}  // namespace bad_input_test

#include "bad_input_test.moc"
