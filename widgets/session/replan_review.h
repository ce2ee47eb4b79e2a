// A re-plan under the operator's review (issue 25): the whole new plan against the plan whose
// first K steps ran, row by row. The first K rows are done (they ran: shown locked, never
// edited); each remaining row is unchanged (its approval carries over), changed (the old action
// beside the new) or added, and the old plan's removed steps are listed apart. The operator
// approves every changed and added row, then confirms the whole; only a confirmation given at
// the draft's current revision, with the executed prefix as it ran, lets Send go on from step
// K+1. The objects the scene change moved come with it, for the views to mark. No widgets: the
// plan editor's table model and the workbench read it, and tests/session/replan_review_test.cpp
// checks it on its own.
#pragma once

#include "core/result.h"
#include "document/plan_draft.h"
#include "loop/replan.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace gw::ui {

enum class ReplanRow { Done, Unchanged, Changed, Added };
const char* replanRowName(ReplanRow row);  // "done", "unchanged", "changed", "added"

// An object the scene change moved: where its marker was (the approved scene) and is now.
struct MovedObject {
  std::string name;
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();  // base frame
  Eigen::Vector2d fromPx = Eigen::Vector2d::Zero(), toPx = Eigen::Vector2d::Zero();  // image pixels
  double byM = 0;
};

class ReplanReview {
 public:
  // The rows of `newPlan` (the whole plan, VLM format) against `oldPlan` after `executed` steps,
  // classified by `diff` (loop::diffPlans of the two). Fails, naming what, when either is no plan
  // (no task_steps list of steps with an action), when the new plan has no step after the
  // executed ones, or when the new plan's first `executed` steps are not the old plan's.
  // A remaining step the diff does not name is taken as changed (it needs an approval).
  static Result<ReplanReview> make(const nlohmann::json& oldPlan, const nlohmann::json& newPlan, std::size_t executed,
                                   const loop::PlanDiff& diff, std::vector<MovedObject> moved = {});

  std::size_t executed() const { return executed_; }  // K
  std::size_t size() const { return rows_.size(); }
  ReplanRow row(std::size_t i) const { return rows_.at(i).kind; }
  // The row's action before the re-plan: the same text for done and unchanged rows, the old
  // step's for a changed one, "" for an added one.
  const std::string& oldAction(std::size_t i) const { return rows_.at(i).oldAction; }
  const std::string& oldStepId(std::size_t i) const { return rows_.at(i).oldStepId; }
  bool needsApproval(std::size_t i) const;  // changed or added
  std::vector<std::size_t> rowsToApprove() const;
  std::vector<std::size_t> rowsCarriedOver() const;  // done and unchanged
  // The old plan's steps the new plan dropped: (old step id, action).
  const std::vector<std::pair<std::string, std::string>>& removed() const { return removed_; }
  const std::vector<MovedObject>& moved() const { return moved_; }
  const nlohmann::json& oldPlan() const { return oldPlan_; }
  const nlohmann::json& newPlan() const { return newPlan_; }
  const loop::PlanDiff& diff() const { return diff_; }

  // "" while the draft's first K steps are the executed ones (same actions, in order), else which
  // step differs: the approval of a re-plan never covers an edited prefix.
  std::string prefixProblem(const document::PlanDraft& draft) const;
  // Why the whole may not be confirmed now: the draft is not this plan any more (its step
  // count), the prefix was edited, changed or added rows not approved (named), or the draft's
  // own blockers (the verifier's findings, rejected steps); "" when it may.
  std::string confirmBlocker(const document::PlanDraft& draft) const;
  void confirm(std::uint64_t revision) { confirmedAt_ = revision; }
  // Confirmed at `revision` (a later edit of the draft takes the confirmation back).
  bool confirmedAt(std::uint64_t revision) const { return confirmedAt_ != 0 && confirmedAt_ == revision; }
  bool confirmed() const { return confirmedAt_ != 0; }
  // The confirmed re-plan went out with a Send: it is not under review any more.
  void markSent() { sent_ = true; }
  bool sent() const { return sent_; }

  // "after step 1: 2 changed (2, 5), 1 added (3), 0 removed, 6 unchanged"
  std::string summary() const;
  // For the archive: {"after_step", "diff", "moved": [{name, from, to, by_m}]}.
  nlohmann::json toJson() const;

 private:
  struct Row {
    ReplanRow kind = ReplanRow::Changed;
    std::string stepId, oldStepId, oldAction;
  };
  std::size_t executed_ = 0;
  std::vector<Row> rows_;
  std::vector<std::pair<std::string, std::string>> removed_;
  std::vector<MovedObject> moved_;
  nlohmann::json oldPlan_, newPlan_;
  loop::PlanDiff diff_;
  std::uint64_t confirmedAt_ = 0;
  bool sent_ = false;
};

}  // namespace gw::ui
