#include "eval/authored_case.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "plan/goal.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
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

  if (auto st = ensureDirectory(dir); !st) return st;
  if (auto st = perception::writePerceptionOutputs(perception, dir + "/perceived"); !st) return st;
  try {
    if (!gw::image::imwrite(dir + "/rgb.png", perception.frame.bgr)) return makeError(dir + "/rgb.png: cannot write the image");
  } catch (const cv::Exception& e) {
    return makeError(dir + "/rgb.png: " + e.what());
  }
  return writeFile(dir + "/truth.json", dumpLenient(truth, 1) + "\n");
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
