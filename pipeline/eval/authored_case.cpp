#include "eval/authored_case.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "plan/format.h"
#include "plan/goal.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <tuple>

namespace fs = std::filesystem;
using nlohmann::json;

namespace gw::eval {
namespace {

constexpr double kCaseVoxelM = 0.005;  // one point per 5 mm voxel, as worldgen's truth keeps
constexpr double kAboveM = 0.10;       // "above <object>" places, at the approach height

const char* goalKindName(plan::GoalKind k) {
  switch (k) {
    case plan::GoalKind::On: return "on";
    case plan::GoalKind::In: return "in";
    case plan::GoalKind::Hang: return "hang";
    case plan::GoalKind::Held: return "held";
    case plan::GoalKind::At: return "at";
    case plan::GoalKind::Near: return "near";
  }
  return "?";
}

json pointJson(const Eigen::Vector3d& p) {
  auto r = [](double v) { return std::round(v * 1e4) / 1e4; };
  return json::array({r(p.x()), r(p.y()), r(p.z())});
}

// The goal in truth.json's form: one clause per object, by name.
json goalJson(const plan::Goal& goal, const plan::Scene& scene) {
  json clauses = json::array();
  auto name = [&](int i) { return i >= 0 && i < static_cast<int>(scene.objects.size()) ? json(scene.objects[static_cast<std::size_t>(i)].name) : json(); };
  for (const auto& c : goal.clauses) {
    json clause = {{"kind", goalKindName(c.kind)}, {"object", name(c.object)}, {"text", c.text}};
    if (c.kind == plan::GoalKind::At) clause["point"] = pointJson(c.point);
    if (c.support >= 0) clause["support"] = name(c.support);
    clauses.push_back(clause);
  }
  return clauses;
}

// Each object's mask as base-frame points, one per 5 mm voxel.
json objectPoints(const perception::PerceptionResult& p, int label) {
  json points = json::array();
  std::set<std::tuple<long, long, long>> voxels;
  const cv::Mat& labels = p.segmentation.labels;
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      if (labels.at<int>(v, u) != label || !p.frame.hasPoint(u, v)) continue;
      const Eigen::Vector3d b = p.frame.pointBase(u, v);
      const auto key = std::make_tuple(std::lround(std::floor(b.x() / kCaseVoxelM)), std::lround(std::floor(b.y() / kCaseVoxelM)),
                                       std::lround(std::floor(b.z() / kCaseVoxelM)));
      if (voxels.insert(key).second) points.push_back(pointJson(b));
    }
  return points;
}

// A case's truth puts each object at its marker (its reference point) with the points of its mask,
// so the marker must lie on those points: one dragged off the object (onto the table beside it)
// would give a truth whose object is not where its points are, and a reference plan made before
// the drag that misses the goal computed from the moved marker. The distance when it is off, else
// nothing.
std::optional<double> markerOffItsPoints(const Eigen::Vector3d& marker, const json& points) {
  constexpr double kOnObjectM = 0.03;
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& p : points)
    if (p.is_array() && p.size() == 3)
      nearest = std::min(nearest, (Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()) - marker).norm());
  if (points.empty() || nearest <= kOnObjectM) return std::nullopt;
  return nearest;
}

}  // namespace

