#include "session/replan_review.h"

#include "core/json_geometry.h"
#include "plan/plan.h"

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

namespace gw::ui {
namespace {

std::string idList(const std::vector<std::string>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + ids[i];
  return out;
}

}  // namespace

const char* replanRowName(ReplanRow row) {
  switch (row) {
    case ReplanRow::Done: return "done";
    case ReplanRow::Unchanged: return "unchanged";
    case ReplanRow::Changed: return "changed";
    case ReplanRow::Added: return "added";
  }
  return "changed";
}

Result<ReplanReview> ReplanReview::make(const nlohmann::json& oldPlan, const nlohmann::json& newPlan,
                                        std::size_t executed, const loop::PlanDiff& diff, std::vector<MovedObject> moved) {
  auto olds = plan::planFromJson(oldPlan, "the plan before the re-plan");
  if (!olds) return Error{olds.error()};
  auto news = plan::planFromJson(newPlan, "the re-planned plan");
  if (!news) return Error{news.error()};
  if (news->steps.size() <= executed || olds->steps.size() < executed)
    return makeError("the re-planned plan has " + std::to_string(news->steps.size()) + " steps and the old one " +
                     std::to_string(olds->steps.size()) + ": after the " + std::to_string(executed) +
                     " executed steps at least one must remain");
  for (std::size_t i = 0; i < executed; ++i)
    if (olds->steps[i].actionText != news->steps[i].actionText)
      return makeError("the re-planned plan's step " + news->steps[i].id + " (" + news->steps[i].actionText +
                       ") is not the executed step " + olds->steps[i].id + " (" + olds->steps[i].actionText + ")");
  ReplanReview r;
  r.executed_ = executed;
  r.oldPlan_ = oldPlan;
  r.newPlan_ = newPlan;
  r.diff_ = diff;
  r.moved_ = std::move(moved);
  std::map<std::string, std::string> oldText;  // old step id -> action
  for (const auto& s : olds->steps) oldText[s.id] = s.actionText;
  std::map<std::string, std::string> renumbered;  // new id -> old id
  for (const auto& m : diff.renumbered)
    if (m.is_object()) renumbered[m.value("step_id", std::string())] = m.value("old_step_id", std::string());
  std::map<std::string, std::pair<std::string, std::string>> changed;  // new id -> (old id, old text)
  for (const auto& c : diff.details)
    if (c.is_object())
      changed[c.value("step_id", std::string())] = {c.value("old_step_id", std::string()), c.value("old", std::string())};
  const std::set<std::string> unchanged(diff.unchanged.begin(), diff.unchanged.end());
  std::set<std::string> added;
  for (const auto& a : diff.added)
    if (a.is_object()) added.insert(a.value("step_id", std::string()));
  for (std::size_t i = 0; i < news->steps.size(); ++i) {
    const plan::PlanStep& s = news->steps[i];
    Row row;
    row.stepId = s.id;
    if (i < executed) {
      row.kind = ReplanRow::Done;
      row.oldStepId = olds->steps[i].id;
      row.oldAction = olds->steps[i].actionText;
    } else if (unchanged.count(s.id)) {
      row.kind = ReplanRow::Unchanged;
      row.oldStepId = renumbered.count(s.id) ? renumbered[s.id] : s.id;
      row.oldAction = oldText.count(row.oldStepId) ? oldText[row.oldStepId] : s.actionText;
    } else if (added.count(s.id)) {
      row.kind = ReplanRow::Added;
    } else {  // changed, or a step the diff does not name: it needs the operator either way
      row.kind = ReplanRow::Changed;
      if (changed.count(s.id)) std::tie(row.oldStepId, row.oldAction) = changed[s.id];
    }
    r.rows_.push_back(std::move(row));
  }
  for (const std::string& id : diff.removed) r.removed_.emplace_back(id, oldText.count(id) ? oldText[id] : std::string());
  return r;
}

bool ReplanReview::needsApproval(std::size_t i) const {
  const ReplanRow k = row(i);
  return k == ReplanRow::Changed || k == ReplanRow::Added;
}

std::vector<std::size_t> ReplanReview::rowsToApprove() const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < rows_.size(); ++i)
    if (needsApproval(i)) out.push_back(i);
  return out;
}

std::vector<std::size_t> ReplanReview::rowsCarriedOver() const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < rows_.size(); ++i)
    if (!needsApproval(i)) out.push_back(i);
  return out;
}

std::string ReplanReview::prefixProblem(const document::PlanDraft& draft) const {
  if (draft.size() < executed_)
    return "the plan has " + std::to_string(draft.size()) + " steps, fewer than the " + std::to_string(executed_) +
           " that ran";
  for (std::size_t i = 0; i < executed_; ++i)
    if (draft.step(i).actionText != rows_[i].oldAction)
      return "executed step " + document::PlanDraft::stepId(i) + " was edited (it ran as " + rows_[i].oldAction +
             ", the plan now says " + draft.step(i).actionText + ")";
  return {};
}

std::string ReplanReview::confirmBlocker(const document::PlanDraft& draft) const {
  if (draft.size() != rows_.size())
    return "the plan has " + std::to_string(draft.size()) + " steps, the re-plan under review " +
           std::to_string(rows_.size()) + ": reject the re-plan or re-plan again";
  if (std::string p = prefixProblem(draft); !p.empty()) return "refused: " + p;
  std::vector<std::string> waiting;
  for (std::size_t i : rowsToApprove())
    if (draft.state(i) != document::StepState::Approved) waiting.push_back(document::PlanDraft::stepId(i));
  if (!waiting.empty())
    return "approve the changed and added step" + std::string(waiting.size() > 1 ? "s " : " ") + idList(waiting) +
           " first";
  return draft.sendBlocker();
}

std::string ReplanReview::summary() const {
  std::vector<std::string> changed, added;
  std::size_t unchanged = 0;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (rows_[i].kind == ReplanRow::Changed) changed.push_back(document::PlanDraft::stepId(i));
    if (rows_[i].kind == ReplanRow::Added) added.push_back(document::PlanDraft::stepId(i));
    if (rows_[i].kind == ReplanRow::Unchanged) ++unchanged;
  }
  std::vector<std::string> removed;
  for (const auto& r : removed_) removed.push_back(r.first);
  auto part = [](std::size_t n, const char* what, const std::vector<std::string>& ids) {
    return std::to_string(n) + " " + what + (ids.empty() ? "" : " (" + idList(ids) + ")");
  };
  return "after step " + std::to_string(executed_) + ": " + part(changed.size(), "changed", changed) + ", " +
         part(added.size(), "added", added) + ", " + part(removed.size(), "removed", removed) + ", " +
         std::to_string(unchanged) + " unchanged";
}

nlohmann::json ReplanReview::toJson() const {
  nlohmann::json moved = nlohmann::json::array();
  for (const auto& m : moved_)
    moved.push_back({{"name", m.name}, {"from", gw::toJson(m.from, 4)}, {"to", gw::toJson(m.to, 4)}, {"by_m", m.byM}});
  return {{"after_step", executed_}, {"diff", diff_.toJson()}, {"moved", moved}};
}

}  // namespace gw::ui
