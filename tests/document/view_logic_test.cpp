// What the views are computed from, without drawing: the 3D view's path (move_to targets, step
// numbers, gripper state, flagged segments) and sampled cloud, the dialogue log built from loop
// events and from a recorded run, and how dropped or chosen paths are classified.
#include "document/dialogue_log.h"
#include "document/input_source.h"
#include "document/scene_geometry.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <algorithm>
#include <array>
#include <cmath>

namespace view_logic_test {

using namespace gw;
using nlohmann::json;

namespace {

QString sampleScene() { return QStringLiteral(GW_SOURCE_DIR "/resources/samples/mug_scene.json"); }
QString dataFile(const char* relative) { return QStringLiteral(GW_DATA_DIR "/") + QString::fromUtf8(relative); }

plan::Plan planOf(const std::vector<std::string>& actions) {
  plan::Plan p;
  for (std::size_t i = 0; i < actions.size(); ++i)
    p.steps.push_back({std::to_string(i + 1), "", actions[i], plan::parseAction(actions[i])});
  return p;
}

loop::LoopEvent loopEvent(loop::LoopEventType type, int iteration, json data) {
  return loop::LoopEvent{type, iteration, "iteration", std::move(data)};
}

}  // namespace

class ViewLogicTest : public QObject {
  Q_OBJECT

 private slots:
  void the_path_runs_through_move_to_targets_with_gripper_states();
  void path_segments_the_verifier_flags_are_marked();
  void the_cloud_is_sampled_to_its_bound_in_the_base_frame();
  void height_and_confidence_colour_points_along_the_scale();
  void the_dialogue_log_follows_loop_events();
  void the_dialogue_log_reads_a_recorded_run_and_refuses_garbage_data();
  void the_dialogue_log_reads_a_recorded_run_and_refuses_garbage();
  void classifies_inputs_data();
  void classifies_inputs();
};

void ViewLogicTest::the_path_runs_through_move_to_targets_with_gripper_states() {
  document::PlanDraft d;
  d.load(planOf({"move_to([0.4, 0.1, 0.2])", "move_to([0.4, 0.1, 0.05])", "grasp('mug')", "move_to([0.4, 0.1, 0.2])",
                 "rotate(90)", "move_to([0.3, 0.2, 0.2])", "release()", "move_to([0.3, 0.2, 0.3])", "nonsense("}),
         1);
  const auto path = document::planPath(d);
  QCOMPARE(path.size(), std::size_t(5));
  const std::vector<std::size_t> rows = {0, 1, 3, 5, 7};
  const std::vector<bool> closed = {false, false, true, true, false};
  for (std::size_t i = 0; i < path.size(); ++i) {
    QCOMPARE(path[i].row, rows[i]);
    QCOMPARE(path[i].gripperClosed, closed[i]);
    QVERIFY(!path[i].flagged);
  }
  QVERIFY((path[2].position - Eigen::Vector3d(0.4, 0.1, 0.2)).norm() < 1e-9);
}

void ViewLogicTest::path_segments_the_verifier_flags_are_marked() {
  document::PlanDraft d;
  d.setVerifier([](const plan::Plan&) {
    plan::Verification v;
    plan::Finding f;
    f.type = plan::FindingType::Constraint;
    f.kind = "obstacle_clearance";
    f.stepId = "2";
    f.message = "too close";
    v.findings.push_back(f);
    f.kind = "force_above_max";  // not a path finding
    f.stepId = "3";
    v.findings.push_back(f);
    return v;
  });
  d.load(planOf({"move_to([0.4, 0.1, 0.2])", "move_to([0.4, 0.1, 0.05])", "move_to([0.4, 0.2, 0.05])"}), 1);
  const auto path = document::planPath(d);
  QCOMPARE(path.size(), std::size_t(3));
  QVERIFY(!path[0].flagged);
  QVERIFY(path[1].flagged);
  QCOMPARE(QString::fromStdString(path[1].finding), QStringLiteral("too close"));
  QVERIFY(!path[2].flagged);
}

void ViewLogicTest::the_cloud_is_sampled_to_its_bound_in_the_base_frame() {
  auto input = document::openInput({sampleScene().toStdString()});
  QVERIFY2(input.ok(), input.error().c_str());
  auto perceived = document::perceiveFrame(*input, input->source->frameCount() - 1, perception::PerceptionOptions{});
  QVERIFY2(perceived.ok(), perceived.error().c_str());
  const auto& scene = **perceived;
  const auto small = document::cloudPoints(scene, 5000);
  QVERIFY(!small.base.empty());
  QVERIFY(small.base.size() <= 5000);
  QCOMPARE(small.rgb.size(), small.base.size());
  QCOMPARE(small.confidence.size(), small.base.size());
  const auto full = document::cloudPoints(scene, 10'000'000);
  QVERIFY(full.base.size() > small.base.size());
  // The first valid pixel's point, moved to the base frame, is the first cloud point, and its RGB
  // colouring is that pixel's colour (the frame stores BGR).
  const Frame& f = scene.frame();
  bool checked = false;
  for (int v = 0; v < f.height() && !checked; ++v)
    for (int u = 0; u < f.width() && !checked; ++u)
      if (f.hasPoint(u, v)) {
        QVERIFY((full.base[0].cast<double>() - f.pointBase(u, v)).norm() < 1e-5);
        const cv::Vec3b bgr = f.bgr.at<cv::Vec3b>(v, u);
        const std::array<std::uint8_t, 3> rgb{bgr[2], bgr[1], bgr[0]};
        QCOMPARE(document::pointColour(full, 0, document::CloudColoring::Rgb), rgb);
        checked = true;
      }
  QVERIFY(checked);
  // The height range is the cloud's own lowest and highest point; under height colouring the
  // lowest is the scale's 0 end (dark blue 48,18,59) and the highest its 1 end (dark red 122,4,3).
  const auto byHeight = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a.z() < b.z(); };
  const auto lowest = std::min_element(full.base.begin(), full.base.end(), byHeight);
  const auto highest = std::max_element(full.base.begin(), full.base.end(), byHeight);
  QCOMPARE(full.minHeight, lowest->z());
  QCOMPARE(full.maxHeight, highest->z());
  QVERIFY(full.maxHeight - full.minHeight > 0.05f);  // a table with a mug on it
  using Rgb = std::array<std::uint8_t, 3>;
  QCOMPARE(document::pointColour(full, std::size_t(lowest - full.base.begin()), document::CloudColoring::Height),
           (Rgb{48, 18, 59}));
  QCOMPARE(document::pointColour(full, std::size_t(highest - full.base.begin()), document::CloudColoring::Height),
           (Rgb{122, 4, 3}));
}

