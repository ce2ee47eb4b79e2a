#include "loop/loop.h"
#include "core/json_limits.h"

#include "plan/format.h"

#include <algorithm>
#include <cmath>

namespace gw::loop {

namespace {

// "step 3: use at most 5 N" unless the text names its step already.
std::string withStep(const Correction& c) {
  if (c.stepId.empty() || c.text.rfind("step ", 0) == 0) return c.text;
  return "step " + c.stepId + ": " + c.text;
}

class LoopRun {
 public:
  LoopRun(const LoopInput& input, const LoopSettings& settings, const LoopCollaborators& with)
      : in_(input), s_(settings), with_(with), supervisor_(with.slm, with.supervisorPrompt) {}

  Result<LoopOutcome> run();

 private:
  const LoopInput& in_;
  const LoopSettings& s_;
  const LoopCollaborators& with_;
  Supervisor supervisor_;
  FeedbackHistory history_;
  std::vector<Suggestion> cached_;
  LoopOutcome out_;
  std::optional<Eigen::Vector2d> lastRoi_;

  void emit(LoopEventType type, const Iteration* it, nlohmann::json data) const {
    if (!with_.listener) return;
    with_.listener(LoopEvent{type, it ? it->index : 0, it ? it->kind : "", std::move(data)});
  }
  void warn(const std::string& text) {
    out_.warnings.push_back(text);
    emit(LoopEventType::Warning, nullptr, {{"text", text}});
  }
  bool cancelled() const { return with_.cancel && with_.cancel->load(); }

