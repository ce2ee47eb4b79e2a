#include "eval/truth.h"
#include "core/json_limits.h"

#include "core/encoding.h"
#include "core/files.h"
#include "core/json_geometry.h"

namespace gw::eval {

namespace {

constexpr std::size_t kMaxTruthPoints = 2'000'000;

Result<std::vector<Eigen::Vector3d>> pointsFromJson(const nlohmann::json& j, const std::string& where) {
  std::vector<Eigen::Vector3d> out;
  if (j.is_null()) return out;
  if (!j.is_array()) return makeError(where + ": expected a list of [x, y, z]");
  if (j.size() > kMaxTruthPoints) return makeError(where + ": more than " + std::to_string(kMaxTruthPoints) + " points");
  out.reserve(j.size());
  for (const auto& p : j) {
    auto v = vector3FromJson(p, where);
    if (!v) return Error{v.error()};
    out.push_back(*v);
  }
  return out;
}

}  // namespace

const TruthObject* Truth::find(const std::string& name) const {
  for (const auto& o : objects)
    if (o.truth.name == name) return &o;
  return nullptr;
}

std::vector<ObjectTruth> Truth::taskObjects() const {
  std::vector<ObjectTruth> out;
  const std::string goalText = dumpLenient(goal);
  for (const auto& o : objects)
    if (goalText.find("\"" + o.truth.name + "\"") != std::string::npos) out.push_back(o.truth);
  return out;
}

Result<Truth> truthFromJson(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) return makeError(origin + ": truth must be a JSON object");
  Truth t;
  try {
    // Whole numbers only: a double such as 7e34 converted to an integer is undefined behaviour.
    const nlohmann::json& task = j.at("task");
    const nlohmann::json& seed = j.at("seed");
    if (!task.is_number_integer() || task.get<std::int64_t>() < 0 || task.get<std::int64_t>() > 1000000)
      return makeError(origin + ": task must be a whole number from 0 (an authored case), not " + truncateUtf8(task.dump(), 40));
    if (!seed.is_number_unsigned())
      return makeError(origin + ": seed must be a whole number of 0 or more, not " + truncateUtf8(seed.dump(), 40));
    t.task = static_cast<int>(task.get<std::int64_t>());
    t.seed = seed.get<std::uint64_t>();
    t.taskText = j.at("task_text").get<std::string>();
    t.goal = j.at("goal");
    t.referencePlan = j.at("reference_plan");
    if (auto hook = vector3FromJson(j.at("hook"), origin + " hook"); hook) t.hook = *hook;
    for (const auto& o : j.at("objects")) {
      TruthObject obj;
      obj.truth.name = o.at("name").get<std::string>();
      obj.fragile = o.value("fragile", false);
      if (o.contains("pose")) {
        auto pose = transformFromJson(o.at("pose"), origin + " objects." + obj.truth.name + ".pose");
        if (!pose) return Error{pose.error()};
        obj.pose = *pose;
      }
      auto points = pointsFromJson(o.value("points", nlohmann::json()), origin + " objects." + obj.truth.name + ".points");
      if (!points) return Error{points.error()};
      obj.truth.points = std::move(points).value();
      if (!o.at("reference_point").is_null()) {
        auto ref = vector3FromJson(o.at("reference_point"), origin + " reference_point");
        if (!ref) return Error{ref.error()};
        obj.truth.reference = *ref;
      }
      auto grasps = pointsFromJson(o.value("grasp_points", nlohmann::json()), origin + " grasp_points");
      if (!grasps) return Error{grasps.error()};
      obj.graspPoints = std::move(grasps).value();
      t.objects.push_back(std::move(obj));
    }
    for (const auto& p : j.at("places")) {
      auto point = vector3FromJson(p.at("point"), origin + " places");
      if (!point) return Error{point.error()};
      t.places.push_back({p.at("name").get<std::string>(), *point});
    }
  } catch (const nlohmann::json::exception& e) {
    return makeError(origin + ": not a worldgen truth file: " + e.what());
  }
  return t;
}

Result<Truth> loadTruth(const std::string& path) {
  auto text = readFile(path);
  if (!text) return Error{text.error()};
  nlohmann::json j = parseJsonOrDiscarded(*text, path);
  if (j.is_discarded()) return makeError(path + ": not valid JSON");
  return truthFromJson(j, path);
}

}  // namespace gw::eval
