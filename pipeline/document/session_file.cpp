#include "document/session_file.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"

#include <cmath>

namespace gw::document {

namespace {

constexpr double kMaxPixel = 1e6;

bool isIndex(const nlohmann::json& j) { return j.is_number_unsigned() || (j.is_number_integer() && j.get<std::int64_t>() >= 0); }

std::optional<MarkerCorrection> correctionFromJson(const nlohmann::json& c) {
  if (!c.is_object() || !c.contains("object") || !isIndex(c["object"]) || !c.contains("px") || !c["px"].is_array() ||
      c["px"].size() != 2 || !c["px"][0].is_number() || !c["px"][1].is_number())
    return std::nullopt;
  const double x = c["px"][0].get<double>(), y = c["px"][1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > kMaxPixel || std::abs(y) > kMaxPixel) return std::nullopt;
  MarkerCorrection out;
  out.object = static_cast<std::size_t>(c["object"].get<std::uint64_t>());
  out.px = cv::Point(static_cast<int>(x), static_cast<int>(y));
  return out;
}

Result<StoppedRun> stoppedRunFromJson(const nlohmann::json& r) {
  if (!r.is_object() || !r.contains("plan") || !r.contains("steps_done") || !r.contains("target"))
    return makeError("it needs plan, steps_done and target");
  auto plan = plan::planFromJson(r["plan"], "its plan");
  if (!plan) return Error{plan.error()};
  const std::size_t steps = plan->steps.size();
  if (!isIndex(r["steps_done"]) || r["steps_done"].get<std::uint64_t>() < 1 ||
      r["steps_done"].get<std::uint64_t>() >= steps)
    return makeError("steps_done must be 1.." + std::to_string(steps > 0 ? steps - 1 : 0) + " (the plan has " +
                     std::to_string(steps) + " steps)");
  if (!r["target"].is_string() || r["target"].get<std::string>().empty() || r["target"].get<std::string>().size() > 2048)
    return makeError("target must be the robot's description");
  StoppedRun out;
  out.plan = r["plan"];
  out.stepsDone = static_cast<std::size_t>(r["steps_done"].get<std::uint64_t>());
  out.target = r["target"].get<std::string>();
  out.ended = !r.contains("ended") || !r["ended"].is_boolean() || r["ended"].get<bool>();
  out.replanUnderReview =
      r.contains("replan_under_review") && r["replan_under_review"].is_boolean() && r["replan_under_review"].get<bool>();
  return out;
}

}  // namespace

Result<SessionFile> sessionFromJson(const nlohmann::json& doc, const std::string& origin) {
  if (!doc.is_object() || !doc.contains("groundwork_session")) return makeError(origin + ": not a Groundwork session file");
  if (!doc["groundwork_session"].is_number_integer() || doc["groundwork_session"].get<std::int64_t>() < 1)
    return makeError(origin + ": groundwork_session must be a version number");
  if (doc["groundwork_session"].get<std::int64_t>() > kSessionVersion) return makeError(origin + ": written by a newer Groundwork");
  SessionFile s;
  if (doc.contains("inputs") && doc["inputs"].is_array())
    for (const auto& p : doc["inputs"])
      if (p.is_string() && !p.get<std::string>().empty()) s.inputs.push_back(p.get<std::string>());
  if (s.inputs.empty()) return makeError(origin + ": the session names no input");
  if (doc.contains("frame") && doc["frame"].is_number_integer()) {
    const auto f = doc["frame"].get<std::int64_t>();
    if (f >= 0 && f <= 100000000) s.frame = static_cast<int>(f);
    else s.warnings.push_back(origin + ": frame " + std::to_string(f) + " is not a frame number: the first is shown");
  }
  if (doc.contains("task") && doc["task"].is_string()) s.task = doc["task"].get<std::string>();
  if (doc.contains("marker_corrections") && doc["marker_corrections"].is_array()) {
    std::size_t i = 0;
    for (const auto& c : doc["marker_corrections"]) {
      if (auto m = correctionFromJson(c)) s.corrections.push_back(*m);
      else s.warnings.push_back(origin + ": marker correction " + std::to_string(i + 1) +
                                " is not {object, px: [x, y]} with finite pixels: left out");
      ++i;
    }
  }
  if (doc.contains("object_names") && doc["object_names"].is_array()) {
    const auto& names = doc["object_names"];
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& n = names[i];
      if (!n.is_object() || !n.contains("name") || !n["name"].is_string() || !n.contains("fragile") || !n["fragile"].is_boolean()) {
        s.warnings.push_back(origin + ": object name " + std::to_string(i + 1) + " is not {name, fragile}: left out");
        continue;
      }
      s.objectNames.push_back({i, n["name"].get<std::string>(), n["fragile"].get<bool>()});
    }
  }
  if (doc.contains("plan") && !doc["plan"].is_null()) {
    auto plan = plan::planFromJson(doc["plan"], origin + ": the session's plan");
    if (plan) s.plan = std::move(plan).value();
    else s.warnings.push_back(plan.error());
  }
  if (doc.contains("dialogue")) s.dialogue = doc["dialogue"];
  if (doc.contains("calibration") && doc["calibration"].is_object()) {
    const nlohmann::json& c = doc["calibration"];
    auto correction = transformFromJson(c.contains("correction") ? c["correction"] : nlohmann::json(),
                                        origin + ": calibration.correction");
    if (!correction) return Error{correction.error()};
    SessionCalibration cal;
    cal.correction = *correction;
    if (c.contains("label") && c["label"].is_string()) cal.label = c["label"].get<std::string>();
    s.calibration = cal;
  }
  if (doc.contains("recovery") && doc["recovery"].is_object() && doc["recovery"].contains("stopped_run")) {
    auto run = stoppedRunFromJson(doc["recovery"]["stopped_run"]);
    if (run) s.stoppedRun = std::move(run).value();
    else s.warnings.push_back(origin + ": the recovery file's stopped run is not restored: " + run.error());
  }
  return s;
}

Result<SessionFile> readSessionFile(const std::string& path) {
  auto text = readFile(path, kMaxSessionBytes);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, path, 256);  // a session nested a million deep is refused as it is read
  if (!parsed) return Error{parsed.error()};
  return sessionFromJson(*parsed, path);
}

}  // namespace gw::document
