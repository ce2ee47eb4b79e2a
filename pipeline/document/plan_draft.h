// The operator's working copy of a plan: steps edited, approved or rejected, re-verified after
// every change, and the one place that decides whether the plan may be sent. No Qt on purpose:
// this is the logic that must never let an unapproved or unverified step through.
#pragma once

#include "core/result.h"
#include "plan/plan.h"
#include "plan/verifier.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gw::document {

// Used: the step was approved and that approval went out with a Send. Whatever became of the run
// (it ran to its end, was stopped, went stale), the approval never enables Send again: the
// operator approves again to send again.
enum class Approval { Pending, Approved, Rejected, Used };

// What a step shows: an approval counts only at the revision it was given at, and only once.
enum class StepState { Pending, Approved, Stale, Rejected, Used };
const char* stepStateName(StepState state);

struct DraftStep {
  std::string actionText;
  std::string description;
  plan::ActionParse parse;
  Approval approval = Approval::Pending;
  std::uint64_t approvedAt = 0;  // the draft's revision when the operator approved it
  int sourceIteration = -1;      // the loop iteration it came from; -1 when the operator wrote it
  std::string sourceStepId;      // its step_id in that iteration's answer
};

class PlanDraft {
 public:
  using Verifier = std::function<plan::Verification(const plan::Plan&)>;
  // `structural` is true when rows appear, vanish or move; false when only contents change.
  using Listener = std::function<void(bool structural)>;

  // Called before a change with the same flag, so that a table model can begin a reset.
  void setListeners(Listener aboutToChange, Listener changed);

  // The verifier against the current scene; an empty one blocks Send ("nothing to verify with").
  void setVerifier(Verifier verifier);

  // A new plan (from the loop or a file) replaces the draft; nothing is approved.
  void load(const plan::Plan& plan, int sourceIteration);
  void clear();

  std::size_t size() const { return steps_.size(); }
  bool empty() const { return steps_.empty(); }
  const DraftStep& step(std::size_t i) const { return steps_.at(i); }
  // Steps are numbered by position: what the verifier's findings and the robot see.
  static std::string stepId(std::size_t i) { return std::to_string(i + 1); }
  StepState state(std::size_t i) const;

  // Plan edits. Each is checked first (the text must be an action of the plan language, indices
  // in range); a refused edit changes nothing. Every accepted edit makes all approvals stale.
  Status setAction(std::size_t i, const std::string& text);
  Status setDescription(std::size_t i, const std::string& text);
  Status insertStep(std::size_t at, const std::string& text);
  Status removeStep(std::size_t i);
  Status moveStep(std::size_t from, std::size_t to);

  // Approvals: only a step that parses can be approved; approveAll approves every step or, when
  // one does not parse, none.
  Status approve(std::size_t i);
  Status reject(std::size_t i);
  Status approveAll();
  Status rejectAll();

  // The scene under the plan changed: approvals given before no longer count. The caller sets the
  // verifier for the new scene first (or passes it here).
  void frameChanged(Verifier verifier = {});
  void markersChanged(Verifier verifier = {});
  // The operator stopped everything: every approval is void. `why` is what Send's blocker names
  // as the cause of the stale approvals.
  void revokeApprovals(const std::string& why = "the operator pressed Stop");
  // The plan was sent: every approval in force is used up (Approval::Used). The revision stays,
  // so the run the approvals went out with is not stopped by it (holdBlocker()).
  void markSent();

  // Undo support: a whole-plan snapshot. Restoring it is a plan change, so approvals go stale;
  // approvals themselves are never undo steps (an undo or redo never gives or restores one).
  std::vector<DraftStep> snapshot() const { return steps_; }
  void restore(std::vector<DraftStep> steps);

  plan::Plan toPlan() const;
  nlohmann::json toJson() const;  // the VLM output format, steps numbered by position
  bool verified() const { return verified_; }
  const plan::Verification& verification() const { return verification_; }
  std::vector<plan::Finding> findingsFor(std::size_t i) const;
  std::vector<plan::Finding> planFindings() const;  // those that name no step

  bool canSend() const { return sendBlockers().empty(); }
  // Every reason Send is disabled (rejected, not actions, stale with what made them stale, not
  // approved, used by a Send, the verifier's findings by step); empty when it is enabled.
  std::vector<std::string> sendBlockers() const;
  // The same in one line, joined by "; "; "" when Send is enabled.
  std::string sendBlocker() const;
  // Why a plan already sent must stop: as sendBlocker(), but approvals used by that send count
  // (at the same revision). "" while the run may go on.
  std::string holdBlocker() const;
  std::uint64_t revision() const { return revision_; }

 private:
  std::vector<DraftStep> steps_;
  std::uint64_t revision_ = 1;
  Verifier verifier_;
  plan::Verification verification_;
  bool verified_ = false;
  Listener aboutToChange_, changed_;
  // What each revision bump was (the revision it made, the cause), for the stale approvals'
  // reason; the oldest are dropped past a bound.
  std::vector<std::pair<std::uint64_t, std::string>> changes_;

  Status checkIndex(std::size_t i, const char* what) const;
  void begin(bool structural) const;
  void planChanged(bool structural, const char* cause = "the plan was edited");  // bump, re-verify, notify
  void bump(const std::string& cause);
  std::vector<std::string> causesSince(std::uint64_t revision) const;
  void reverify();
  std::vector<std::string> blockers(bool usedCounts) const;
};

// The action's function name and the text between its outer parentheses, for the table's
// Action and Parameters columns; joinAction puts them back together.
std::string actionName(const std::string& text);
std::string actionParameters(const std::string& text);
std::string joinAction(const std::string& name, const std::string& parameters);

}  // namespace gw::document