  VlmTurn turnFor(int index, const std::string& kind, const std::string& feedback) const;
  Result<bool> ask(Iteration& it, const VlmTurn& turn);  // false: the call itself failed
  void evaluate(Iteration& it);
  bool acceptable(const Iteration& it) const;
  std::string composeFeedback(const Iteration& it) const;
  void decide(Iteration& it);
  void record(const Iteration& it);
  Result<bool> fallback();
  int bestIteration() const;
  void finish(const std::string& outcome, const std::string& reason, int finalIndex);
  void rememberFixes();
};

VlmTurn LoopRun::turnFor(int index, const std::string& kind, const std::string& feedback) const {
  VlmTurn t;
  t.input = &in_;
  t.iteration = index;
  t.kind = kind;
  t.strategy = s_.strategy;
  t.feedback = feedback;
  for (const auto& it : out_.iterations)
    t.history.push_back({it.index, it.hasPlan ? dumpLenient(plan::planToJson(it.plan)) : it.reply.raw,
                         it.supervisor.promptForVlm, it.supervisor.confidence});
  if (!out_.iterations.empty()) t.roi = out_.iterations.back().roi;
  if (index == 1)
    for (const auto& c : cached_) t.knownCorrections.push_back(c.text);
  return t;
}

Result<bool> LoopRun::ask(Iteration& it, const VlmTurn& turn) {
  auto request = with_.vlmPrompt(turn);
  if (!request) return makeError("the prompt for iteration " + std::to_string(it.index) +
                                 " could not be built: " + request.error());
  it.request = *request;
  emit(LoopEventType::IterationStarted, &it,
       {{"prompt", it.request.user}, {"system", it.request.system}, {"feedback", turn.feedback}});
  auto reply = with_.vlm->chat(it.request, with_.cancel);
  if (!reply) {
    it.error = "the VLM backend " + with_.vlm->name() + " failed: " + reply.error();
    emit(LoopEventType::VlmAnswered, &it, {{"error", it.error}});
    return false;
  }
  it.reply = *reply;
  emit(LoopEventType::VlmAnswered, &it,
       {{"backend", it.reply.backend}, {"model", it.reply.model}, {"raw", it.reply.raw},
        {"parsed", it.reply.parsed}, {"latency_ms", it.reply.latencyMs},
        {"answer_error", it.reply.answerError}});
  return true;
}

void LoopRun::evaluate(Iteration& it) {
  auto planned = plan::planFromJson(it.reply.parsed, "the VLM's answer");
  if (planned) {
    it.hasPlan = true;
    it.plan = std::move(planned).value();
    it.verification = plan::verifyPlan(it.plan, *in_.scene, in_.task, s_.verifier);
  } else {
    it.error = it.reply.answerError.empty() ? planned.error() : it.reply.answerError;
    plan::Finding f;
    f.kind = "unparsable_answer";
    f.severity = 3;
    f.message = "the answer is not a plan: " + it.error;
    f.suggestion = "answer with one JSON object with task_steps, as the instructions say";
    f.correction = {{"dimension", "format"}};
    it.verification.findings.push_back(std::move(f));
  }
  emit(LoopEventType::Findings, &it, plan::toJson(it.verification));
  it.flagComplete = it.plan.flagComplete.value_or(s_.strategy != "iterative") && it.hasPlan;
  if (it.hasPlan && it.plan.roi) {
    it.roi = mapRoi(*it.plan.roi, *in_.scene, s_.roiRadiusPx);
    it.roiConverged = lastRoi_ && (*it.plan.roi - *lastRoi_).norm() < s_.roiEpsilonPx;
    lastRoi_ = it.plan.roi;
  }
  SupervisorTurn turn{it.index, in_.task, it.reply.parsed, it.reply.raw, history_.lines()};
  it.supervisor = supervisor_.review(turn, it.verification, with_.cancel);
  if (!it.supervisor.slmError.empty()) warn("iteration " + std::to_string(it.index) + ": " + it.supervisor.slmError);
  it.steps = stepConfidences(it.plan, it.verification, it.supervisor, *in_.scene);
}

// Why an accepted round was accepted, in one line: what the outcome's reason says.
static std::string acceptedWhy(const Iteration& it, double tau) {
  std::string why = "iteration " + std::to_string(it.index) + ": the verifier found no problem";
  if (it.verification.goal.known) why += " (the goal, " + it.verification.goal.description + ", would be reached)";
  why += " and the supervisor's confidence " + plan::formatNumber(it.supervisor.confidence) + " is above " +
         plan::formatNumber(tau);
  return why;
}

bool LoopRun::acceptable(const Iteration& it) const {
  return it.hasPlan && it.verification.clean() && it.supervisor.slmError.empty() &&
         it.supervisor.confidence > s_.tau && it.flagComplete && (!it.roi || it.roiConverged);
}

std::string LoopRun::composeFeedback(const Iteration& it) const {
  std::string text;
  if (it.correction) {
    text = "Change one thing: " + withStep(*it.correction) + ".";
  } else if (!it.flagComplete) {
    text = "Continue: the plan is not complete yet.";
  } else if (it.roi && !it.roiConverged) {
    text = "Look again at the region of interest and confirm it or refine it.";
  }
  if (it.roi && it.roi->measured)
    text += " The region you asked about at [" + plan::formatNumber(it.roi->requestedPx.x(), 0) +
            ", " + plan::formatNumber(it.roi->requestedPx.y(), 0) + "] is the measured point " +
            plan::formatPoint(it.roi->base) + " of " + it.roi->object + " (confidence " +
            plan::formatNumber(it.roi->confidence) + ").";
  const auto earlier = history_.lines();
  if (!earlier.empty()) {
    text += " Keep the earlier corrections:";
    for (std::size_t i = 0; i < earlier.size(); ++i)
      text += " " + std::to_string(i + 1) + ") " + earlier[i] + ";";
  }
  if (it.correction) text += " Change nothing else.";
  const auto first = text.find_first_not_of(' ');
  return first == std::string::npos ? std::string() : text.substr(first);
}

void LoopRun::decide(Iteration& it) {
  it.accepted = acceptable(it);
  if (!it.accepted) {
    const auto ranked = rankSuggestions(it.supervisor, it.steps, cached_, s_.tau);
    const Choice choice = chooseCorrection(ranked, history_, it.index);
    for (const auto& why : choice.skipped) warn("iteration " + std::to_string(it.index) + ": skipped " + why);
    it.correction = choice.correction;
  }
  it.supervisor.promptForVlm = it.accepted ? std::string() : composeFeedback(it);
  nlohmann::json data = it.supervisor.toJson();
  data["accepted"] = it.accepted;
  data["correction"] = it.correction ? it.correction->toJson() : nlohmann::json();
  emit(LoopEventType::SupervisorAnswered, &it, data);
  if (it.correction) history_.add(*it.correction);
}

void LoopRun::record(const Iteration& it) {
  if (!with_.recorder) return;
  if (auto st = with_.recorder->record(in_, it); !st) warn("the archive did not record iteration " +
                                                          std::to_string(it.index) + ": " + st.error());
}

int LoopRun::bestIteration() const {
  int best = -1;
  auto score = [](const Iteration& it) {
    int severity = 0;
    for (const auto& f : it.verification.findings) severity += f.severity;
    return std::make_pair(severity, -it.supervisor.confidence);
  };
  for (std::size_t i = 0; i < out_.iterations.size(); ++i) {
    const Iteration& it = out_.iterations[i];
    if (!it.hasPlan || it.plan.steps.empty()) continue;
    if (best < 0 || score(it) <= score(out_.iterations[static_cast<std::size_t>(best)]))
      best = static_cast<int>(i);
  }
  return best;
}

void LoopRun::finish(const std::string& outcome, const std::string& reason, int finalIndex) {
  out_.outcome = outcome;
  out_.reason = reason;
  out_.finalIteration = finalIndex;
  if (finalIndex >= 0)
    out_.finalPlan = plan::planToJson(out_.iterations[static_cast<std::size_t>(finalIndex)].plan);
  if (outcome == "accepted") rememberFixes();
  if (with_.recorder)
    if (auto st = with_.recorder->finish(out_); !st) warn("the archive did not record the outcome: " + st.error());
  emit(outcome == "accepted" ? LoopEventType::Accepted : LoopEventType::NeedsOperator, nullptr,
       {{"reason", reason}, {"final_plan", out_.finalPlan}, {"final_iteration", finalIndex}});
}

// A correction fixed its problem when the next round no longer has that finding on that step.
void LoopRun::rememberFixes() {
  if (!with_.feedback) return;
  for (std::size_t i = 0; i + 1 < out_.iterations.size(); ++i) {
    const auto& c = out_.iterations[i].correction;
    if (!c || c->source == "loop") continue;
    const auto& next = out_.iterations[i + 1].verification.findings;
    const bool gone = std::none_of(next.begin(), next.end(), [&](const plan::Finding& f) {
      return f.kind == c->kind && f.stepId == c->stepId;
    });
    if (gone && c->source != "slm")
      if (auto st = with_.feedback->remember(in_.task, *in_.scene, *c); !st)
        warn("the feedback cache did not keep a correction: " + st.error());
  }
}

Result<bool> LoopRun::fallback() {
  const int best = bestIteration();
  if (best < 0) return false;
  const Iteration& from = out_.iterations[static_cast<std::size_t>(best)];
  const auto least = std::min_element(from.steps.begin(), from.steps.end(), [](const auto& a, const auto& b) {
    return a.confidence < b.confidence;
  });
  if (least == from.steps.end()) return false;
  std::string action;
  for (const auto& step : from.plan.steps)
    if (step.id == least->stepId) action = step.actionText;
  emit(LoopEventType::FallbackStarted, nullptr,
       {{"best_iteration", from.index}, {"step_id", least->stepId}, {"confidence", least->confidence},
        {"reason", least->reason}});
  std::string feedback = "Start again from the best plan so far (iteration " + std::to_string(from.index) +
                         "): " + dumpLenient(plan::planToJson(from.plan)) + ". Correct only step " +
                         least->stepId + " (" + action + "), the least certain one" +
                         (least->reason.empty() ? std::string(".") : ": " + least->reason + ".");
  for (const auto& line : history_.lines()) feedback += " Keep: " + line + ";";
  Iteration it;
  it.index = static_cast<int>(out_.iterations.size()) + 1;
  it.kind = "fallback";
  VlmTurn turn = turnFor(it.index, "fallback", feedback);
  turn.revertTo = plan::planToJson(from.plan);
  auto asked = ask(it, turn);
  if (!asked) return Error{asked.error()};
  if (*asked) {
    evaluate(it);
    it.accepted = acceptable(it);
  }
  it.supervisor.promptForVlm = it.accepted ? std::string() : feedback;
  emit(LoopEventType::SupervisorAnswered, &it, it.supervisor.toJson());
  out_.iterations.push_back(std::move(it));
  record(out_.iterations.back());
  return out_.iterations.back().accepted;
}

Result<LoopOutcome> LoopRun::run() {
  if (with_.feedback) cached_ = with_.feedback->knownCorrections(in_.task, *in_.scene);
  if (with_.recorder)
    if (auto st = with_.recorder->begin(in_, s_); !st) warn("the archive did not open a session: " + st.error());
  emit(LoopEventType::Started, nullptr, {{"task", in_.task}, {"settings", s_.toJson()}});
  std::string feedback;
  int stoppedAt = 0;  // the round after which no new correction was left, 0 when none
  for (int i = 1; i <= s_.maxIterations; ++i) {
    if (cancelled()) {
      finish("needs_operator", "cancelled by the operator", bestIteration());
      return out_;
    }
    Iteration it;
    it.index = i;
    auto asked = ask(it, turnFor(i, "iteration", feedback));
    if (!asked) return Error{asked.error()};
    if (!*asked) {
      out_.iterations.push_back(std::move(it));
      record(out_.iterations.back());
      finish("needs_operator", out_.iterations.back().error, bestIteration());
      return out_;
    }
    evaluate(it);
    decide(it);
    feedback = it.supervisor.promptForVlm;
    const bool accepted = it.accepted;
    const bool stuck = !accepted && !it.correction && it.flagComplete &&
                       (!it.roi || it.roiConverged) && it.supervisor.slmError.empty();
    // A VLM that answers no steps but names its issues says it cannot plan the task: asking again
    // would bring the same answer (the offline planner is deterministic), so the operator is told
    // at once what it understood. An incomplete answer repeated word for word after "continue"
    // ends the rounds too (the fallback still gets its one try).
    const bool givesUp = !accepted && it.hasPlan && it.plan.steps.empty() && it.plan.issues.is_array() &&
                         !it.plan.issues.empty();
    const bool repeated = !accepted && !it.flagComplete && !out_.iterations.empty() && !it.reply.raw.empty() &&
                          out_.iterations.back().reply.raw == it.reply.raw;
    std::string givesUpWhy;
    if (it.plan.issues.is_array())
      for (const auto& issue : it.plan.issues)
        givesUpWhy += (givesUpWhy.empty() ? "" : "; ") + (issue.is_string() ? issue.get<std::string>() : dumpLenient(issue));
    out_.iterations.push_back(std::move(it));
    record(out_.iterations.back());
    if (accepted) {
      finish("accepted", acceptedWhy(out_.iterations.back(), s_.tau), static_cast<int>(out_.iterations.size()) - 1);
      return out_;
    }
    if (givesUp) {
      finish("needs_operator", "the VLM could not plan the task: " + givesUpWhy, bestIteration());
      return out_;
    }
    if (repeated) {
      warn("iteration " + std::to_string(i) + ": the VLM gave the same answer as in iteration " +
           std::to_string(i - 1));
      stoppedAt = i;
      break;
    }
    if (stuck) {
      warn("iteration " + std::to_string(i) + ": every remaining correction was asked before");
      stoppedAt = i;
      break;
    }
  }
  if (s_.fallback && !cancelled()) {
    auto fixed = fallback();
    if (!fixed) return Error{fixed.error()};
    if (*fixed) {
      finish("accepted", "after the fallback, " + acceptedWhy(out_.iterations.back(), s_.tau),
             static_cast<int>(out_.iterations.size()) - 1);
      return out_;
    }
  }
  const std::string why = stoppedAt > 0 ? "no new correction was left after iteration " + std::to_string(stoppedAt)
                                         : "no plan was accepted within " + std::to_string(s_.maxIterations) + " iterations";
  finish("needs_operator", why + (s_.fallback ? " and the fallback did not fix it" : ""), bestIteration());
  return out_;
}

}  // namespace

Result<LoopOutcome> runSupervisionLoop(const LoopInput& input, const LoopSettings& settings,
                                       const LoopCollaborators& with) {
  if (!with.vlm) return makeError("the supervision loop needs a VLM backend");
  if (!with.vlmPrompt) return makeError("the supervision loop needs a prompt builder");
  if (!input.scene) return makeError("the supervision loop needs a scene");
  if (with.slm && !with.supervisorPrompt)
    return makeError("a supervisor model needs a supervisor prompt builder");
  if (settings.maxIterations < 1 || settings.maxIterations > 100)
    return makeError("the number of iterations must be between 1 and 100");
  if (!(settings.tau >= 0 && settings.tau < 1)) return makeError("tau must be in [0, 1)");
  return LoopRun(input, settings, with).run();
}

}  // namespace gw::loop
