// The workbench's session file read with every field checked (document/session_file.h): a saved
// session's fields come back; what a session cannot do without (a known version, an input, a
// rigid calibration) is an error naming the file; a part that does not hold (a marker correction
// with a pixel out of range, an object name, the plan, the recovery's stopped run) is left out
// with a warning naming it while the rest is read; a file nested too deep or too large is refused
// as it is read.
#include "core/files.h"
#include "core/json_geometry.h"
#include "document/session_file.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <filesystem>
#include <fstream>

namespace session_file_test {

using namespace gw;
using nlohmann::json;

namespace {

const json kPlan = {{"task_steps",
                     {{{"step_id", "1"}, {"action", "move_to([0.4, 0.0, 0.3])"}},
                      {{"step_id", "2"}, {"action", "grasp(\"mug\")"}},
                      {{"step_id", "3"}, {"action", "move_to([0.4, 0.2, 0.3])"}}}}};

json goodSession() {
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  correction.translate(Eigen::Vector3d(0.01, -0.02, 0.005));
  return {{"groundwork_session", 1},
          {"inputs", {"/data/cell/scene.json"}},
          {"frame", 2},
          {"task", "pick up the mug"},
          {"marker_corrections", {{{"object", 0}, {"px", {120.0, 88.0}}}}},
          {"object_names", {{{"name", "mug"}, {"fragile", true}}}},
          {"plan", kPlan},
          {"dialogue", {{"iterations", json::array()}}},
          {"calibration", {{"correction", gw::toJson(correction)}, {"label", "board"}}},
          {"recovery",
           {{"stopped_run", {{"plan", kPlan}, {"steps_done", 1}, {"target", "the simulated arm"}, {"ended", false}}}}}};
}

bool warned(const document::SessionFile& s, const std::string& part) {
  for (const auto& w : s.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

class SessionFileTest : public QObject {
  Q_OBJECT

 private slots:
  void a_saved_sessions_fields_come_back() {
    auto s = document::sessionFromJson(goodSession(), "s.json");
    QVERIFY2(s, s ? "" : s.error().c_str());
    QVERIFY2(s->warnings.empty(), s->warnings.empty() ? "" : s->warnings.front().c_str());
    QCOMPARE(s->inputs, std::vector<std::string>{"/data/cell/scene.json"});
    QCOMPARE(s->frame.value_or(-1), 2);
    QCOMPARE(s->task.value_or(""), std::string("pick up the mug"));
    QCOMPARE(s->corrections.size(), std::size_t(1));
    QCOMPARE(s->corrections[0].px, cv::Point(120, 88));
    QCOMPARE(s->objectNames.size(), std::size_t(1));
    QVERIFY(s->objectNames[0].fragile);
    QVERIFY(s->plan && s->plan->steps.size() == 3);
    QVERIFY(s->dialogue.is_object());
    QVERIFY(s->calibration && s->calibration->label == "board");
    QVERIFY(s->calibration->correction.translation().isApprox(Eigen::Vector3d(0.01, -0.02, 0.005)));
    QVERIFY(s->stoppedRun && s->stoppedRun->stepsDone == 1 && !s->stoppedRun->ended);
    QCOMPARE(s->stoppedRun->target, std::string("the simulated arm"));
  }

  void what_a_session_cannot_do_without_is_an_error_data() {
    QTest::addColumn<QString>("pointer");
    QTest::addColumn<QString>("value");
    QTest::addColumn<QString>("expected");
    QTest::newRow("a newer version") << "/groundwork_session" << "2" << "written by a newer Groundwork";
    QTest::newRow("a version that is text") << "/groundwork_session" << "\"1\"" << "must be a version number";
    QTest::newRow("version 0") << "/groundwork_session" << "0" << "must be a version number";
    QTest::newRow("no input") << "/inputs" << "[]" << "names no input";
    QTest::newRow("inputs that are not text") << "/inputs" << "[1, null, \"\"]" << "names no input";
    QTest::newRow("a shearing calibration") << "/calibration/correction"
                                            << "[[1,0.5,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]" << "not a rotation matrix";
    QTest::newRow("a calibration of text") << "/calibration/correction" << "\"identity\"" << "expected a 4x4 matrix";
  }
  void what_a_session_cannot_do_without_is_an_error() {
    QFETCH(QString, pointer);
    QFETCH(QString, value);
    QFETCH(QString, expected);
    json doc = goodSession();
    doc[json::json_pointer(pointer.toStdString())] = json::parse(value.toStdString());
    auto s = document::sessionFromJson(doc, "hostile.json");
    QVERIFY(!s);
    QVERIFY2(s.error().find("hostile.json") != std::string::npos, s.error().c_str());
    QVERIFY2(s.error().find(expected.toStdString()) != std::string::npos, s.error().c_str());
    QVERIFY(!document::sessionFromJson(json::array(), "x").ok());
    QVERIFY(!document::sessionFromJson(json("text"), "x").ok());
  }

  void a_part_that_does_not_hold_is_left_out_with_a_warning_data() {
    QTest::addColumn<QString>("pointer");
    QTest::addColumn<QString>("value");
    QTest::addColumn<QString>("warning");
    QTest::newRow("a pixel far outside any image") << "/marker_corrections/0/px" << "[1e300, 5]" << "marker correction 1";
    QTest::newRow("a negative object") << "/marker_corrections/0/object" << "-3" << "marker correction 1";
    QTest::newRow("a fractional object") << "/marker_corrections/0/object" << "0.5" << "marker correction 1";
    QTest::newRow("three coordinates") << "/marker_corrections/0/px" << "[1, 2, 3]" << "marker correction 1";
    QTest::newRow("a name that is a number") << "/object_names/0/name" << "7" << "object name 1";
    QTest::newRow("a plan without steps") << "/plan" << "{\"steps\": 3}" << "the session's plan";
    QTest::newRow("a negative frame") << "/frame" << "-4" << "frame -4";
    QTest::newRow("no step of the stopped run done") << "/recovery/stopped_run/steps_done" << "0" << "steps_done must be 1..2";
    QTest::newRow("every step done") << "/recovery/stopped_run/steps_done" << "3" << "steps_done must be 1..2";
    QTest::newRow("a huge steps_done") << "/recovery/stopped_run/steps_done" << "18446744073709551615" << "steps_done must be";
    QTest::newRow("a target that is a list") << "/recovery/stopped_run/target" << "[\"sim\"]" << "target must be";
    QTest::newRow("a stopped run without its plan") << "/recovery/stopped_run/plan" << "null" << "stopped run is not restored";
  }
  void a_part_that_does_not_hold_is_left_out_with_a_warning() {
    QFETCH(QString, pointer);
    QFETCH(QString, value);
    QFETCH(QString, warning);
    json doc = goodSession();
    doc[json::json_pointer(pointer.toStdString())] = json::parse(value.toStdString());
    auto s = document::sessionFromJson(doc, "partly.json");
    QVERIFY2(s, s ? "" : s.error().c_str());
    QVERIFY2(warned(*s, "partly.json") && warned(*s, warning.toStdString()),
             (s->warnings.empty() ? std::string("no warning") : s->warnings.front()).c_str());
    QCOMPARE(s->inputs.size(), std::size_t(1));  // the rest is read
    QVERIFY(s->task.has_value());
    if (pointer.startsWith("/marker_corrections")) QVERIFY(s->corrections.empty());
    if (pointer.startsWith("/recovery")) QVERIFY(!s->stoppedRun);
    if (pointer == "/plan") QVERIFY(!s->plan);
  }

  void a_file_nested_too_deep_or_too_large_is_refused_as_it_is_read() {
    const std::string dir = std::string(gw::test::scratchDir()) + "/session_files";
    std::filesystem::create_directories(dir);
    const std::string deep = dir + "/deep.json";
    std::ofstream(deep) << std::string(100000, '[') << std::string(100000, ']');
    auto s = document::readSessionFile(deep);
    QVERIFY(!s);
    QVERIFY2(s.error().find(deep) != std::string::npos, s.error().c_str());
    const std::string large = dir + "/large.json";
    { std::ofstream(large) << "{}"; }
    std::filesystem::resize_file(large, document::kMaxSessionBytes + 1);  // sparse: no 64 MB written
    s = document::readSessionFile(large);
    QVERIFY(!s);
    QVERIFY2(s.error().find(large) != std::string::npos, s.error().c_str());
    const std::string missing = dir + "/missing.json";
    s = document::readSessionFile(missing);
    QVERIFY(!s);
    QVERIFY2(s.error().find(missing) != std::string::npos, s.error().c_str());
    const std::string good = dir + "/good.json";
    std::ofstream(good) << goodSession().dump();
    s = document::readSessionFile(good);
    QVERIFY2(s, s ? "" : s.error().c_str());
    QCOMPARE(s->frame.value_or(-1), 2);
  }
};

GW_TEST_GUILESS_MAIN(SessionFileTest)

}  // namespace session_file_test

#include "session_file_test.moc"