Status writeAuthoredCase(const std::string& dir, const AuthoredCase& c, const perception::PerceptionResult& perception,
                         const plan::Scene& scene, const plan::VerifierSettings& settings) {
  if (c.taskText.empty()) return makeError("an evaluation case needs a task");
  if (c.reference.steps.empty()) return makeError("an evaluation case needs a plan (it becomes the reference)");
  const plan::Goal goal = plan::parseGoal(c.taskText, scene);
  if (!goal.understood)
    return makeError("the goal of \"" + c.taskText + "\" cannot be read (" + goal.reason +
                     "), so a trial could not be scored; write the task as the goal reader understands it, "
                     "for example \"put the mug on the box\"");
  const plan::Verification v = plan::verifyPlan(c.reference, scene, c.taskText, settings);
  if (!v.taskSuccess && !v.goal.unmet.empty()) {
    std::string unmet;
    for (const auto& u : v.goal.unmet) unmet += (unmet.empty() ? "" : "; ") + u;
    return makeError("the reference plan does not reach the task's goal in the simulation: " + unmet);
  }
  if (!v.clean())
    return makeError("the reference plan must pass the verifier; it finds: " + v.findings.front().message);
  if (!v.taskSuccess) return makeError("the reference plan does not reach the task's goal in the simulation");

  json objects = json::array(), places = json::array();
  for (const auto& info : perception.segmentation.objects) {
    json entry = {{"name", info.name}, {"label", info.label}, {"fragile", info.fragile},
                  {"points", objectPoints(perception, info.label)}, {"reference_point", nullptr}};
    for (const auto& m : perception.markers)
      if (m.object.label == info.label && m.hasMarker()) {
        const Eigen::Vector3d p = m.marker().base;
        if (const auto off = markerOffItsPoints(p, entry["points"]))
          return makeError("the marker of " + info.name + " " + plan::formatPoint(p) + " lies " +
                           plan::formatNumber(*off * 100, 1) + " cm from " + info.name +
                           "'s own points (moved off the object), so the case's truth would put " + info.name +
                           " where it is not, and a reference plan made before the move misses the goal computed "
                           "from the moved marker: put the marker back on the object (Ctrl+Z) or run the loop "
                           "again, then save the case");
        entry["reference_point"] = pointJson(p);
        places.push_back({{"name", info.name}, {"point", pointJson(p)}});
        places.push_back({{"name", "above " + info.name}, {"point", pointJson(p + Eigen::Vector3d(0, 0, kAboveM))}});
      }
    objects.push_back(entry);
  }
  for (const auto& clause : goal.clauses)
    if (clause.kind == plan::GoalKind::At) places.push_back({{"name", "destination"}, {"point", pointJson(clause.point)}});
  const json truth = {{"truth", "authored"},
                      {"note", "authored in the workbench: object points and reference points are the perception the "
                               "operator accepted, the reference plan is the operator's"},
                      {"task", 0},
                      {"seed", 0},
                      {"task_text", c.taskText},
                      {"objects", objects},
                      {"hook", nullptr},
                      {"goal", goalJson(goal, scene)},
                      {"reference_plan", plan::planToJson(c.reference)},
                      {"places", places}};

  // Written beside `dir` first and checked as `eval --cases` will read it: the reference plan
  // must reach its goal on the scene the case saves (perceived/scene.json), not only on the
  // workbench's. A marker the operator dragged away from the points the plan was made for gives
  // a case whose own reference fails; it is refused and nothing is left behind.
  std::error_code ec;
  if (fs::exists(dir, ec) && (!fs::is_directory(dir, ec) ||
                              (!fs::is_empty(dir, ec) && !fs::exists(fs::path(dir) / "truth.json", ec))))
    return makeError(dir + ": holds other files than an evaluation case; choose a new folder");
  const std::string staging = dir + ".writing";
  fs::remove_all(staging, ec);
  auto written = [&]() -> Status {
    if (auto st = ensureDirectory(staging); !st) return st;
    if (auto st = perception::writePerceptionOutputs(perception, staging + "/perceived"); !st) return st;
    try {
      if (!gw::image::imwrite(staging + "/rgb.png", perception.frame.bgr)) return makeError(dir + "/rgb.png: cannot write the image");
    } catch (const cv::Exception& e) {
      return makeError(dir + "/rgb.png: " + e.what());
    }
    if (auto st = writeFile(staging + "/truth.json", dumpLenient(truth, 1) + "\n"); !st) return st;
    auto saved = plan::loadScene(staging + "/perceived/scene.json");
    if (!saved) return makeError("the case's scene cannot be read back: " + saved.error());
    const plan::Verification back = plan::verifyPlan(c.reference, *saved, c.taskText, settings);
    if (!back.taskSuccess || !back.clean()) {
      std::string why;
      for (const auto& u : back.goal.unmet) why += (why.empty() ? "" : "; ") + u;
      for (const auto& f : back.findings) why += (why.empty() ? "" : "; ") + f.message;
      return makeError("the reference plan does not reach its goal on the scene the case saves" +
                       (why.empty() ? std::string() : " (" + why + ")") +
                       "; a marker moved after the plan was made is the usual cause (the steps still aim at the "
                       "old point): run the loop again or edit the plan to the moved markers, then save the case");
    }
    return {};
  }();
  if (!written) {
    fs::remove_all(staging, ec);
    return written;
  }
  fs::remove_all(dir, ec);
  fs::rename(staging, dir, ec);
  if (ec) return makeError(dir + ": the case could not be put in place: " + ec.message());
  return {};
}

Result<std::vector<std::string>> findAuthoredCases(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return makeError(dir + ": no such folder of evaluation cases");
  if (fs::exists(fs::path(dir) / "truth.json")) return std::vector<std::string>{dir};
  std::vector<std::string> cases;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_directory() && fs::exists(entry.path() / "truth.json")) cases.push_back(entry.path().string());
  if (ec) return makeError(dir + ": " + ec.message());
  if (cases.empty()) return makeError(dir + ": holds no evaluation case (a folder with a truth.json)");
  std::sort(cases.begin(), cases.end());
  return cases;
}

}  // namespace gw::eval
