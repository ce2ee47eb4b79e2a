// The plan draft as a table (step, action, parameters, findings, approval). Cell edits go
// through the plan facet (the Workbench's PlanEditing), so each is validated against the plan
// grammar and becomes one undo step. Under a re-plan's review (PlanFacet::replanReview) the
// table is the diff: a "Before re-plan" column holds each row's old action (struck through when
// the re-plan changed it), each row is marked done / unchanged / changed / added in the step
// column and coloured (replanRowColour, the editor's legend), and the executed rows are locked.
#pragma once

#include "session/plan_facet.h"

#include <QAbstractTableModel>
#include <QColor>

namespace gw::ui {

// A re-plan row's colour in the table and the editor's legend; invalid for unchanged rows.
QColor replanRowColour(ReplanRow row);

class PlanTableModel : public QAbstractTableModel {
  Q_OBJECT

 public:
  enum Column { StepColumn, ActionColumn, ParametersColumn, FindingsColumn, ApprovalColumn, ColumnCount };
  // Shown only under a re-plan's review, after the others.
  static constexpr int BeforeReplanColumn = ColumnCount;

  explicit PlanTableModel(PlanFacet& plan, QObject* parent = nullptr);

  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role = Qt::DisplayRole) const override;
  Qt::ItemFlags flags(const QModelIndex& index) const override;
  bool setData(const QModelIndex& index, const QVariant& value, int role = Qt::EditRole) override;

  // The full action text a cell edit would produce, for the editor's live check.
  QString composedAction(const QModelIndex& index, const QString& cellText) const;

  // The step the arm is executing (-1: none), shown bold on a highlighted row.
  void setExecutingRow(int row);
  int executingRow() const { return executingRow_; }

  // The review the table shows, when it matches the draft row for row; null otherwise.
  const ReplanReview* review() const;

 private:
  PlanFacet& plan_;
  int executingRow_ = -1;
  bool resetting_ = false;
};

}  // namespace gw::ui