// Height and confidence colouring on a cloud made by hand, against the colour scale's nine
// control points evenly spaced over [0, 1] (document/colour_scale.cpp) interpolated by hand.
void ViewLogicTest::height_and_confidence_colour_points_along_the_scale() {
  using Rgb = std::array<std::uint8_t, 3>;
  document::CloudPoints cloud;
  for (const float z : {-0.2f, 0.3f, 0.05f, -0.075f, 0.175f}) {  // heights 0, 1, 0.5, 0.25 and 0.75 of the span
    cloud.base.emplace_back(0.4f, 0.1f, z);
    cloud.rgb.push_back({1, 2, 3});
  }
  cloud.confidence = {0.0f, 1.0f, NAN, 0.0625f, 0.5f};
  cloud.minHeight = -0.2f;
  cloud.maxHeight = 0.3f;
  const auto height = [&](std::size_t i) { return document::pointColour(cloud, i, document::CloudColoring::Height); };
  QCOMPARE(height(0), (Rgb{48, 18, 59}));     // stop 0
  QCOMPARE(height(1), (Rgb{122, 4, 3}));      // stop 8
  QCOMPARE(height(2), (Rgb{120, 230, 60}));   // 0.5 * 8 = stop 4
  QCOMPARE(height(3), (Rgb{30, 170, 240}));   // 0.25 * 8 = stop 2
  QCOMPARE(height(4), (Rgb{250, 160, 30}));   // 0.75 * 8 = stop 6
  const auto confidence = [&](std::size_t i) { return document::pointColour(cloud, i, document::CloudColoring::Confidence); };
  QCOMPARE(confidence(0), (Rgb{48, 18, 59}));
  QCOMPARE(confidence(1), (Rgb{122, 4, 3}));
  QCOMPARE(confidence(2), (Rgb{110, 110, 110}));  // no confidence: grey
  QCOMPARE(confidence(3), (Rgb{57, 62, 142}));    // halfway from stop 0 to stop 1: (48+65)/2, (18+105)/2, (59+225)/2, rounded
  QCOMPARE(confidence(4), (Rgb{120, 230, 60}));
  for (std::size_t i = 0; i < cloud.base.size(); ++i)
    QCOMPARE(document::pointColour(cloud, i, document::CloudColoring::Rgb), (Rgb{1, 2, 3}));
  // A flat cloud has no height span: every point is the scale's 0 end.
  cloud.maxHeight = cloud.minHeight;
  QCOMPARE(height(1), (Rgb{48, 18, 59}));
}

