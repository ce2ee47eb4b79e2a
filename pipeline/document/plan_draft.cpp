#include "document/plan_draft.h"
#include "core/encoding.h"

#include <algorithm>
#include <cctype>
#include <set>

namespace gw::document {

const char* stepStateName(StepState state) {
  switch (state) {
    case StepState::Pending: return "pending";
    case StepState::Approved: return "approved";
    case StepState::Stale: return "stale";
    case StepState::Rejected: return "rejected";
    case StepState::Used: return "used";
  }
  return "pending";
}

namespace {

std::string trimmed(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// The parse of an edited action, or the message that refuses the edit.
Result<plan::ActionParse> parseEdit(const std::string& text) {
  if (text.size() > plan::kMaxActionChars)
    return makeError("the action is longer than " + std::to_string(plan::kMaxActionChars) +
                     " characters");
  const std::string t = trimmed(text);
  if (t.empty()) return makeError("the action is empty");
  plan::ActionParse parse = plan::parseAction(t);
  if (!parse.ok()) {
    const plan::ParseError& e = *parse.error;
    return makeError("not an action (" + e.kind + " at column " + std::to_string(e.column) +
                     "): " + e.message);
  }
  return parse;
}

}  // namespace

void PlanDraft::setListeners(Listener aboutToChange, Listener changed) {
  aboutToChange_ = std::move(aboutToChange);
  changed_ = std::move(changed);
}

void PlanDraft::begin(bool structural) const {
  if (aboutToChange_) aboutToChange_(structural);
}

void PlanDraft::reverify() {
  verified_ = static_cast<bool>(verifier_);
  verification_ = verified_ ? verifier_(toPlan()) : plan::Verification{};
}

void PlanDraft::bump(const std::string& cause) {
  ++revision_;
  constexpr std::size_t kMaxChanges = 256;
  if (changes_.size() >= kMaxChanges) changes_.erase(changes_.begin(), changes_.begin() + kMaxChanges / 2);
  changes_.emplace_back(revision_, cause);
}

std::vector<std::string> PlanDraft::causesSince(std::uint64_t revision) const {
  std::vector<std::string> out;
  for (const auto& [r, cause] : changes_)
    if (r > revision && std::find(out.begin(), out.end(), cause) == out.end()) out.push_back(cause);
  if (out.empty()) out.push_back("the scene or the plan changed");  // older than the record kept
  return out;
}

void PlanDraft::planChanged(bool structural, const char* cause) {
  bump(cause);
  reverify();
  if (changed_) changed_(structural);
}

void PlanDraft::setVerifier(Verifier verifier) {
  begin(false);
  verifier_ = std::move(verifier);
  reverify();
  if (changed_) changed_(false);
}

void PlanDraft::load(const plan::Plan& plan, int sourceIteration) {
  begin(true);
  changes_.clear();
  steps_.clear();
  for (const auto& s : plan.steps) {
    if (steps_.size() >= plan::kMaxPlanSteps) break;
    DraftStep d;
    d.actionText = truncateUtf8(s.actionText, plan::kMaxActionChars);
    d.description = s.description;
    d.parse = s.parse;
    d.sourceIteration = sourceIteration;
    d.sourceStepId = s.id;
    steps_.push_back(std::move(d));
  }
  planChanged(true);
}

void PlanDraft::clear() {
  begin(true);
  steps_.clear();
  planChanged(true);
}

StepState PlanDraft::state(std::size_t i) const {
  const DraftStep& s = steps_.at(i);
  switch (s.approval) {
    case Approval::Pending: return StepState::Pending;
    case Approval::Rejected: return StepState::Rejected;
    case Approval::Approved: return s.approvedAt == revision_ ? StepState::Approved : StepState::Stale;
    case Approval::Used: return StepState::Used;
  }
  return StepState::Pending;
}

Status PlanDraft::checkIndex(std::size_t i, const char* what) const {
  if (i < steps_.size()) return {};
  return makeError(std::string(what) + ": there is no step " + std::to_string(i + 1) + " (the plan has " +
                   std::to_string(steps_.size()) + ")");
}

Status PlanDraft::setAction(std::size_t i, const std::string& text) {
  if (auto st = checkIndex(i, "edit"); !st) return st;
  auto parse = parseEdit(text);
  if (!parse) return makeError("step " + stepId(i) + ": " + parse.error());
  begin(false);
  steps_[i].actionText = trimmed(text);
  steps_[i].parse = std::move(parse).value();
  planChanged(false);
  return {};
}

Status PlanDraft::setDescription(std::size_t i, const std::string& text) {
  if (auto st = checkIndex(i, "edit"); !st) return st;
  if (text.size() > 4000) return makeError("step " + stepId(i) + ": the description is too long");
  begin(false);
  steps_[i].description = text;
  planChanged(false);
  return {};
}

Status PlanDraft::insertStep(std::size_t at, const std::string& text) {
  if (at > steps_.size()) return makeError("insert: position " + std::to_string(at + 1) + " is past the end");
  if (steps_.size() >= plan::kMaxPlanSteps)
    return makeError("insert: a plan holds at most " + std::to_string(plan::kMaxPlanSteps) + " steps");
  auto parse = parseEdit(text);
  if (!parse) return makeError("new step: " + parse.error());
  DraftStep d;
  d.actionText = trimmed(text);
  d.parse = std::move(parse).value();
  begin(true);
  steps_.insert(steps_.begin() + static_cast<std::ptrdiff_t>(at), std::move(d));
  planChanged(true);
  return {};
}

Status PlanDraft::removeStep(std::size_t i) {
  if (auto st = checkIndex(i, "delete"); !st) return st;
  begin(true);
  steps_.erase(steps_.begin() + static_cast<std::ptrdiff_t>(i));
  planChanged(true);
  return {};
}

Status PlanDraft::moveStep(std::size_t from, std::size_t to) {
  if (auto st = checkIndex(from, "move"); !st) return st;
  if (auto st = checkIndex(to, "move"); !st) return st;
  if (from == to) return makeError("move: step " + stepId(from) + " is already there");
  begin(true);
  DraftStep moved = std::move(steps_[from]);
  steps_.erase(steps_.begin() + static_cast<std::ptrdiff_t>(from));
  steps_.insert(steps_.begin() + static_cast<std::ptrdiff_t>(to), std::move(moved));
  planChanged(true);
  return {};
}

Status PlanDraft::approve(std::size_t i) {
  if (auto st = checkIndex(i, "approve"); !st) return st;
  if (!steps_[i].parse.ok())
    return makeError("step " + stepId(i) + " cannot be approved: it is not an action; edit it first");
  begin(false);
  steps_[i].approval = Approval::Approved;
  steps_[i].approvedAt = revision_;
  if (changed_) changed_(false);
  return {};
}

Status PlanDraft::reject(std::size_t i) {
  if (auto st = checkIndex(i, "reject"); !st) return st;
  begin(false);
  steps_[i].approval = Approval::Rejected;
  steps_[i].approvedAt = 0;
  if (changed_) changed_(false);
  return {};
}

Status PlanDraft::approveAll() {
  if (steps_.empty()) return makeError("approve all: the plan has no steps");
  for (std::size_t i = 0; i < steps_.size(); ++i)
    if (!steps_[i].parse.ok())
      return makeError("approve all: step " + stepId(i) + " is not an action; edit or delete it first");
  begin(false);
  for (auto& s : steps_) {
    s.approval = Approval::Approved;
    s.approvedAt = revision_;
  }
  if (changed_) changed_(false);
  return {};
}

Status PlanDraft::rejectAll() {
  if (steps_.empty()) return makeError("reject all: the plan has no steps");
  begin(false);
  for (auto& s : steps_) {
    s.approval = Approval::Rejected;
    s.approvedAt = 0;
  }
  if (changed_) changed_(false);
  return {};
}

void PlanDraft::frameChanged(Verifier verifier) {
  begin(false);
  if (verifier) verifier_ = std::move(verifier);
  planChanged(false, "a frame was perceived since (the scene changed)");
}

void PlanDraft::markersChanged(Verifier verifier) {
  begin(false);
  if (verifier) verifier_ = std::move(verifier);
  planChanged(false, "a marker was moved or an object named since");
}

void PlanDraft::revokeApprovals(const std::string& why) {
  begin(false);
  bump(why);
  if (changed_) changed_(false);
}

void PlanDraft::markSent() {
  begin(false);
  for (auto& s : steps_)
    if (s.approval == Approval::Approved) s.approval = Approval::Used;
  if (changed_) changed_(false);
}

void PlanDraft::restore(std::vector<DraftStep> steps) {
  if (steps.size() > plan::kMaxPlanSteps) steps.resize(plan::kMaxPlanSteps);
  begin(true);
  steps_ = std::move(steps);
  planChanged(true, "the plan was edited (undo or redo)");
}

plan::Plan PlanDraft::toPlan() const {
  plan::Plan p;
  for (std::size_t i = 0; i < steps_.size(); ++i)
    p.steps.push_back({stepId(i), steps_[i].description, steps_[i].actionText, steps_[i].parse});
  p.flagComplete = true;
  return p;
}

nlohmann::json PlanDraft::toJson() const { return plan::planToJson(toPlan()); }

std::vector<plan::Finding> PlanDraft::findingsFor(std::size_t i) const {
  std::vector<plan::Finding> out;
  const std::string id = stepId(i);
  for (const auto& f : verification_.findings)
    if (f.stepId == id) out.push_back(f);
  return out;
}

std::vector<plan::Finding> PlanDraft::planFindings() const {
  std::vector<plan::Finding> out;
  for (const auto& f : verification_.findings) {
    bool namesStep = false;
    for (std::size_t i = 0; i < steps_.size() && !namesStep; ++i) namesStep = f.stepId == stepId(i);
    if (!namesStep) out.push_back(f);
  }
  return out;
}

namespace {

std::string joined(const std::vector<std::string>& parts, const char* separator) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

std::string stepList(const std::vector<std::size_t>& rows) {
  std::vector<std::string> ids;
  for (std::size_t r : rows) ids.push_back(PlanDraft::stepId(r));
  return joined(ids, ", ");
}

std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::vector<std::string> PlanDraft::sendBlockers() const { return blockers(false); }

std::string PlanDraft::sendBlocker() const { return joined(blockers(false), "; "); }

std::string PlanDraft::holdBlocker() const { return joined(blockers(true), "; "); }

std::vector<std::string> PlanDraft::blockers(bool usedCounts) const {
  if (steps_.empty()) return {"there is no plan to send"};
  std::vector<std::string> out;
  if (!verified_) out.push_back("no scene to verify the plan against");
  std::vector<std::size_t> notActions, pending, stale, rejected, used;
  std::uint64_t oldestStale = revision_, oldestUsed = revision_;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    if (!steps_[i].parse.ok()) {
      notActions.push_back(i);
      continue;
    }
    switch (state(i)) {
      case StepState::Pending: pending.push_back(i); break;
      case StepState::Stale:
        stale.push_back(i);
        oldestStale = std::min(oldestStale, steps_[i].approvedAt);
        break;
      case StepState::Rejected: rejected.push_back(i); break;
      case StepState::Used:
        if (!usedCounts) {
          used.push_back(i);
          oldestUsed = std::min(oldestUsed, steps_[i].approvedAt);
        } else if (steps_[i].approvedAt != revision_) {
          stale.push_back(i);
          oldestStale = std::min(oldestStale, steps_[i].approvedAt);
        }
        break;
      case StepState::Approved: break;
    }
  }
  if (!notActions.empty())
    out.push_back(counted(notActions.size(), "step is", "steps are") + " not an action (" + stepList(notActions) +
                  "): edit or delete them");
  if (!rejected.empty()) out.push_back(counted(rejected.size(), "step", "steps") + " rejected (" + stepList(rejected) + ")");
  std::set<std::size_t> withFindings;
  std::size_t planLevel = 0;
  for (const auto& f : verification_.findings) {
    bool named = false;
    for (std::size_t i = 0; i < steps_.size() && !named; ++i)
      if (f.stepId == stepId(i)) withFindings.insert(i), named = true;
    if (!named) ++planLevel;
  }
  if (!withFindings.empty())
    out.push_back("the verifier found problems on " + counted(withFindings.size(), "step", "steps") + " (" +
                  stepList({withFindings.begin(), withFindings.end()}) + ")");
  if (planLevel) out.push_back("the verifier found " + counted(planLevel, "problem", "problems") + " with the whole plan");
  if (!stale.empty())
    out.push_back(counted(stale.size(), "approval", "approvals") + " stale (" + stepList(stale) +
                  "): " + joined(causesSince(oldestStale), ", ") + ": approve again");
  if (!pending.empty()) out.push_back(counted(pending.size(), "step", "steps") + " not approved (" + stepList(pending) + ")");
  if (!used.empty()) {
    std::string why = counted(used.size(), "approval", "approvals") + " (" + stepList(used) +
                      ") already used by a Send (the plan ran, was stopped or went stale)";
    if (oldestUsed != revision_) why += "; since then " + joined(causesSince(oldestUsed), ", ");
    out.push_back(why + ": approve again to send again");
  }
  return out;
}

std::string actionName(const std::string& text) {
  const std::string t = trimmed(text);
  const auto open = t.find('(');
  return trimmed(open == std::string::npos ? t : t.substr(0, open));
}

std::string actionParameters(const std::string& text) {
  const std::string t = trimmed(text);
  const auto open = t.find('(');
  const auto close = t.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close <= open) return "";
  return trimmed(t.substr(open + 1, close - open - 1));
}

std::string joinAction(const std::string& name, const std::string& parameters) {
  return trimmed(name) + "(" + trimmed(parameters) + ")";
}

}  // namespace gw::document
