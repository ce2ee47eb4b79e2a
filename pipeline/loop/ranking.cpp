#include "loop/ranking.h"

#include "plan/format.h"

#include <algorithm>
#include <map>

namespace gw::loop {

namespace {

constexpr double kGroundingRadius = 0.05;  // m: a target this close to a marker uses its point

void lower(StepConfidence& s, double value, const std::string& reason) {
  if (value < s.confidence) {
    s.confidence = std::max(0.0, value);
    s.reason = reason;
  }
}

// The perception confidence of the measured point a step's coordinates come from, if any.
void lowerByGrounding(StepConfidence& s, const plan::PlanStep& step, const plan::Scene& scene) {
  if (!step.parse.ok()) return;
  const plan::Action& a = *step.parse.action;
  if (!a.object.empty()) {
    const int i = scene.find(a.object);
    if (i >= 0) {
      const auto& o = scene.objects[static_cast<std::size_t>(i)];
      lower(s, o.confidence, o.name + "'s marker has confidence " + plan::formatNumber(o.confidence));
    }
    return;
  }
  if (!a.position) return;
  for (const auto& o : scene.objects) {
    const double d = (o.marker - *a.position).norm();
    if (d <= kGroundingRadius)
      lower(s, o.confidence,
            "its target is " + plan::formatNumber(d) + " m from " + o.name +
                "'s marker, whose confidence is " + plan::formatNumber(o.confidence));
  }
}

}  // namespace

std::vector<StepConfidence> stepConfidences(const plan::Plan& plan,
                                            const plan::Verification& verification,
                                            const SupervisorAnswer& answer,
                                            const plan::Scene& scene) {
  std::vector<StepConfidence> out;
  for (const auto& step : plan.steps) {
    StepConfidence s;
    s.stepId = step.id;
    for (const auto& f : verification.findings)
      if (f.stepId == step.id)
        lower(s, 1.0 - f.confidence * f.severity / 5.0, f.message);
    for (const auto& g : answer.suggestions)
      if (g.source == "slm" && g.stepId == step.id)
        lower(s, 1.0 - g.confidence, "the supervisor model: " + g.text);
    lowerByGrounding(s, step, scene);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Suggestion> rankSuggestions(const SupervisorAnswer& answer,
                                        const std::vector<StepConfidence>& steps,
                                        const std::vector<Suggestion>& cached, double tau) {
  std::map<std::string, std::pair<double, std::size_t>> stepInfo;  // id -> (confidence, order)
  for (std::size_t i = 0; i < steps.size(); ++i)
    stepInfo[steps[i].stepId] = {steps[i].confidence, i};
  std::vector<Suggestion> ranked = answer.suggestions;
  // A known fix takes the place of the finding it fixed, in its words.
  for (auto& s : ranked)
    for (const auto& c : cached)
      if (s.source == "verifier" && c.kind == s.kind) {
        s.text = c.text;
        s.source = "cache";
      }
  // Only a clean plan needs it: with findings, re-examining a step repeats them in other words.
  const bool clean = std::none_of(ranked.begin(), ranked.end(), [](const Suggestion& s) {
    return s.source == "verifier" || s.source == "cache";
  });
  if (clean && !(answer.confidence > tau) && !steps.empty()) {
    const auto least = std::min_element(steps.begin(), steps.end(), [](const auto& a, const auto& b) {
      return a.confidence < b.confidence;
    });
    Suggestion review;
    review.id = "l1";
    review.source = "loop";
    review.kind = "low_confidence";
    review.stepId = least->stepId;
    review.severity = 1;
    review.confidence = 1.0 - least->confidence;
    review.text = "re-examine step " + least->stepId + " and correct it if needed" +
                  (least->reason.empty() ? std::string() : " (" + least->reason + ")");
    review.correction = {{"dimension", "review"}, {"step_id", least->stepId}};
    ranked.push_back(std::move(review));
  }
  auto info = [&](const Suggestion& s) {
    const auto it = stepInfo.find(s.stepId);
    return it == stepInfo.end() ? std::make_pair(1.0, steps.size()) : it->second;
  };
  std::stable_sort(ranked.begin(), ranked.end(), [&](const Suggestion& a, const Suggestion& b) {
    const bool ca = a.source == "cache", cb = b.source == "cache";
    if (ca != cb) return ca;
    if (a.severity != b.severity) return a.severity > b.severity;
    const auto ia = info(a), ib = info(b);
    if (ia.first != ib.first) return ia.first < ib.first;
    return ia.second < ib.second;
  });
  return ranked;
}

Choice chooseCorrection(const std::vector<Suggestion>& ranked, const FeedbackHistory& history,
                        int iteration) {
  Choice choice;
  for (const auto& s : ranked) {
    if (s.kind == "after_irrecoverable") continue;  // fixed by fixing the step before it
    Correction c = Correction::from(s, iteration);
    if (history.repeats(c)) {
      choice.skipped.push_back("'" + s.text + "' was asked before");
      continue;
    }
    if (const auto earlier = history.contradicts(c)) {
      choice.skipped.push_back("'" + s.text + "' contradicts the correction of iteration " +
                               std::to_string(earlier->iteration) + " ('" + earlier->text + "')");
      continue;
    }
    choice.correction = std::move(c);
    return choice;
  }
  return choice;
}

}  // namespace gw::loop