void ViewLogicTest::the_dialogue_log_follows_loop_events() {
  using T = loop::LoopEventType;
  document::DialogueLog log;
  log.setImages({models::ChatImage{"image/png", "png bytes"}});
  QCOMPARE(log.apply(loopEvent(T::Started, 0, {{"task", "t"}})), -1);
  QVERIFY(log.running());
  QCOMPARE(log.apply(loopEvent(T::IterationStarted, 1, {{"prompt", "the prompt"}, {"system", "sys"}})), 0);
  QCOMPARE(log.entries()[0].stage, std::string("asking"));
  QCOMPARE(log.entries()[0].images.size(), std::size_t(1));
  QCOMPARE(log.apply(loopEvent(T::VlmAnswered, 1,
                           {{"raw", "{\"task_steps\": []}"}, {"parsed", {{"task_steps", json::array()}}},
                            {"latency_ms", 12.5}, {"model", "m"}, {"usage", {{"prompt_tokens", 100}, {"completion_tokens", 20}}}})),
           0);
  QCOMPARE(log.entries()[0].latencyMs, 12.5);
  QCOMPARE(log.entries()[0].usage->promptTokens, 100);
  QCOMPARE(log.apply(loopEvent(T::Findings, 1,
                           {{"executability", 0.5},
                            {"findings", {{{"message", "too strong"}, {"severity", 4}, {"type", "parameter"}, {"step_id", "2"}}}}})),
           0);
  QCOMPARE(log.entries()[0].findings.size(), std::size_t(1));
  QCOMPARE(log.entries()[0].findings[0].severity, 4);
  QCOMPARE(log.apply(loopEvent(T::SupervisorAnswered, 1,
                           {{"confidence", 0.4}, {"feedback", "fix step 2"}, {"accepted", false}, {"prompt_for_vlm", "use 5 N"}})),
           0);
  QCOMPARE(log.entries()[0].confidence, 0.4);
  QCOMPARE(log.apply(loopEvent(T::IterationStarted, 2, {{"prompt", "again"}})), 1);
  QCOMPARE(log.apply(loopEvent(T::Warning, 0, {{"text", "careful"}})), -1);
  QCOMPARE(log.apply(loopEvent(T::Findings, 3, json("not an object"))), -1);  // malformed: ignored
  QCOMPARE(log.apply(loopEvent(T::NeedsOperator, 0, {{"reason", "gave up"}})), -1);
  QVERIFY(!log.running());
  QCOMPARE(log.outcome(), std::string("needs_operator"));
  QCOMPARE(log.warnings().size(), std::size_t(1));
  QCOMPARE(log.confidenceSeries().size(), std::size_t(1));
}

