#include "loop/template_prompts.h"

#include "prompts/prompt_builder.h"

#include <memory>

namespace gw::loop {

namespace {

Result<std::shared_ptr<const prompts::PromptLibrary>> libraryAt(const std::string& folder) {
  auto library = prompts::PromptLibrary::standard(folder);
  if (!library) return Error{library.error()};
  return std::make_shared<const prompts::PromptLibrary>(std::move(library).value());
}

}  // namespace

Result<VlmRequestBuilder> templateVlmPrompt(const std::string& promptsFolder,
                                            const plan::VerifierSettings& limits) {
  auto library = libraryAt(promptsFolder);
  if (!library) return Error{library.error()};
  return VlmRequestBuilder([library = *library, limits](const VlmTurn& turn) -> Result<models::ChatRequest> {
    if (!turn.input || !turn.input->scene) return makeError("a VLM turn without its scene");
    prompts::VlmPromptInputs in;
    in.strategy = turn.strategy;
    in.task = turn.input->task;
    in.scene = turn.input->scene;
    in.limits = limits;
    for (const auto& h : turn.history) in.history.push_back({h.iteration, h.output, h.feedback, h.confidence});
    in.feedback = turn.feedback;
    if (!turn.knownCorrections.empty()) {
      in.feedback += (in.feedback.empty() ? "" : " ") + std::string("Corrections that fixed this task before:");
      for (const auto& k : turn.knownCorrections) in.feedback += " " + k + ";";
    }
    if (turn.roi) {
      prompts::RegionOfInterest roi;
      roi.centerPx = turn.roi->requestedPx;
      roi.radiusPx = turn.roi->radiusPx;
      roi.measured = turn.roi->measured;
      roi.pointBase = turn.roi->base;
      roi.confidence = turn.roi->confidence;
      in.roi = roi;
    }
    in.images = turn.input->images;
    in.iteration = turn.iteration;
    return prompts::buildVlmRequest(*library, in);
  });
}

Result<SupervisorRenderer> templateSupervisorRenderer(const std::string& promptsFolder,
                                                      const plan::VerifierSettings& limits) {
  auto library = libraryAt(promptsFolder);
  if (!library) return Error{library.error()};
  return SupervisorRenderer([library = *library, limits](const SupervisorTurn& turn,
                                                          const plan::Scene& scene) -> Result<models::ChatRequest> {
    prompts::SupervisorPromptInputs in;
    in.task = turn.task;
    in.vlmOutput = turn.plan;
    in.vlmRaw = turn.raw;
    in.scene = &scene;
    in.limits = limits;
    in.feedbackHistory = turn.feedbackHistory;
    in.iteration = turn.iteration;
    return prompts::buildSupervisorRequest(*library, in);
  });
}

SupervisorRequestBuilder boundTo(SupervisorRenderer renderer, const plan::Scene& scene) {
  return [renderer = std::move(renderer), &scene](const SupervisorTurn& turn) { return renderer(turn, scene); };
}

}  // namespace gw::loop
