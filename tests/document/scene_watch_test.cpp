// The watch of the cell while a plan executes, on generated cells (worldgen, seeds no other test
// uses) perceived for real: the frame of the same cell with the plan's target (the headphone)
// moved 5 cm makes the gate stop before the next step and says so once; the same cell with a
// bystander far from every motion moved 5 cm is logged and lets the run go on; the cell unchanged
// lets every step run. Frames are taken at the set rate (the newest replaces one not taken), not after
// the run ended; settings out of range are refused naming the setting.
#include "document/scene_watch.h"

#include "document/input_source.h"
#include "document/scene_state.h"
#include "support/changed_cells.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/cell.h"
#include "worldgen/writer.h"

#include <QSignalSpy>
#include <QtTest>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>

namespace scene_watch_test {

using namespace gw;

namespace {

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}


Result<Frame> firstFrame(const document::OpenedInput& input) { return input.source->frame(0); }


struct Cell {
  std::string dir;
  document::OpenedInput original, changed;
  plan::Scene approved;
  plan::Plan plan;
};

bool loadCell(const std::string& dir, Cell& c, std::string& why) {
  c.dir = dir;
  auto original = document::openInput({dir + "/scene.json"});
  if (!original) return why = original.error(), false;
  c.original = *original;
  if (std::filesystem::exists(dir + "/changed/scene.json")) {
    auto changed = document::openInput({dir + "/changed/scene.json"});
    if (!changed) return why = changed.error(), false;
    c.changed = *changed;
  }
  auto state = document::perceiveFrame(c.original, 0, {});
  if (!state) return why = state.error(), false;
  c.approved = (*state)->planScene();
  auto plan = plan::planFromJson(readJson(dir + "/truth.json")["reference_plan"]);
  if (!plan) return why = plan.error(), false;
  c.plan = std::move(plan).value();
  return true;
}

}  // namespace

class SceneWatchTest : public QObject {
  Q_OBJECT

 private slots:
  void settings_out_of_range_are_refused_naming_the_setting() {
    document::SceneWatch watch;
    QCOMPARE(watch.settings().rateHz, 5.0);
    QCOMPARE(watch.settings().moveToleranceM, 0.02);
    document::SceneWatchSettings s;
    s.rateHz = 0;
    QVERIFY(QString::fromStdString(document::sceneWatchSettingsProblem(s)).contains("watch rate"));
    s.rateHz = std::nan("");
    QVERIFY(!watch.setSettings(s));
    s = {};
    s.moveToleranceM = -0.01;
    QVERIFY(QString::fromStdString(document::sceneWatchSettingsProblem(s)).contains("move tolerance"));
    s = {};
    s.clearanceM = 2;
    QVERIFY(QString::fromStdString(document::sceneWatchSettingsProblem(s)).contains("clearance"));
    QCOMPARE(watch.settings().rateHz, 5.0);  // nothing changed
    s = {};
    s.rateHz = 2;
    QVERIFY(watch.setSettings(s));
    QCOMPARE(watch.settings().rateHz, 2.0);
  }

  void a_moved_target_stops_before_the_next_step_and_a_far_bystander_does_not() {
    int bystanders = 0;
    for (const std::uint64_t seed : {5151u, 7373u}) {
      const std::string base = std::string(gw::test::scratchDir()) + "/watch_" + std::to_string(seed);
      QVERIFY(test::writeChangedCells(seed, "", {}, base));
      const auto [bystander, distance] = test::farBystander(readJson(base + "/truth.json"));
      for (const auto& [object, stops] : {std::pair<std::string, bool>{"headphone", true}, {bystander, false}}) {
        if (object.empty() || (!stops && distance < 0.2)) continue;  // no distractor far enough off the path
        const std::string dir = base + "_" + object;
        QVERIFY(test::writeChangedCells(seed, object, {0.04, 0.03, 0}, dir));
        Cell cell;
        std::string why;
        QVERIFY2(loadCell(dir, cell, why), why.c_str());
        document::SceneWatch watch;
        watch.setPerceiver(document::perceiverFor(cell.changed, {}));
        QSignalSpy stops_(&watch, &document::SceneWatch::stopNeeded);
        QSignalSpy logs(&watch, &document::SceneWatch::logged);
        QSignalSpy perceived(&watch, &document::SceneWatch::framePerceived);
        watch.begin(cell.approved, cell.plan);
        QCOMPARE(watch.gate(1), std::string());  // nothing perceived yet
        watch.setFirstRemaining(1);
        auto frame = firstFrame(cell.changed);
        QVERIFY2(frame, frame ? "" : frame.error().c_str());
        watch.offerFrame(*frame);
        QVERIFY(QTest::qWaitFor([&] { return perceived.count() == 1; }, 120000));
        QStringList lines;
        for (const auto& l : logs) lines << l.at(0).toString();
        const QString what = QString("seed %1, %2 moved 5 cm: ").arg(seed).arg(QString::fromStdString(object)) +
                             lines.join(" | ");
        QVERIFY2(lines.join('\n').contains(QString::fromStdString(object + " moved")), qPrintable(what));
        if (stops) {
          const std::string reason = watch.gate(1);
          QVERIFY2(reason.find("headphone moved") != std::string::npos, qPrintable(what + " / " + QString::fromStdString(reason)));
          QCOMPARE(stops_.count(), 1);
          // A second view the same says nothing new and does not stop twice.
          watch.offerFrame(*frame);
          QVERIFY(QTest::qWaitFor([&] { return perceived.count() == 2; }, 120000));
          QCOMPARE(stops_.count(), 1);
        } else {
          ++bystanders;
          QVERIFY2(watch.gate(1).empty(), qPrintable(what + " / " + QString::fromStdString(watch.gate(1))));
          QCOMPARE(stops_.count(), 0);
        }
        watch.end();
        QVERIFY(watch.gate(1).empty());  // a watch that ended stops nothing
      }
    }
    QVERIFY2(bystanders > 0, "no seed had a distractor far from every motion");
  }

