// The single-dimension adjustment: how confident the supervisor is in each step, and which one
// correction the next prompt asks for (the most severe first, then the least confident step),
// skipping any that would repeat or contradict the feedback history.
#pragma once

#include "loop/feedback.h"
#include "loop/supervisor.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"

#include <optional>
#include <string>
#include <vector>

namespace gw::loop {

struct StepConfidence {
  std::string stepId;
  double confidence = 1.0;
  std::string reason;  // what lowered it
};

// Per step: lowered by the verifier's findings on it, by the SLM's suggestions on it, and by the
// perception confidence of the marker its coordinates come from.
std::vector<StepConfidence> stepConfidences(const plan::Plan& plan,
                                            const plan::Verification& verification,
                                            const SupervisorAnswer& answer,
                                            const plan::Scene& scene);

// Candidates in the order they are offered: those a cached correction is known to fix, then by
// severity (highest first), then by the confidence of their step (lowest first), then by the
// plan's order. When the verifier found nothing but the overall confidence is not above `tau`,
// the least confident step becomes a "re-examine" candidate.
std::vector<Suggestion> rankSuggestions(const SupervisorAnswer& answer,
                                        const std::vector<StepConfidence>& steps,
                                        const std::vector<Suggestion>& cached, double tau);

struct Choice {
  std::optional<Correction> correction;
  std::vector<std::string> skipped;  // why candidates were passed over
};

Choice chooseCorrection(const std::vector<Suggestion>& ranked, const FeedbackHistory& history,
                        int iteration);

}  // namespace gw::loop