void ViewLogicTest::the_dialogue_log_reads_a_recorded_run_and_refuses_garbage_data() {
  QTest::addColumn<QString>("session");
  QTest::addColumn<bool>("accepted");
  QTest::addColumn<int>("entries");
  QTest::newRow("a run") << R"({"iterations": [{"index": 1, "kind": "iteration", "prompt": "p",
      "vlm": {"raw": "r", "latency_ms": 3, "usage": {"prompt_tokens": 1, "completion_tokens": 2}},
      "findings": [], "executability": 1, "supervisor": {"confidence": 0.9, "feedback": "ok"}, "accepted": true}],
      "outcome": "accepted", "reason": "clean", "warnings": ["w"]})" << true << 1;
  QTest::newRow("wrong types inside are skipped") << R"({"iterations": [{"index": "x", "vlm": 5, "supervisor": [],
      "accepted": "yes", "findings": {}}], "outcome": 3})" << true << 1;
  QTest::newRow("not an object") << "[1, 2]" << false << 0;
  QTest::newRow("no iterations") << R"({"outcome": "accepted"})" << false << 0;
  QTest::newRow("iterations of numbers") << R"({"iterations": [1]})" << false << 0;
}

void ViewLogicTest::the_dialogue_log_reads_a_recorded_run_and_refuses_garbage() {
  QFETCH(QString, session);
  QFETCH(bool, accepted);
  QFETCH(int, entries);
  document::DialogueLog log;
  const auto j = json::parse(session.toStdString(), nullptr, false);
  QCOMPARE(static_cast<bool>(log.applySessionJson(j)), accepted);
  QCOMPARE(static_cast<int>(log.entries().size()), entries);
}

void ViewLogicTest::classifies_inputs_data() {
  QTest::addColumn<QStringList>("paths");
  QTest::addColumn<QString>("kind");  // "" = refused
  QTest::newRow("scene") << QStringList{sampleScene()} << "scene";
  QTest::newRow("pcd") << QStringList{dataFile("pcd/table_scene_mug_stereo_textured.pcd")} << "pcd";
  QTest::newRow("PCD in capitals") << QStringList{QStringLiteral("/x/CLOUD.PCD")} << "pcd";
  QTest::newRow("kitti folder") << QStringList{dataFile("kitti/000008")} << "kitti";
  QTest::newRow("kitti calib file") << QStringList{dataFile("kitti/000008/calib.txt")} << "kitti";
  QTest::newRow("kitti image, scan and calibration") << QStringList{dataFile("kitti/000008/image_2.png"), dataFile("kitti/000008/velodyne.bin"), dataFile("kitti/000008/calib.txt")} << "kitti";
  QTest::newRow("image, scan and calibration out of order") << QStringList{dataFile("kitti/000008/velodyne.bin"), dataFile("kitti/000008/image_2.png"), dataFile("kitti/000008/calib.txt")} << "";
  QTest::newRow("rgbd pair") << QStringList{dataFile("tum/TUM_color.png"), dataFile("tum/TUM_depth.png")} << "rgbd";
  QTest::newRow("ROS 1 bag") << QStringList{QStringLiteral("/x/run.bag")} << "recording";
  QTest::newRow("MCAP recording") << QStringList{QStringLiteral("/x/run.MCAP")} << "recording";
  QTest::newRow("nothing") << QStringList{} << "";
  QTest::newRow("one image") << QStringList{dataFile("tum/TUM_color.png")} << "";
  QTest::newRow("a text file") << QStringList{dataFile("README.md")} << "";
  QTest::newRow("a folder that is no KITTI frame") << QStringList{dataFile("tum")} << "";
}

void ViewLogicTest::classifies_inputs() {
  QFETCH(QStringList, paths);
  QFETCH(QString, kind);
  std::vector<std::string> list;
  for (const auto& p : paths) list.push_back(p.toStdString());
  const auto k = document::classifyInput(list);
  QCOMPARE(static_cast<bool>(k), !kind.isEmpty());
  if (k) QCOMPARE(QString::fromStdString(*k), kind);
  else QVERIFY(!k.error().empty());
}

int testMain(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  ViewLogicTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace view_logic_test

#include "view_logic_test.moc"
