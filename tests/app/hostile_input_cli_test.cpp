// Issue 23, rows 2 to 7: hostile inputs given to the groundwork executable as an operator would
// give them. Each run must end with a clean error (exit 1 or 2, the reason in its message), within
// 30 s and 1 GB of memory: a scene nested a million deep to verify, approve and ask; an object
// name and a step description cut at their limit inside an accented letter; a PCD whose header
// follows 1,000 blank lines or spells WIDTHX / POINTSX; a PLY with 10,000 comments before a
// 170-million-vertex header; the sample bag with its first message's data length set to
// 0xF0000000. Also --valid-for 1.9, which was cut to 1 s; and every hostile image of
// fuzz/regressions/image_decode (a small file whose header declares a huge frame, of each format
// imgcodecs opens) as perceive's colour image and as a mask in a mask folder. Each child runs under
// fork/exec so that its peak memory (ru_maxrss) is measured.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QElapsedTimer>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace hostile_input_cli_test {

namespace {

using gw::test::sourcePath;
using gw::test::tmpPath;

struct Measured {
  int exitCode = -1;  // -1: killed by a signal or past the limit
  int signal = 0;
  long maxRssMb = 0;
  double seconds = 0;
  std::string err;
};

// groundwork with `args`, stderr captured, killed after `limitS` seconds.
Measured run(const QStringList& args, int limitS = 30) {
  Measured m;
  const std::string errFile = tmpPath("stderr.txt").toStdString();
  std::vector<std::string> argv = {GW_GROUNDWORK_BIN};
  for (const QString& a : args) argv.push_back(a.toStdString());
  QElapsedTimer clock;
  clock.start();
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* err = std::freopen(errFile.c_str(), "w", stderr);
    (void)err;
    std::vector<char*> raw;
    for (auto& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    execv(raw[0], raw.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  bool killed = false;
  for (;;) {
    const pid_t done = wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    if (!killed && clock.elapsed() > limitS * 1000) {
      kill(pid, SIGKILL);
      killed = true;
    }
    usleep(20000);
  }
  m.seconds = clock.elapsed() / 1000.0;
  m.maxRssMb = usage.ru_maxrss / 1024;
  if (WIFEXITED(status) && !killed) m.exitCode = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) m.signal = WTERMSIG(status);
  std::ifstream in(errFile);
  std::stringstream s;
  s << in.rdbuf();
  m.err = s.str();
  return m;
}

std::string describe(const Measured& m) {
  return "exit " + std::to_string(m.exitCode) + ", signal " + std::to_string(m.signal) + ", " +
         std::to_string(m.maxRssMb) + " MB, " + std::to_string(m.seconds) + " s, stderr: " + m.err.substr(0, 600);
}

// The clean refusal every row asks for.
void expectCleanError(const Measured& m, const char* reason) {
  qInfo("%s", describe(m).c_str());
  QVERIFY2(m.exitCode == 1 || m.exitCode == 2, describe(m).c_str());
  QVERIFY2(m.err.find(reason) != std::string::npos, (std::string("no '") + reason + "' in: " + describe(m)).c_str());
  QVERIFY2(m.seconds < 30, describe(m).c_str());
  QVERIFY2(m.maxRssMb < 1024, describe(m).c_str());
}

std::string readText(const QString& path) {
  std::ifstream in(path.toStdString(), std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeText(const QString& path, const std::string& text) {
  std::ofstream(path.toStdString(), std::ios::binary) << text;
}

const char* kTask = "pick up the mug and place it at [0.4, 0.2, 0.1]";

}  // namespace

class HostileInputCliTest : public QObject {
  Q_OBJECT
  QString dir_, scene_, plan_;

 private slots:
  void initTestCase() {
    dir_ = tmpPath("hostile");
    QDir(dir_).removeRecursively();
    QDir().mkpath(dir_);
    auto r = gw::test::groundwork({"perceive", "--scene", sourcePath("resources/samples/mug_scene.json"), "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    scene_ = dir_ + "/scene.json";
    r = gw::test::groundwork({"plan", "--scene", scene_, "--image", dir_ + "/annotated.png", "--task", kTask,
                              "--backend", "offline", "--no-archive", "--record", dir_ + "/calls.json", "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    plan_ = dir_ + "/session.json";
  }

  // Row 2: was SIGSEGV (no depth limit, the tree copied recursively).
  void a_scene_nested_a_million_deep_is_refused_by_verify_approve_and_ask() {
    // An object, as a scene is, with a field nested a million deep (2 MB).
    const QString deep = dir_ + "/deep_scene.json";
    writeText(deep, "{\"name\": \"x\", \"extra\": " + std::string(999990, '[') + std::string(999990, ']') + "}");
    expectCleanError(run({"verify", "--plan", plan_, "--scene", deep, "--task", kTask}), "nested more than");
    expectCleanError(run({"approve", "--plan", plan_, "--scene", deep, "--operator", "alice", "--out", dir_ + "/a.json",
                          "--config-dir", dir_ + "/config"}),
                     "nested more than");
    expectCleanError(run({"ask", "--scene", deep, "--task", kTask, "--backend", "offline", "--out", dir_ + "/ask.json"}),
                     "nested more than");
  }

  // Row 3: was SIGABRT (the name cut at 200 bytes inside the letter, then nlohmann's dump threw).
  void an_object_name_cut_inside_an_accented_letter_is_cut_before_it() {
    nlohmann::json scene = nlohmann::json::parse(readText(scene_));
    QVERIFY(scene.contains("objects") && scene["objects"].is_array() && !scene["objects"].empty());
    const std::string name = std::string(199, 'a') + "\xc3\xa9";
    scene["objects"][0]["name"] = name;
    const QString named = dir_ + "/long_name_scene.json";
    writeText(named, scene.dump(2));
    const Measured verify = run({"verify", "--plan", plan_, "--scene", named, "--task", kTask});
    qInfo("%s", describe(verify).c_str());
    QVERIFY2(verify.exitCode == 0 || verify.exitCode == 1, describe(verify).c_str());
    QCOMPARE(verify.signal, 0);
    const QString out = dir_ + "/long_name_plan";
    const Measured plan = run({"plan", "--scene", named, "--image", dir_ + "/annotated.png", "--task", kTask,
                               "--backend", "offline", "--archive", dir_ + "/archive.sqlite", "--out", out});
    qInfo("%s", describe(plan).c_str());
    QCOMPARE(plan.signal, 0);
    QVERIFY2(plan.exitCode == 0 || plan.exitCode == 1, describe(plan).c_str());
    QVERIFY2(QFile::exists(out + "/session.json"), describe(plan).c_str());
  }

  // Row 4: `plan` aborted after archiving the iteration and never wrote session.json.
  void a_step_description_cut_inside_an_accented_letter_is_cut_before_it() {
    nlohmann::json calls = nlohmann::json::parse(readText(dir_ + "/calls.json"));
    QVERIFY(calls.contains("calls") && !calls["calls"].empty());
    auto& parsed = calls["calls"][0]["parsed"];
    QVERIFY2(parsed.contains("task_steps") && !parsed["task_steps"].empty(), parsed.dump().c_str());
    parsed["task_steps"][0]["description"] = std::string(3999, 'a') + "\xc3\xa9";
    calls["calls"][0]["raw"] = parsed.dump();
    writeText(dir_ + "/calls_long.json", calls.dump(1));
    const QString out = dir_ + "/long_description_plan";
    const Measured m = run({"plan", "--scene", scene_, "--image", dir_ + "/annotated.png", "--task", kTask,
                            "--backend", "replay", "--replay", dir_ + "/calls_long.json",
                            "--archive", dir_ + "/archive.sqlite", "--out", out});
    qInfo("%s", describe(m).c_str());
    QCOMPARE(m.signal, 0);
    QVERIFY2(m.exitCode == 0 || m.exitCode == 1, describe(m).c_str());
    const std::string session = readText(out + "/session.json");
    QVERIFY2(!session.empty(), describe(m).c_str());
    QVERIFY2(session.find(std::string(3999, 'a')) != std::string::npos, "the description was not kept up to the letter");
  }

  // Row 5: refused only after 4 GB and 10 s (the pre-check read 1,000 lines and exact keys).
  void a_pcd_header_after_blank_lines_or_with_misspelt_keys_is_refused_before_pcl_allocates() {
    const std::string fields = "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n";
    const std::string tail = "VIEWPOINT 0 0 0 1 0 0 0\n";
    const std::string body = "DATA binary\n" + std::string(64, '\0');
    // 268435455 points of 16 bytes: 4 GB, just under PCL's 32-bit product.
    const std::pair<const char*, std::string> files[] = {
        {"blank_lines.pcd", std::string(1000, '\n') + fields + "WIDTH 268435455\nHEIGHT 1\n" + tail +
                                "POINTS 268435455\n" + body},
        {"widthx.pcd", fields + "WIDTHX 268435455\nHEIGHT 1\n" + tail + "POINTSX 268435455\n" + body},
    };
    for (const auto& [name, bytes] : files) {
      const QString path = dir_ + "/" + name;
      writeText(path, bytes);
      expectCleanError(run({"perceive", "--pcd", path, "--out", dir_ + "/pcd_out"}), "cannot read the point data");
    }
  }

  // Row 6: refused only after 2.1 GB (the pre-check read 10,000 lines).
  void a_ply_with_ten_thousand_comments_before_a_huge_vertex_count_is_refused_first() {
    std::string ply = "ply\nformat binary_little_endian 1.0\n";
    for (int i = 0; i < 10000; ++i) ply += "comment line " + std::to_string(i) + "\n";
    ply += "element vertex 170000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    ply += std::string(120, '\0');
    const QString path = dir_ + "/comments.ply";
    writeText(path, ply);
    expectCleanError(run({"perceive", "--lidar", path, "--image", gw::test::dataPath("kitti/000008/image_2.png"),
                          "--kitti-calib", gw::test::dataPath("kitti/000008/calib.txt"), "--out", dir_ + "/ply_out"}),
                     "more than the");
  }

  // Images: imgcodecs believes a header's frame size and allocates it first (a 694-byte JPEG cost
  // 3.17 GB); each committed hostile image is refused by its header, as a colour image and a mask.
  void every_hostile_image_is_refused_by_its_header_as_a_colour_image_and_a_mask() {
    const QDir regressions(sourcePath("fuzz/regressions/image_decode"));
    const QStringList files = regressions.entryList(QDir::Files);
    QVERIFY2(files.size() >= 30, qPrintable(files.join(", ")));
    long worstMb = 0;
    double worstS = 0;
    for (const QString& name : files) {
      const std::string bytes = readText(regressions.filePath(name)).substr(1);  // the fuzz harness's first byte
      const QString image = dir_ + "/" + name;
      writeText(image, bytes);
      const Measured m = run({"perceive", "--rgb", image, "--depth", gw::test::dataPath("tum/TUM_depth.png"), "--depth-scale",
                              "5000", "--intrinsics", "525,525,319.5,239.5", "--out", dir_ + "/image_out"});
      const bool said = m.err.find("broken image") != std::string::npos || m.err.find("not a format Groundwork reads") != std::string::npos ||
                        m.err.find(": not read") != std::string::npos;
      QVERIFY2(said && m.err.find(image.toStdString()) != std::string::npos, describe(m).c_str());
      expectCleanError(m, image.toStdString().c_str());
      worstMb = std::max(worstMb, m.maxRssMb), worstS = std::max(worstS, m.seconds);
    }
    qInfo("%lld images refused: at most %ld MB and %.2f s each", static_cast<long long>(files.size()), worstMb, worstS);
    // A mask folder holding one of them (a PNG by its name, a TIFF by its bytes).
    const QString masks = dir_ + "/masks";
    QDir().mkpath(masks);
    writeText(masks + "/mug.png", readText(regressions.filePath("tiff_declares_huge_frame.bin")).substr(1));
    expectCleanError(run({"perceive", "--pcd", gw::test::dataPath("pcd/table_scene_mug_stereo_textured.pcd"), "--masks",
                          masks, "--out", dir_ + "/mask_out"}),
                     "mug.png: broken image: its TIFF header declares 32000 x 32000 pixels");
  }

  // "Also seen in the code": --valid-for 1.9 gave an approval valid for 1 s.
  void a_fractional_validity_is_refused_not_cut() {
    const Measured fraction = run({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "alice",
                                   "--valid-for", "1.9", "--out", dir_ + "/approval_fraction.json", "--config-dir",
                                   dir_ + "/config"});
    qInfo("%s", describe(fraction).c_str());
    QCOMPARE(fraction.exitCode, 2);
    QVERIFY2(fraction.err.find("--valid-for takes whole seconds, not 1.9") != std::string::npos, fraction.err.c_str());
    QVERIFY(!QFile::exists(dir_ + "/approval_fraction.json"));
    const Measured whole = run({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "alice",
                                "--valid-for", "2", "--out", dir_ + "/approval_whole.json", "--config-dir", dir_ + "/config"});
    QVERIFY2(whole.exitCode == 0, describe(whole).c_str());
  }

  // Row 7: 4 GB, then SIGSEGV.
  void the_sample_bag_with_a_huge_first_message_length_is_refused_on_open() {
    std::string bag = readText(sourcePath("resources/samples/redwood_livingroom.bag"));
    QVERIFY(bag.rfind("#ROSBAG V2.0\n", 0) == 0);
    auto u32 = [&](std::size_t at) {
      std::uint32_t v;
      std::memcpy(&v, bag.data() + at, 4);
      return v;
    };
    auto op = [&](std::size_t at) {  // the op field of the record at `at`
      const std::uint32_t headerLength = u32(at);
      for (std::size_t p = at + 4; p < at + 4 + headerLength;) {
        const std::uint32_t n = u32(p);
        if (bag.compare(p + 4, 3, "op=") == 0) return int(std::uint8_t(bag[p + 7]));
        p += 4 + n;
      }
      return -1;
    };
    auto dataLengthAt = [&](std::size_t at) { return at + 4 + u32(at); };
    // The first chunk's first message record.
    std::size_t at = 13, messageLength = 0;
    while (at < bag.size() && op(at) != 0x05) at = dataLengthAt(at) + 4 + u32(dataLengthAt(at));
    QVERIFY(at < bag.size());
    const std::size_t chunkData = dataLengthAt(at) + 4, chunkEnd = chunkData + u32(dataLengthAt(at));
    for (std::size_t r = chunkData; r < chunkEnd; r = dataLengthAt(r) + 4 + u32(dataLengthAt(r)))
      if (op(r) == 0x02) {
        messageLength = dataLengthAt(r);
        break;
      }
    QVERIFY(messageLength != 0);
    const std::uint32_t huge = 0xF0000000u;
    std::memcpy(bag.data() + messageLength, &huge, 4);
    const QString path = dir_ + "/huge_message.bag";
    writeText(path, bag);
    expectCleanError(run({"perceive", "--bag", path, "--out", dir_ + "/bag_out"}), "4026531840 bytes of data");
  }
};

GW_TEST_GUILESS_MAIN(HostileInputCliTest)

}  // namespace hostile_input_cli_test

#include "hostile_input_cli_test.moc"
