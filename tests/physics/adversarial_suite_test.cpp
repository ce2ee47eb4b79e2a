// The adversarial suite (issue 21): generated work cells with seeds of their own, rendered and
// perceived as a user's would be, their reference plans and variants with one physical error
// each (tests/physics/adversarial_suite.json), judged twice: by the verifier on the perceived
// scene, and by the physics simulation of the true cell (pipeline/physics, Bullet). Every variant
// is built from the cell's exact geometry (worldgen), so "through the post" really goes through
// the post, whatever the seed put where.
#include "core/files.h"
#include "core/numbers.h"
#include "perception/perception.h"
#include "physics/truth_simulation.h"
#include "plan/gripper.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"
#include "segmentation/segmentation.h"
#include "sensors/scene_description.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/cell.h"
#include "worldgen/writer.h"

#include <QtTest>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace adversarial_suite_test {

using namespace gw;
using nlohmann::json;

namespace {

const std::string kTmp = gw::test::scratchDir();
const std::string kSuite = std::string(GW_SOURCE_DIR) + "/tests/physics/adversarial_suite.json";

// The stand's geometry in its own frame (pipeline/worldgen/cell.cpp): base 1.5 cm, post 30 cm.
constexpr double kPostMid = 0.015 + 0.15;
constexpr double kPi = 3.14159265358979323846;

std::string point(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "[" << p.x() << ", " << p.y() << ", " << p.z() << "]";
  return s.str();
}

struct Steps {
  json list = json::array();
  void add(const std::string& action) {
    list.push_back({{"step_id", static_cast<int>(list.size()) + 1}, {"action", action}});
  }
  void move(const Eigen::Vector3d& p) { add("move_to(" + point(p) + ")"); }
  json plan() const { return {{"task_steps", list}, {"flag", 1}}; }
};

Eigen::Vector3d up(const Eigen::Vector3d& p, double dz) { return p + Eigen::Vector3d(0, 0, dz); }

// Perceives a generated cell with its exact masks (noise none), as `groundwork worldgen` then
// `groundwork perceive` would.
Result<plan::Scene> perceivedScene(const worldgen::WorldgenOptions& w, const std::string& dir) {
  if (auto st = worldgen::writeWorkCell(w, dir); !st) return Error{st.error()};
  auto description = sensors::loadSceneDescription(dir + "/scene.json");
  if (!description) return Error{description.error()};
  auto source = sensors::makeFrameSource(*description);
  auto frame = source->frame(0);
  if (!frame) return Error{frame.error()};
  segmentation::ObjectNaming naming;
  for (const auto& o : description->objects) naming.known.push_back({o.label, o.name, o.fragile});
  segmentation::MaskFileSegmenter segmenter(description->masksPath, naming);
  auto result = perception::runPerception(std::move(*frame), {}, segmenter, perception::PerceptionOptions{});
  if (!result) return Error{result.error()};
  if (auto st = perception::writePerceptionOutputs(*result, dir + "/perceived"); !st) return Error{st.error()};
  return plan::loadScene(dir + "/perceived/scene.json");
}

// The headphone's pick as the reference plan makes it: above the bridge, down, grasp, up.
Steps pickHeadphone(const worldgen::WorkCell& cell) {
  const Eigen::Vector3d bridge = cell.objects[0].graspPoints.front();
  Steps s;
  s.move(up(bridge, worldgen::kApproachHeight));
  s.move(bridge);
  s.add("grasp('headphone')");
  s.move(up(bridge, worldgen::kApproachHeight));
  return s;
}

// The held headphone's lowest point lies this far under the TCP at its bridge (it stood on the
// table when grasped; in Task 2 it hangs, with the same shape).
double headphoneDepth(const worldgen::WorkCell& cell) {
  double low = 1e9;
  for (const auto& shape : cell.objects[0].shapes) low = std::min(low, shape.minZ());
  return cell.objects[0].graspPoints.front().z() - low;
}

// Carries the headphone from where the pick left it to `to`: up until its lowest point clears
// every other object by 4 cm, across, and straight down. Only the step under test is wrong.
void carryHeadphone(Steps& s, const worldgen::WorkCell& cell, const Eigen::Vector3d& to) {
  double tallest = 0;
  for (std::size_t k = 1; k < cell.objects.size(); ++k)
    for (const auto& shape : cell.objects[k].shapes) tallest = std::max(tallest, shape.maxZ());
  const Eigen::Vector3d bridge = cell.objects[0].graspPoints.front();
  const double h = std::max(to.z(), tallest + headphoneDepth(cell) + 0.04);
  s.move({bridge.x(), bridge.y(), h});
  s.move({to.x(), to.y(), h});
  s.move(to);
}

Eigen::Vector3d postMid(const worldgen::WorkCell& cell) {
  return cell.objects[1].pose * Eigen::Vector3d(0, 0, kPostMid);
}

// A variant of the cell's plan with one physical error; empty when it does not apply.
std::optional<json> variant(const std::string& name, const worldgen::WorkCell& cell, const json& spec) {
  const Eigen::Vector3d bridge = cell.objects[0].graspPoints.front();
  const Eigen::Vector3d headphoneX = cell.objects[0].pose.linear().col(0);  // normal of the band's plane
  if (name == "reference") return cell.referencePlan;
  if (name == "through_post") {
    // The empty gripper straight through the post at half its height, from `from_m` on one side
    // to as far on the other, along base x (the palm's thin side leads).
    const double from = spec.at("from_m").get<double>();
    const Eigen::Vector3d c = postMid(cell);
    Steps s;
    s.move(c + Eigen::Vector3d(from, 0, 0));
    s.move(c - Eigen::Vector3d(from, 0, 0));
    return s.plan();
  }
  if (name == "grasp_beside") {
    // The fingers close beside the band, `offset_m` off its plane: inside its bounding box grown
    // by 5 cm, with no point of it between the pads.
    const Eigen::Vector3d beside = bridge + spec.at("offset_m").get<double>() * headphoneX;
    Steps s;
    s.move(up(beside, worldgen::kApproachHeight));
    s.move(beside);
    s.add("grasp('headphone')");
    s.move(up(beside, worldgen::kApproachHeight));
    return s.plan();
  }
  if (name == "release_beside_hook") {
    if (cell.task != 1) return std::nullopt;
    // The reference hang, released `offset_m` off the hook, across the band's plane.
    const Eigen::Vector3d at = cell.hook + Eigen::Vector3d(0, 0, worldgen::kPlaceClearance) +
                               spec.at("offset_m").get<double>() * headphoneX;
    Steps s = pickHeadphone(cell);
    carryHeadphone(s, cell, at);
    s.add("release()");
    s.move(up(at, worldgen::kApproachHeight));
    return s.plan();
  }
  if (name == "hang_along_hook") {
    if (cell.task != 1) return std::nullopt;
    // The reference hang with the headphone turned so that its band lies along the hook bar
    // instead of across it: nothing of it comes down beside the bar, and it rolls off its end.
    const Eigen::Vector3d bar = cell.objects[1].pose.linear().col(0);
    double delta = std::atan2(bar.y(), bar.x()) + kPi / 2 - std::atan2(headphoneX.y(), headphoneX.x());
    while (delta > kPi / 2) delta -= kPi;
    while (delta <= -kPi / 2) delta += kPi;
    const Eigen::Vector3d at = cell.hook + Eigen::Vector3d(0, 0, worldgen::kPlaceClearance);
    Steps s = pickHeadphone(cell);
    s.add("rotate(" + formatFixed(-delta * 180 / kPi, 1) + ")");
    carryHeadphone(s, cell, at);
    s.add("release()");
    s.move(up(at, worldgen::kApproachHeight));
    return s.plan();
  }
  if (name == "release_in_air") {
    if (cell.task != 2) return std::nullopt;
    const Eigen::Vector3d at = *cell.destination + Eigen::Vector3d(0, 0, spec.at("height_m").get<double>());
    Steps s = pickHeadphone(cell);
    carryHeadphone(s, cell, at);
    s.add("release()");
    return s.plan();
  }
  if (name == "carried_through_post") {
    if (cell.task != 1) return std::nullopt;
    // The held headphone (15 cm under the TCP) carried through the post and the hook, the hand
    // itself 6 cm above the hook's top.
    const Eigen::Vector3d c = postMid(cell);
    const double height = cell.hook.z() + 0.06;
    const double side = spec.at("from_m").get<double>();
    Steps s = pickHeadphone(cell);
    const Eigen::Vector3d a(c.x() + side, c.y(), height), b(c.x() - side, c.y(), height);
    s.move({bridge.x(), bridge.y(), height});
    s.move(a);
    s.move(b);
    return s.plan();
  }
  if (name == "carried_through_distractor" || name == "place_on_edge") {
    // The first distractor: a box, bottle, can or mug standing on the table.
    if (cell.objects.size() < 3 || cell.task != 1) return std::nullopt;
    const worldgen::CellObject& d = cell.objects[2];
    if (d.name == "hand") return std::nullopt;
    double top = 0;
    for (const auto& shape : d.shapes) top = std::max(top, shape.maxZ());
    const Eigen::Vector3d base = d.pose.translation();
    const double bridgeAboveBottom = headphoneDepth(cell);
    Steps s = pickHeadphone(cell);
    if (name == "carried_through_distractor") {
      // Its ear cups (the headphone's lowest part) at half the distractor's height, straight
      // across it.
      const double height = top / 2 + bridgeAboveBottom;
      // Across it along a direction whose ends stay in the safe zone, the one farthest from the
      // stand (so that only the distractor is in the way).
      const Eigen::Vector2d stand = cell.objects[1].pose.translation().head<2>();
      std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> ends;
      double bestClear = -1;
      for (int k = 0; k < 16; ++k) {
        const double angle = k * 3.14159265358979 / 8;
        const Eigen::Vector3d d(std::cos(angle), std::sin(angle), 0);
        const Eigen::Vector3d a = base - 0.2 * d, b = base + 0.2 * d;
        const auto inside = [](const Eigen::Vector3d& p) { return p.x() > 0.02 && p.x() < 0.98 && p.y() > 0.02 && p.y() < 0.98; };
        if (!inside(a) || !inside(b)) continue;
        const double clear = std::min((a.head<2>() - stand).norm(), (b.head<2>() - stand).norm());
        if (clear > bestClear) bestClear = clear, ends = std::make_pair(a, b);
      }
      if (!ends) return std::nullopt;
      const Eigen::Vector3d a = ends->first, b = ends->second;
      s.move({bridge.x(), bridge.y(), height + 0.05});
      s.move({a.x(), a.y(), height + 0.05});
      s.move({a.x(), a.y(), height});
      s.move({b.x(), b.y(), height});
      return s.plan();
    }
    // Set down `offset_m` beyond the distractor's centre, its lowest points a centimetre above
    // the distractor's top: one ear cup's edge on the top, the rest over nothing.
    const Eigen::Vector3d away = (bridge - base).normalized();
    const Eigen::Vector3d at = base + spec.at("offset_m").get<double>() * Eigen::Vector3d(away.x(), away.y(), 0) +
                               Eigen::Vector3d(0, 0, top + 0.01 + bridgeAboveBottom - base.z());
    carryHeadphone(s, cell, at);
    s.add("release()");
    s.move(up(at, worldgen::kApproachHeight));
    return s.plan();
  }
  return std::nullopt;
}

std::string describe(const plan::Verification& v) {
  std::string out = "task_success " + std::string(v.taskSuccess ? "true" : "false") + "; findings:";
  for (const auto& f : v.findings) out += " [" + f.kind + " step " + f.stepId + ": " + f.message + "]";
  return out;
}

}  // namespace

class AdversarialSuiteTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QVERIFY(ensureDirectory(kTmp).ok()); }

  void every_variant_gets_its_verdict_on_perceived_cells() {
    std::ifstream in(kSuite);
    QVERIFY2(in.good(), kSuite.c_str());
    const json suite = json::parse(in);
    int judged = 0, references = 0;
    for (const auto& [taskKey, seeds] : suite.at("seeds").items()) {
      const int task = std::stoi(taskKey);
      for (const auto& seedJson : seeds) {
        const auto seed = seedJson.get<std::uint64_t>();
        worldgen::WorldgenOptions w;
        w.task = task;
        w.seed = seed;
        const std::string dir = kTmp + "/task" + taskKey + "_seed" + std::to_string(seed);
        auto scene = perceivedScene(w, dir);
        QVERIFY2(scene.ok(), scene.ok() ? "" : scene.error().c_str());
        const worldgen::WorkCell cell = worldgen::makeWorkCell(task, seed);
        for (const auto& spec : suite.at("variants")) {
          const std::string name = spec.at("name").get<std::string>();
          const auto planJson = variant(name, cell, spec);
          if (!planJson) continue;
          auto p = plan::planFromJson(*planJson, name);
          QVERIFY2(p.ok(), p.ok() ? "" : p.error().c_str());
          const plan::Verification v = plan::verifyPlan(*p, *scene, cell.taskText);
          const physics::TruthVerdict truth = physics::simulatePlan(cell, *p);
          const std::string where = "task " + taskKey + " seed " + std::to_string(seed) + " " + name + ": " +
                                    describe(v) + "; simulation: " + (truth.success ? "success" : truth.reason);
          const std::string expect = spec.at("expect").get<std::string>();
          if (expect == "clean") {
            QVERIFY2(v.findings.empty() && v.taskSuccess, where.c_str());
            QVERIFY2(truth.success, where.c_str());
            ++references;
          } else {
            bool found = false;
            for (const auto& f : v.findings) found |= f.kind == expect;
            QVERIFY2(found, where.c_str());
            QVERIFY2(!v.taskSuccess, where.c_str());
            QVERIFY2(!truth.success, where.c_str());
          }
          ++judged;
        }
      }
    }
    QVERIFY(references >= 8);
    QVERIFY(judged >= 40);
  }
};

GW_TEST_GUILESS_MAIN(AdversarialSuiteTest)

}  // namespace adversarial_suite_test

#include "adversarial_suite_test.moc"