  void the_cell_unchanged_lets_every_step_run() {
    const std::string dir = std::string(gw::test::scratchDir()) + "/watch_unchanged";
    QVERIFY(test::writeChangedCells(6262, "", {}, dir));
    Cell cell;
    std::string why;
    QVERIFY2(loadCell(dir, cell, why), why.c_str());
    document::SceneWatch watch;
    watch.setPerceiver(document::perceiverFor(cell.original, {}));
    QSignalSpy perceived(&watch, &document::SceneWatch::framePerceived);
    QSignalSpy stops(&watch, &document::SceneWatch::stopNeeded);
    watch.begin(cell.approved, cell.plan);
    auto frame = firstFrame(cell.original);
    QVERIFY(frame);
    watch.offerFrame(*frame);
    QVERIFY(QTest::qWaitFor([&] { return perceived.count() == 1; }, 120000));
    QVERIFY(watch.lastChange().has_value());
    QVERIFY(watch.lastChange()->moved.empty());
    // The view was taken before the first step: it is compared with the cell as it was then, for
    // every step still to run (later steps expect the headphone in the gripper, not this view).
    for (int k = 0; k < static_cast<int>(cell.plan.steps.size()); ++k)
      QVERIFY2(watch.gate(k).empty(), qPrintable(QString("step index %1: %2").arg(k).arg(QString::fromStdString(watch.gate(k)))));
    QCOMPARE(stops.count(), 0);
  }

  // A perceiver that only counts and remembers which frame it got: at 0.5 Hz the first frame is
  // taken at once, the ones offered right after wait (the newest replacing the others), and the
  // newest is taken once the period is over; after end() nothing is taken.
  void frames_are_taken_at_the_set_rate_newest_first() {
    auto calls = std::make_shared<std::atomic<int>>(0);
    auto lastStamp = std::make_shared<std::atomic<int>>(-1);
    document::SceneWatch watch;
    document::SceneWatchSettings s;
    s.rateHz = 0.5;
    QVERIFY(watch.setSettings(s));
    plan::Scene approved;
    watch.setPerceiver([calls, lastStamp, approved](const Frame& f) -> Result<plan::Scene> {
      ++*calls;
      *lastStamp = static_cast<int>(f.timestampS);
      return approved;
    });
    QSignalSpy perceived(&watch, &document::SceneWatch::framePerceived);
    Frame frame;
    watch.offerFrame(frame);  // not watching: ignored
    QCOMPARE(watch.framesOffered(), 0);
    watch.begin(approved, plan::Plan{});
    for (int k = 0; k < 5; ++k) {
      frame.timestampS = k;
      watch.offerFrame(frame);
    }
    QVERIFY(QTest::qWaitFor([&] { return perceived.count() == 1; }, 10000));
    QCOMPARE(lastStamp->load(), 0);
    QTest::qWait(800);  // well inside the 2 s period
    QCOMPARE(calls->load(), 1);
    QVERIFY(QTest::qWaitFor([&] { return perceived.count() == 2; }, 10000));
    QCOMPARE(lastStamp->load(), 4);  // the newest; 1 to 3 were replaced
    QCOMPARE(watch.framesOffered(), 5);
    watch.end();
    watch.offerFrame(frame);
    QTest::qWait(300);
    QCOMPARE(calls->load(), 2);
  }

  void a_frame_that_cannot_be_perceived_stops_before_the_next_step() {
    document::SceneWatch watch;
    watch.setPerceiver([](const Frame&) -> Result<plan::Scene> { return makeError("frame.png: no depth"); });
    QSignalSpy stops(&watch, &document::SceneWatch::stopNeeded);
    QSignalSpy perceived(&watch, &document::SceneWatch::framePerceived);
    auto p = plan::planFromJson({{"task_steps", {{{"step_id", "1"}, {"action", "move_to([0.4, 0.1, 0.2])"}},
                                                 {{"step_id", "2"}, {"action", "move_to([0.4, 0.2, 0.2])"}}}}});
    QVERIFY(p);
    watch.begin(plan::Scene{}, *p);
    watch.offerFrame(Frame{});
    QVERIFY(QTest::qWaitFor([&] { return perceived.count() == 1; }, 10000));
    QVERIFY2(QString::fromStdString(watch.gate(1)).contains("frame.png: no depth"), watch.gate(1).c_str());
    QCOMPARE(stops.count(), 1);
  }
};

GW_TEST_GUILESS_MAIN(SceneWatchTest)

}  // namespace scene_watch_test

#include "scene_watch_test.moc"
