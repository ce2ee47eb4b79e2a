// The whole perception on real data, through the files `groundwork perceive` writes: the
// annotated image, the heatmap, scene.json with every documented field, and the base-frame cloud.
#include "perception/perception.h"
#include "preprocess/preprocess.h"
#include "sensors/pcd_input.h"
#include "sensors/scene_description.h"
#include "support/scratch.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace perceive_outputs_test {

using namespace gw;

class PerceiveOutputsTest : public QObject {
  Q_OBJECT

 private slots:
  void perception_of_the_mug_scene_writes_every_output() {
    auto frame = sensors::loadOrganizedPcd(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd"));
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter segmenter(segmentation::TabletopParams{}, segmentation::ObjectNaming{{{1, "mug", true}}});
    auto result = perception::runPerception(*frame, {}, segmenter, perception::PerceptionOptions{});
    QVERIFY2(result.ok(), result.error().c_str());
    const std::string dir = std::string(gw::test::scratchDir()) + "/mug";
    QVERIFY(perception::writePerceptionOutputs(*result, dir).ok());

    const cv::Mat annotated = cv::imread(dir + "/annotated.png");
    QCOMPARE(annotated.cols, 640);
    QCOMPARE(annotated.rows, 480);
    QVERIFY(cv::imread(dir + "/confidence.png").cols > 640);
    QVERIFY(std::filesystem::file_size(dir + "/cloud_base.pcd") > 1000);

    std::ifstream in(dir + "/scene.json");
    const nlohmann::json scene = nlohmann::json::parse(in);
    QCOMPARE(scene["weights"].size(), size_t(4));
    QCOMPARE(scene["objects"].size(), size_t(1));
    const auto& mug = scene["objects"][0];
    QCOMPARE(mug["name"].get<std::string>(), std::string("mug"));
    QVERIFY(mug["fragile"].get<bool>());
    for (const char* key : {"mask_pixels", "centroid_px", "marker_px", "marker_camera", "marker_base",
                            "confidence", "entropy", "candidates", "extent_base"})
      QVERIFY2(mug.contains(key), key);
    QCOMPARE(mug["candidates"].size(), size_t(4));
    for (const char* h : {"H1", "H2", "H3", "H4"}) QVERIFY(mug["entropy"].contains(h));
    QVERIFY(scene.contains("table_plane_base"));
    QCOMPARE(scene["cloud"].get<std::string>(), std::string("cloud_base.pcd"));
    for (const char* stage : {"segmentation", "confidence", "markers"}) QVERIFY(scene["timing_ms"].contains(stage));
    // The mug sits about 0.7 m in front of the camera.
    const double z = mug["marker_camera"][2].get<double>();
    QVERIFY(z > 0.6 && z < 0.85);
  }

  void redwood_sequence_uses_previous_frames_for_the_temporal_term() {
    // A scene file written here: five Redwood frames with their camera trajectory.
    const std::string dir = std::string(gw::test::scratchDir()) + "/redwood";
    std::filesystem::create_directories(dir);
    const std::string data = test::sharedData("redwood_livingroom");
    nlohmann::json seq = {{"rgb", nlohmann::json::array()}, {"depth", nlohmann::json::array()},
                          {"depth_scale", 1000}, {"intrinsics", data + "/camera_primesense.json"},
                          {"trajectory", data + "/trajectory.log"}, {"rate_hz", 30}};
    for (int i = 0; i < 5; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%05d", i);
      seq["rgb"].push_back(data + "/color/" + name + ".jpg");
      seq["depth"].push_back(data + "/depth/" + name + ".png");
    }
    std::ofstream(dir + "/scene.json") << nlohmann::json{{"sequence", seq}}.dump(2);
    auto scene = sensors::loadSceneDescription(dir + "/scene.json");
    QVERIFY2(scene.ok(), scene.error().c_str());
    auto source = sensors::makeFrameSource(*scene);
    std::vector<Frame> frames;
    for (int i = 0; i < source->frameCount(); ++i) {
      auto f = source->frame(i);
      QVERIFY2(f.ok(), f.error().c_str());
      frames.push_back(std::move(*f));
    }
    QCOMPARE(static_cast<int>(frames.size()), 5);
    const std::vector<const Frame*> history{&frames[0], &frames[1], &frames[2], &frames[3]};
    // The room is static: with the ground-truth poses, tracked points barely move; ignoring the
    // poses (every frame at the origin) they seem to move with the camera.
    std::vector<Frame> still = frames;
    for (auto& f : still) f.cameraToBase = Eigen::Isometry3d::Identity();
    const std::vector<const Frame*> stillHistory{&still[0], &still[1], &still[2], &still[3]};
    auto median = [](const cv::Mat& m) {
      std::vector<double> values;
      for (int v = 0; v < m.rows; v += 4)
        for (int u = 0; u < m.cols; u += 4)
          if (m.at<double>(v, u) >= 0) values.push_back(m.at<double>(v, u));
      std::sort(values.begin(), values.end());
      return std::make_pair(values.empty() ? -1.0 : values[values.size() / 2], values.size());
    };
    const auto [withPoses, tracked] = median(confidence::meanDisplacement(frames[4], history));
    const auto [withoutPoses, trackedStill] = median(confidence::meanDisplacement(still[4], stillHistory));
    QVERIFY(tracked > 5000 && trackedStill > 5000);
    QVERIFY2(withPoses < 0.008, qPrintable(QString::number(withPoses)));
    QVERIFY2(withoutPoses > 1.5 * withPoses, qPrintable(QString("%1 vs %2").arg(withoutPoses).arg(withPoses)));
    // And the confidence map of the last frame uses that history.
    const segmentation::Segmentation none = test::syntheticSegmentation(frames[4].width(), frames[4].height(), 0,
                                                          [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(frames[4], none, history, confidence::ConfidenceParams{});
    const confidence::ConfidenceMap single = confidence::computeConfidence(frames[4], none, {}, confidence::ConfidenceParams{});
    QVERIFY(confidence::maxAbsDifference(m.entropy[3], single.entropy[3]) > 0.1);
  }

  void depth_limits_that_remove_every_point_are_an_error() {
    auto frame = sensors::loadOrganizedPcd(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd"));
    QVERIFY(frame.ok());
    perception::PerceptionOptions options;
    options.maxDepthM = 0.06;
    segmentation::TabletopSegmenter segmenter;
    auto result = perception::runPerception(*frame, {}, segmenter, options);
    QVERIFY(!result.ok());
    QVERIFY2(result.error().find("no 3D point left") != std::string::npos, result.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(PerceiveOutputsTest)

}  // namespace perceive_outputs_test

#include "perceive_outputs_test.moc"
