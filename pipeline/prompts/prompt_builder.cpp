#include "prompts/prompt_builder.h"
#include "core/encoding.h"
#include "core/numbers.h"

#include <cmath>

using nlohmann::json;

namespace gw::prompts {

namespace {

std::string fixed(double v, int decimals) {
  if (std::fabs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0;  // never print "-0.000"
  return formatFixed(v, decimals);
}

std::string shortNumber(double v) { return formatGeneral(v); }

json pointArray(const Eigen::Vector3d& p) {
  return json::array({std::round(p.x() * 1000) / 1000, std::round(p.y() * 1000) / 1000, std::round(p.z() * 1000) / 1000});
}

json markersJson(const plan::Scene& scene) {
  json markers = json::array();
  int index = 1;
  for (const auto& o : scene.objects) {
    json m = {{"index", index++},
              {"name", o.name},
              {"label", o.label},
              {"fragile", o.fragile},
              {"position", formatPoint(o.marker)},
              {"pixel", formatPixel(o.markerPx)},
              {"confidence", fixed(o.confidence, 2)}};
    // The box the object's measured points fill: stated to every backend, since the offline
    // planner plans with it (context "objects" carries the same numbers).
    if (o.extent) m["extent"] = "from " + formatPoint(o.extent->min) + " to " + formatPoint(o.extent->max);
    markers.push_back(std::move(m));
  }
  return markers;
}

json objectsJson(const plan::Scene& scene) {
  json objects = json::array();
  for (const auto& o : scene.objects) {
    json j = {{"name", o.name}, {"label", o.label}, {"fragile", o.fragile}, {"position", pointArray(o.marker)}};
    if (o.extent) j["extent_min"] = pointArray(o.extent->min), j["extent_max"] = pointArray(o.extent->max);
    objects.push_back(j);
  }
  return objects;
}

void addSceneFacts(json& context, const plan::Scene* given) {
  static const plan::Scene kEmpty;
  const plan::Scene& scene = given ? *given : kEmpty;
  context["markers"] = markersJson(scene);
  context["objects"] = objectsJson(scene);
  json unmarked = json::array();
  for (const auto& o : scene.unmarked) unmarked.push_back({{"name", o.name}, {"label", o.label}});
  context["unmarked"] = unmarked;
  context["image"] = {{"width", scene.width}, {"height", scene.height}};
  if (scene.tablePlane) {
    const Eigen::Vector4d& p = *scene.tablePlane;
    // A horizontal table (normal along z) is easier to state as a height.
    if (std::fabs(p[2]) > 0.9 * p.head<3>().norm() && p.head<3>().norm() > 0)
      context["table_height_m"] = fixed(-p[3] / p[2], 3);
  }
}

Result<models::ChatRequest> fill(const PromptLibrary& library, const std::string& templateName, const json& context) {
  auto tmpl = library.loadTemplate(templateName);
  if (!tmpl) return Error{tmpl.error()};
  models::ChatRequest request;
  auto system = tmpl->system.render(context);
  if (!system) return Error{system.error()};
  auto user = tmpl->user.render(context);
  if (!user) return Error{user.error()};
  request.system = std::move(system.value());
  request.user = std::move(user.value());
  if (!tmpl->schemaFile.empty()) {
    auto schema = library.loadSchema(tmpl->schemaFile);
    if (!schema) return Error{schema.error()};
    request.responseSchema = std::move(schema.value());
    std::string name = tmpl->schemaFile.substr(0, tmpl->schemaFile.find('.'));
    request.schemaName = truncateUtf8(name, 64);
  }
  request.context = context;
  return request;
}

// A plan that continues executed steps (a re-plan): where the arm is and what it holds, so that
// the model plans only what remains ({"start_state": {"executed", "effector", "held"}}).
void addPrefixState(json& context, const plan::VerifierSettings& limits) {
  if (!limits.prefix || !limits.home) return;
  json state = {{"executed", limits.prefix->executed}, {"effector", formatPoint(*limits.home)},
                {"effector_position", pointArray(*limits.home)}};
  state["held"] = limits.prefix->held;  // "" when the gripper is empty (a false section)
  context["start_state"] = state;
}

}  // namespace

std::string formatPoint(const Eigen::Vector3d& p) {
  return "[" + fixed(p.x(), 3) + ", " + fixed(p.y(), 3) + ", " + fixed(p.z(), 3) + "]";
}

std::string formatPixel(const Eigen::Vector2d& px) {
  return "[" + fixed(px.x(), 0) + ", " + fixed(px.y(), 0) + "]";
}

json limitsJson(const plan::VerifierSettings& limits) {
  auto range = [](double lo, double hi) { return "[" + shortNumber(lo) + ", " + shortNumber(hi) + "]"; };
  const Eigen::Vector3d& lo = limits.safeZone.min;
  const Eigen::Vector3d& hi = limits.safeZone.max;
  return {{"max_grip_force_n", limits.maxForceN},
          {"fragile_grip_force_n", limits.fragileForceN},
          {"min_obstacle_distance_m", limits.obstacleClearance},
          {"safe_zone", {{"min", pointArray(lo)}, {"max", pointArray(hi)}}},
          {"safe_x", range(lo.x(), hi.x())},
          {"safe_y", range(lo.y(), hi.y())},
          {"safe_z", range(lo.z(), hi.z())}};
}

json vlmTemplateContext(const VlmPromptInputs& in) {
  json context = {{"kind", "vlm"},
                  {"strategy", in.strategy},
                  {"task", in.task},
                  {"iteration", in.iteration},
                  {"constraints", limitsJson(in.limits)},
                  {"feedback", in.feedback}};
  addSceneFacts(context, in.scene);
  addPrefixState(context, in.limits);
  json history = json::array();
  for (const auto& h : in.history) {
    json entry = {{"iteration", h.iteration}, {"output", h.output}, {"feedback", h.feedback}};
    if (h.confidence >= 0) entry["confidence"] = fixed(h.confidence, 2);
    history.push_back(entry);
  }
  context["history"] = history;
  if (in.roi) {
    json roi = {{"center", formatPixel(in.roi->centerPx)}, {"radius", fixed(in.roi->radiusPx, 0)},
                {"measured", in.roi->measured}};
    if (in.roi->measured) roi["point"] = formatPoint(in.roi->pointBase), roi["confidence"] = fixed(in.roi->confidence, 2);
    context["roi"] = roi;
  }
  return context;
}

json supervisorTemplateContext(const SupervisorPromptInputs& in) {
  json context = {{"kind", "supervisor"},
                  {"task", in.task},
                  {"iteration", in.iteration},
                  {"constraints", limitsJson(in.limits)}};
  context["vlm_output"] = in.vlmOutput.is_null() ? in.vlmRaw
                                                 : in.vlmOutput.dump(2, ' ', false, json::error_handler_t::replace);
  addSceneFacts(context, in.scene);
  json history = json::array();
  for (std::size_t i = 0; i < in.feedbackHistory.size(); ++i)
    history.push_back({{"number", i + 1}, {"text", in.feedbackHistory[i]}});
  context["has_feedback_history"] = !history.empty();  // a list section would repeat its heading
  context["feedback_history"] = history;
  return context;
}

const std::vector<std::string>& vlmStrategies() {
  static const std::vector<std::string> all = {"direct", "iterative", "cot"};
  return all;
}

bool isVlmStrategy(const std::string& name) {
  for (const auto& s : vlmStrategies())
    if (s == name) return true;
  return false;
}

std::string vlmStrategyList() { return "direct, iterative or cot"; }

Result<models::ChatRequest> buildVlmRequest(const PromptLibrary& library, const VlmPromptInputs& inputs) {
  if (!isVlmStrategy(inputs.strategy))
    return makeError("unknown strategy '" + inputs.strategy + "' (" + vlmStrategyList() + ")");
  if (inputs.task.find_first_not_of(" \t\r\n") == std::string::npos) return makeError("the task text is empty");
  auto request = fill(library, inputs.strategy, vlmTemplateContext(inputs));
  if (!request) return request;
  request->images = inputs.images;
  request->temperature = inputs.temperature;
  request->maxTokens = inputs.maxTokens;
  return request;
}

Result<models::ChatRequest> buildSupervisorRequest(const PromptLibrary& library, const SupervisorPromptInputs& inputs) {
  if (inputs.vlmOutput.is_null() && inputs.vlmRaw.empty()) return makeError("there is no VLM output to supervise");
  auto request = fill(library, "supervisor", supervisorTemplateContext(inputs));
  if (!request) return request;
  request->temperature = inputs.temperature;
  request->maxTokens = inputs.maxTokens;
  return request;
}

}  // namespace gw::prompts
