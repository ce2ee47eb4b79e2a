#include "session/plan_editing.h"

#include <QUndoCommand>

#include <utility>
#include <vector>

namespace gw::ui {

// A plan edit: the whole draft before and after. Undo and redo restore a snapshot, which is a
// plan change, so approvals given in between go stale (a snapshot's approvals are from an earlier
// revision: restoring one never puts an approval back into force).
class SnapshotCommand : public QUndoCommand {
 public:
  SnapshotCommand(PlanEditing& editing, std::vector<document::DraftStep> before, std::vector<document::DraftStep> after,
                  const QString& label)
      : QUndoCommand(label), editing_(editing), before_(std::move(before)), after_(std::move(after)) {}

  void undo() override { apply(before_, QStringLiteral("undo: ")); }
  void redo() override {
    if (first_) {  // pushEdit applied the edit already, through the draft's own checks
      first_ = false;
      return;
    }
    apply(after_, QStringLiteral("redo: "));
  }

 private:
  void apply(const std::vector<document::DraftStep>& steps, const QString& what) {
    const nlohmann::json was = editing_.draft_.toJson();
    editing_.draft_.restore(steps);
    editing_.decided(QStringLiteral("edit"), what + text(), was, editing_.draft_.toJson());
  }

  PlanEditing& editing_;
  std::vector<document::DraftStep> before_, after_;
  bool first_ = true;
};

namespace {

std::string text(const QString& s) { return s.toStdString(); }
std::size_t index(int row) { return row < 0 ? static_cast<std::size_t>(-1) : static_cast<std::size_t>(row); }

}  // namespace

PlanEditing::PlanEditing(QObject* parent) : QObject(parent) {
  draft_.setListeners([this](bool structural) { emit draftAboutToChange(structural); },
                      [this](bool structural) { emit draftChanged(structural); });
  stack_.setUndoLimit(500);
}

bool PlanEditing::pushEdit(const QString& label, const std::function<Status()>& edit) {
  auto before = draft_.snapshot();
  const nlohmann::json was = draft_.toJson();
  if (auto st = edit(); !st) {
    emit editRefused(QString::fromStdString(st.error()));
    return false;
  }
  stack_.push(new SnapshotCommand(*this, std::move(before), draft_.snapshot(), label));
  decided(QStringLiteral("edit"), label, was, draft_.toJson());
  return true;
}

bool PlanEditing::applyApproval(const QString& decision, const QString& label, const std::function<Status()>& edit) {
  const nlohmann::json plan = draft_.toJson();
  if (auto st = edit(); !st) {
    emit editRefused(QString::fromStdString(st.error()));
    return false;
  }
  decided(decision, label, plan, plan);
  return true;
}

bool PlanEditing::setAction(int row, const QString& t) {
  if (row >= 0 && row < static_cast<int>(draft_.size()) && draft_.step(index(row)).actionText == text(t).c_str())
    return true;  // nothing changed: no undo entry, approvals stay
  return pushEdit(tr("Edit step %1").arg(row + 1), [&] { return draft_.setAction(index(row), text(t)); });
}

bool PlanEditing::setDescription(int row, const QString& t) {
  return pushEdit(tr("Describe step %1").arg(row + 1),
                  [&] { return draft_.setDescription(index(row), text(t)); });
}

bool PlanEditing::insertStep(int row, const QString& t) {
  return pushEdit(tr("Add step %1").arg(row + 1), [&] { return draft_.insertStep(index(row), text(t)); });
}

bool PlanEditing::removeStep(int row) {
  return pushEdit(tr("Delete step %1").arg(row + 1), [&] { return draft_.removeStep(index(row)); });
}

bool PlanEditing::moveStep(int from, int to) {
  return pushEdit(tr("Move step %1 to %2").arg(from + 1).arg(to + 1),
                  [&] { return draft_.moveStep(index(from), index(to)); });
}

bool PlanEditing::approve(int row) {
  return applyApproval(QStringLiteral("approve"), tr("Approve step %1").arg(row + 1),
                       [&] { return draft_.approve(index(row)); });
}

bool PlanEditing::reject(int row) {
  return applyApproval(QStringLiteral("reject"), tr("Reject step %1").arg(row + 1),
                       [&] { return draft_.reject(index(row)); });
}

bool PlanEditing::approveAll() {
  return applyApproval(QStringLiteral("approve"), tr("Approve all steps"), [&] { return draft_.approveAll(); });
}

bool PlanEditing::rejectAll() {
  return applyApproval(QStringLiteral("reject"), tr("Reject all steps"), [&] { return draft_.rejectAll(); });
}

void PlanEditing::loadPlan(const plan::Plan& plan, int sourceIteration) {
  stack_.clear();
  draft_.load(plan, sourceIteration);
}

void PlanEditing::clearPlan() {
  stack_.clear();
  draft_.clear();
}

}  // namespace gw::ui
