#include "loop/template_prompts.h"

#include "prompts/prompt_builder.h"

#include <memory>

namespace gw::loop {

namespace {

RobotConstraints constraintsOf(const plan::VerifierSettings& s) {
  RobotConstraints c;
  c.maxGripForceN = s.maxForceN;
  c.fragileGripForceN = s.fragileForceN;
  c.minObstacleDistanceM = s.obstacleClearance;
  c.safeMin = s.safeZone.min;
  c.safeMax = s.safeZone.max;
  return c;
}

// The prompts stage refuses objects without a marker; the verifier's scene has skipped them.
Result<PromptScene> promptSceneOf(const plan::Scene& scene) {
  nlohmann::json raw = scene.raw;
  if (raw.is_object() && raw.contains("objects") && raw["objects"].is_array()) {
    nlohmann::json kept = nlohmann::json::array();
    for (const auto& o : raw["objects"])
      if (o.is_object() && o.contains("marker_base") && !o["marker_base"].is_null()) kept.push_back(o);
    raw["objects"] = kept;
  }
  return promptSceneFromJson(raw, scene.path.empty() ? std::string("scene") : scene.path);
}

Result<std::shared_ptr<const PromptLibrary>> libraryAt(const std::string& folder) {
  auto library = PromptLibrary::standard(folder);
  if (!library) return Error{library.error()};
  return std::make_shared<const PromptLibrary>(std::move(library).value());
}

}  // namespace

Result<VlmRequestBuilder> templateVlmPrompt(const std::string& promptsFolder,
                                            const plan::VerifierSettings& limits) {
  auto library = libraryAt(promptsFolder);
  if (!library) return Error{library.error()};
  const RobotConstraints constraints = constraintsOf(limits);
  return VlmRequestBuilder([library = *library, constraints](const VlmTurn& turn) -> Result<ChatRequest> {
    if (!turn.input || !turn.input->scene) return makeError("a VLM turn without its scene");
    auto scene = promptSceneOf(*turn.input->scene);
    if (!scene) return Error{scene.error()};
    VlmPromptInputs in;
    in.strategy = turn.strategy;
    in.task = turn.input->task;
    in.scene = std::move(scene).value();
    in.constraints = constraints;
    for (const auto& h : turn.history) in.history.push_back({h.iteration, h.output, h.feedback, h.confidence});
    in.feedback = turn.feedback;
    if (!turn.knownCorrections.empty()) {
      in.feedback += (in.feedback.empty() ? "" : " ") + std::string("Corrections that fixed this task before:");
      for (const auto& k : turn.knownCorrections) in.feedback += " " + k + ";";
    }
    if (turn.roi) {
      RegionOfInterest roi;
      roi.centerPx = turn.roi->requestedPx;
      roi.radiusPx = turn.roi->radiusPx;
      roi.measured = turn.roi->measured;
      roi.pointBase = turn.roi->base;
      roi.confidence = turn.roi->confidence;
      in.roi = roi;
    }
    in.images = turn.input->images;
    in.iteration = turn.iteration;
    return buildVlmRequest(*library, in);
  });
}

Result<SupervisorRenderer> templateSupervisorRenderer(const std::string& promptsFolder,
                                                      const plan::VerifierSettings& limits) {
  auto library = libraryAt(promptsFolder);
  if (!library) return Error{library.error()};
  const RobotConstraints constraints = constraintsOf(limits);
  return SupervisorRenderer([library = *library, constraints](const SupervisorTurn& turn,
                                                               const plan::Scene& sceneIn) -> Result<ChatRequest> {
    auto scene = promptSceneOf(sceneIn);
    if (!scene) return Error{scene.error()};
    SupervisorPromptInputs in;
    in.task = turn.task;
    in.vlmOutput = turn.plan;
    in.vlmRaw = turn.raw;
    in.scene = std::move(scene).value();
    in.constraints = constraints;
    in.feedbackHistory = turn.feedbackHistory;
    in.iteration = turn.iteration;
    return buildSupervisorRequest(*library, in);
  });
}

SupervisorRequestBuilder boundTo(SupervisorRenderer renderer, const plan::Scene& scene) {
  return [renderer = std::move(renderer), &scene](const SupervisorTurn& turn) { return renderer(turn, scene); };
}

}  // namespace gw::loop
