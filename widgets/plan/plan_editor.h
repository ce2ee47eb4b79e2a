// The plan editor dock: the plan table (cells checked against the plan grammar while typing),
// add / delete / reorder, approve or reject a step or all, undo / redo, and Send, which is
// enabled only when the draft allows it and asks the operator to confirm the target by name.
// Selecting a row selects that step in the workbench; the step the arm runs is highlighted.
// Under a re-plan's review the table shows the diff (plan_table_model.h) with a legend above it,
// and Confirm re-plan / Reject re-plan beside the legend; Send waits for the confirmation.
#pragma once

#include <QWidget>

#include <functional>

class QAction;
class QLabel;
class QTableView;

namespace gw::ui {

class PlanTableModel;
class LoopFacet;
class PlanFacet;
class StatusFacet;

class PlanEditor : public QWidget {
  Q_OBJECT

 public:
  // Edits, selects and sends the plan; follows the busy state and whether the loop runs (no edits then).
  PlanEditor(PlanFacet& plan, const LoopFacet& loop, const StatusFacet& statuses, QWidget* parent = nullptr);

  QTableView& table() { return *table_; }
  PlanTableModel& model() { return *model_; }
  int currentRow() const;

  QAction* approveAction() const { return approve_; }
  QAction* rejectAction() const { return reject_; }
  QAction* approveAllAction() const { return approveAll_; }
  QAction* sendAction() const { return send_; }
  QAction* undoAction() const { return undo_; }
  QAction* redoAction() const { return redo_; }
  QAction* confirmReplanAction() const { return confirmReplan_; }
  QAction* rejectReplanAction() const { return rejectReplan_; }
  QString legendText() const;  // the re-plan's legend as shown; "" when no review
  QString blockerText() const;
  // Asks before Send; the default is a Yes/No dialog. Tests answer it themselves.
  void setConfirmation(std::function<bool(const QString& question)> confirm);

 private:
  PlanFacet& plan_;
  const LoopFacet& loop_;
  PlanTableModel* model_;
  QTableView* table_;
  QLabel* blocker_;
  QLabel* planFindings_;
  QWidget* replanBar_;
  QLabel* legend_;
  QAction *add_, *delete_, *up_, *down_, *approve_, *reject_, *approveAll_, *send_, *undo_, *redo_;
  QAction *confirmReplan_, *rejectReplan_;
  std::function<bool(const QString&)> confirm_;

  void createActions();
  void refresh();
  void refreshReplan();
  void selectRow(int row);
};

}  // namespace gw::ui
