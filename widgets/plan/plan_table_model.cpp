#include "plan/plan_table_model.h"

#include "common/action_units.h"

#include <QBrush>
#include <QColor>
#include <QFont>

#include <algorithm>

namespace gw::ui {
namespace {

QColor severityColour(int severity) {
  if (severity >= 4) return QColor(198, 40, 40);
  if (severity == 3) return QColor(239, 108, 0);
  return QColor(158, 130, 0);
}

QColor stateColour(document::StepState s) {
  switch (s) {
    case document::StepState::Approved: return QColor(200, 230, 201);
    case document::StepState::Stale: return QColor(255, 224, 178);
    case document::StepState::Rejected: return QColor(255, 205, 210);
    case document::StepState::Pending: return QColor(236, 239, 241);
    case document::StepState::Used: return QColor(207, 216, 220);
  }
  return {};
}

}  // namespace

QColor replanRowColour(ReplanRow row) {
  switch (row) {
    case ReplanRow::Done: return QColor(207, 216, 220);     // grey: ran, locked
    case ReplanRow::Changed: return QColor(255, 204, 128);  // amber
    case ReplanRow::Added: return QColor(165, 214, 167);    // green
    case ReplanRow::Unchanged: return {};
  }
  return {};
}

const ReplanReview* PlanTableModel::review() const {
  const ReplanReview* r = plan_.replanReview();
  return r && r->size() == plan_.draft().size() ? r : nullptr;
}

PlanTableModel::PlanTableModel(PlanFacet& plan, QObject* parent)
    : QAbstractTableModel(parent), plan_(plan) {
  connect(&plan_, &PlanFacet::draftAboutToChange, this, [this](bool structural) {
    if (structural && !resetting_) {
      resetting_ = true;
      beginResetModel();
    }
  });
  connect(&plan_, &PlanFacet::draftChanged, this, [this](bool) {
    if (resetting_) {
      resetting_ = false;
      endResetModel();
    } else if (rowCount() > 0) {
      emit dataChanged(index(0, 0), index(rowCount() - 1, columnCount() - 1));
    }
  });
  // The review's column comes and goes, its marks change with it.
  connect(&plan_, &PlanFacet::replanChanged, this, [this] {
    if (resetting_) return;
    beginResetModel();
    endResetModel();
  });
}

int PlanTableModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(plan_.draft().size());
}

int PlanTableModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : ColumnCount + (review() ? 1 : 0);
}

QVariant PlanTableModel::headerData(int section, Qt::Orientation o, int role) const {
  if (role != Qt::DisplayRole) return {};
  if (o == Qt::Vertical) return section + 1;
  switch (section) {
    case StepColumn: return tr("Step");
    case ActionColumn: return tr("Action");
    case ParametersColumn: return tr("Parameters");
    case FindingsColumn: return tr("Findings");
    case ApprovalColumn: return tr("Approval");
    case BeforeReplanColumn: return tr("Before re-plan");
    default: return {};
  }
}

Qt::ItemFlags PlanTableModel::flags(const QModelIndex& index) const {
  if (!index.isValid()) return Qt::NoItemFlags;
  Qt::ItemFlags f = Qt::ItemIsEnabled | Qt::ItemIsSelectable;
  const ReplanReview* r = review();
  const bool locked = r && static_cast<std::size_t>(index.row()) < r->executed();  // ran: never edited
  if ((index.column() == ActionColumn || index.column() == ParametersColumn) && !locked) f |= Qt::ItemIsEditable;
  return f;
}

