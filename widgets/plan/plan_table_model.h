// The plan draft as a table (step, action, parameters, findings, approval). Cell edits go
// through the plan facet (the Workbench's PlanEditing), so each is validated against the plan
// grammar and becomes one undo step.
#pragma once

#include "session/plan_facet.h"

#include <QAbstractTableModel>

namespace gw::ui {

class PlanTableModel : public QAbstractTableModel {
  Q_OBJECT

 public:
  enum Column { StepColumn, ActionColumn, ParametersColumn, FindingsColumn, ApprovalColumn, ColumnCount };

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

 private:
  PlanFacet& plan_;
  int executingRow_ = -1;
  bool resetting_ = false;
};

}  // namespace gw::ui