QVariant PlanTableModel::data(const QModelIndex& index, int role) const {
  const document::PlanDraft& d = plan_.draft();
  if (!index.isValid() || index.row() >= static_cast<int>(d.size())) return {};
  const auto row = static_cast<std::size_t>(index.row());
  const document::DraftStep& s = d.step(row);
  const auto findings = d.findingsFor(row);
  const document::StepState state = d.state(row);
  const ReplanReview* review = this->review();
  if (review) {  // the diff's marks first
    const ReplanRow kind = review->row(row);
    const QString old = QString::fromStdString(review->oldAction(row));
    if (role == Qt::DisplayRole && index.column() == StepColumn)
      return QStringLiteral("%1 %2").arg(QString::fromStdString(document::PlanDraft::stepId(row)),
                                          QString::fromLatin1(replanRowName(kind)));
    if (role == Qt::DisplayRole && index.column() == BeforeReplanColumn)
      return kind == ReplanRow::Added ? tr("(new step)") : old;
    if (index.column() == ApprovalColumn && kind == ReplanRow::Done) {
      if (role == Qt::DisplayRole) return tr("done (locked)");
      if (role == Qt::BackgroundRole) return QBrush(replanRowColour(kind));
    }
    if (role == Qt::FontRole && index.column() == BeforeReplanColumn && kind == ReplanRow::Changed) {
      QFont struck;
      struck.setStrikeOut(true);
      return struck;
    }
    if (role == Qt::ForegroundRole && kind == ReplanRow::Done) return QBrush(QColor(84, 110, 122));
    if (role == Qt::ForegroundRole && index.column() == BeforeReplanColumn) return QBrush(QColor(97, 97, 97));
    if (role == Qt::BackgroundRole && index.row() != executingRow_ && index.column() != ApprovalColumn &&
        index.column() != FindingsColumn && kind != ReplanRow::Unchanged)
      return QBrush(replanRowColour(kind));
    if (role == Qt::ToolTipRole && index.column() == BeforeReplanColumn) {
      switch (kind) {
        case ReplanRow::Done: return tr("step %1 ran before the stop: locked").arg(row + 1);
        case ReplanRow::Unchanged: return tr("unchanged by the re-plan (was step %1): its approval carries over").arg(QString::fromStdString(review->oldStepId(row)));
        case ReplanRow::Changed: return tr("changed by the re-plan: was %1 (step %2)").arg(old, QString::fromStdString(review->oldStepId(row)));
        case ReplanRow::Added: return tr("added by the re-plan: approve it");
      }
    }
  }
  if (role == Qt::DisplayRole || role == Qt::EditRole) {
    switch (index.column()) {
      case StepColumn: return QString::fromStdString(document::PlanDraft::stepId(row));
      case ActionColumn: return QString::fromStdString(document::actionName(s.actionText));
      case ParametersColumn:  // shown with units ("5 N"); edited as the plan writes it
        if (role == Qt::DisplayRole && s.parse.ok()) return parametersWithUnits(*s.parse.action);
        return QString::fromStdString(document::actionParameters(s.actionText));
      case FindingsColumn: {
        if (!s.parse.ok()) return tr("not an action: %1").arg(QString::fromStdString(s.parse.error->message));
        QStringList lines;
        for (const auto& f : findings) lines << QString::fromStdString(f.message);
        return lines.join(QStringLiteral("; "));
      }
      case ApprovalColumn: return QString::fromLatin1(document::stepStateName(state));
      default: return {};
    }
  }
  if (role == Qt::ToolTipRole) {
    QString tip = QString::fromStdString(s.actionText);
    if (!s.description.empty()) tip += QStringLiteral("\n") + QString::fromStdString(s.description);
    for (const auto& f : findings)
      tip += QStringLiteral("\n[%1, severity %2] %3 -> %4")
                 .arg(QString::fromLatin1(plan::findingTypeName(f.type)))
                 .arg(f.severity)
                 .arg(QString::fromStdString(f.message), QString::fromStdString(f.suggestion));
    if (s.sourceIteration >= 0) tip += tr("\nfrom iteration %1, step %2").arg(s.sourceIteration).arg(QString::fromStdString(s.sourceStepId));
    if (review) {
      switch (review->row(row)) {
        case ReplanRow::Done: tip += tr("\nran before the stop: locked"); break;
        case ReplanRow::Unchanged: tip += tr("\nunchanged by the re-plan"); break;
        case ReplanRow::Changed: tip += tr("\nre-planned; before: %1").arg(QString::fromStdString(review->oldAction(row))); break;
        case ReplanRow::Added: tip += tr("\nadded by the re-plan"); break;
      }
    }
    return tip;
  }
  if (role == Qt::BackgroundRole && index.column() == ApprovalColumn) return QBrush(stateColour(state));
  if (index.row() == executingRow_) {
    if (role == Qt::BackgroundRole) return QBrush(QColor(255, 236, 153));
    if (role == Qt::FontRole) {
      QFont bold;
      bold.setBold(true);
      return bold;
    }
  }
  if (role == Qt::ForegroundRole && index.column() == FindingsColumn) {
    int worst = s.parse.ok() ? 0 : 3;
    for (const auto& f : findings) worst = std::max(worst, f.severity);
    if (worst > 0) return QBrush(severityColour(worst));
  }
  return {};
}

void PlanTableModel::setExecutingRow(int row) {
  if (row == executingRow_) return;
  const int old = executingRow_;
  executingRow_ = row;
  for (int r : {old, row})
    if (r >= 0 && r < rowCount()) emit dataChanged(index(r, 0), index(r, columnCount() - 1));
}

QString PlanTableModel::composedAction(const QModelIndex& index, const QString& cellText) const {
  const document::PlanDraft& d = plan_.draft();
  if (!index.isValid() || index.row() >= static_cast<int>(d.size())) return cellText;
  const std::string& text = d.step(static_cast<std::size_t>(index.row())).actionText;
  if (index.column() == ActionColumn) {
    if (cellText.contains(QLatin1Char('('))) return cellText;  // a whole action typed into the cell
    return QString::fromStdString(document::joinAction(cellText.toStdString(), document::actionParameters(text)));
  }
  if (index.column() == ParametersColumn)
    return QString::fromStdString(document::joinAction(document::actionName(text), cellText.toStdString()));
  return cellText;
}

bool PlanTableModel::setData(const QModelIndex& index, const QVariant& value, int role) {
  if (role != Qt::EditRole || !(flags(index) & Qt::ItemIsEditable)) return false;
  return plan_.setAction(index.row(), composedAction(index, value.toString()));
}

}  // namespace gw::ui
