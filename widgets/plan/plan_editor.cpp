#include "plan/plan_editor.h"

#include "common/resources.h"
#include "plan/plan_table_model.h"
#include "session/loop_facet.h"
#include "session/plan_facet.h"
#include "session/status_facet.h"

#include <QAction>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QStyledItemDelegate>
#include <QTableView>
#include <QToolButton>
#include <QToolBar>
#include <QVBoxLayout>

namespace gw::ui {
namespace {

// A line editor that checks the action as it would read after the edit, on every keystroke.
class ActionDelegate : public QStyledItemDelegate {
 public:
  ActionDelegate(PlanTableModel& model, QObject* parent) : QStyledItemDelegate(parent), model_(model) {}

  QWidget* createEditor(QWidget* parent, const QStyleOptionViewItem&, const QModelIndex& index) const override {
    auto* edit = new QLineEdit(parent);
    edit->setMaxLength(static_cast<int>(plan::kMaxActionChars));
    const QPersistentModelIndex persistent(index);
    QObject::connect(edit, &QLineEdit::textChanged, edit, [this, edit, persistent](const QString& text) {
      const QString action = model_.composedAction(persistent, text);
      const plan::ActionParse parse = plan::parseAction(action.toStdString());
      if (parse.ok()) {
        edit->setStyleSheet(QString());
        edit->setToolTip(QString::fromStdString(plan::formatAction(*parse.action)));
      } else {
        edit->setStyleSheet(QStringLiteral("background: #ffcdd2;"));
        edit->setToolTip(QStringLiteral("%1 (column %2): %3")
                             .arg(QString::fromStdString(parse.error->kind))
                             .arg(parse.error->column)
                             .arg(QString::fromStdString(parse.error->message)));
      }
    });
    return edit;
  }

 private:
  PlanTableModel& model_;
};

QAction* makeAction(QObject* parent, const QString& text, const QString& iconName, const QKeySequence& key,
                    const QString& objectName) {
  auto* a = new QAction(icon(iconName), text, parent);
  a->setObjectName(objectName);
  if (!key.isEmpty()) {
    a->setShortcut(key);
    a->setToolTip(QStringLiteral("%1 (%2)").arg(text, key.toString(QKeySequence::NativeText)));
  }
  return a;
}

}  // namespace

PlanEditor::PlanEditor(PlanFacet& plan, const LoopFacet& loop, const StatusFacet& statuses, QWidget* parent)
    : QWidget(parent), plan_(plan), loop_(loop) {
  confirm_ = [this](const QString& question) {
    return QMessageBox::question(this, tr("Send to the robot"), question,
                                 QMessageBox::Yes | QMessageBox::Cancel,
                                 QMessageBox::Cancel) == QMessageBox::Yes;
  };
  model_ = new PlanTableModel(plan_, this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  createActions();
  auto* bar = new QToolBar(this);
  bar->setIconSize(QSize(18, 18));
  bar->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  for (QAction* a : {add_, delete_, up_, down_}) bar->addAction(a);
  bar->addSeparator();
  for (QAction* a : {approve_, reject_, approveAll_}) bar->addAction(a);
  bar->addSeparator();
  for (QAction* a : {undo_, redo_}) bar->addAction(a);
  // Icons alone for the moves and undo/redo (their tooltips name them and their keys), so that
  // the whole bar fits the dock of a 1366 px wide window with no overflow menu.
  for (QAction* a : {up_, down_, undo_, redo_})
    if (auto* b = qobject_cast<QToolButton*>(bar->widgetForAction(a))) b->setToolButtonStyle(Qt::ToolButtonIconOnly);
  layout->addWidget(bar);
  replanBar_ = new QWidget(this);
  replanBar_->setObjectName(QStringLiteral("replanBar"));
  auto* replanRow = new QHBoxLayout(replanBar_);
  replanRow->setContentsMargins(2, 0, 2, 0);
  legend_ = new QLabel(replanBar_);
  legend_->setObjectName(QStringLiteral("replanLegend"));
  legend_->setWordWrap(true);
  legend_->setTextFormat(Qt::RichText);
  replanRow->addWidget(legend_, 1);
  for (QAction* a : {confirmReplan_, rejectReplan_}) {
    auto* b = new QToolButton(replanBar_);
    b->setDefaultAction(a);
    b->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    replanRow->addWidget(b);
  }
  replanBar_->hide();
  layout->addWidget(replanBar_);
  table_ = new QTableView(this);
  table_->setObjectName(QStringLiteral("planTable"));
  table_->setModel(model_);
  table_->setItemDelegate(new ActionDelegate(*model_, this));
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed |
                          QAbstractItemView::AnyKeyPressed);
  table_->horizontalHeader()->setSectionResizeMode(PlanTableModel::FindingsColumn, QHeaderView::Stretch);
  table_->horizontalHeader()->setSectionResizeMode(PlanTableModel::ParametersColumn, QHeaderView::ResizeToContents);
  table_->verticalHeader()->hide();
  // Findings wrap in their column, each row as high as its text, instead of ending in "...".
  table_->setWordWrap(true);
  table_->verticalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  layout->addWidget(table_, 1);
  planFindings_ = new QLabel(this);
  planFindings_->setWordWrap(true);
  planFindings_->setStyleSheet(QStringLiteral("color: #c62828;"));
  layout->addWidget(planFindings_);
  auto* bottom = new QHBoxLayout;
  blocker_ = new QLabel(this);
  blocker_->setObjectName(QStringLiteral("sendBlocker"));
  blocker_->setWordWrap(true);
  bottom->addWidget(blocker_, 1);
  auto* sendButton = new QToolButton(this);
  sendButton->setObjectName(QStringLiteral("sendButton"));
  sendButton->setDefaultAction(send_);
  sendButton->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  sendButton->setIconSize(QSize(22, 22));
  sendButton->setMinimumWidth(96);
  bottom->addWidget(sendButton);
  layout->addLayout(bottom);

  connect(table_->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
          [this](const QModelIndex& current) { plan_.selectStep(current.isValid() ? current.row() : -1); });
  connect(&plan_, &PlanFacet::draftChanged, this, &PlanEditor::refreshReplan);
  connect(&plan_, &PlanFacet::editRefused, blocker_,
          [this](const QString& m) { blocker_->setText(QStringLiteral("<b>%1</b>").arg(m.toHtmlEscaped())); });
  connect(&statuses, &StatusFacet::busyChanged, this, &PlanEditor::refresh);
  connect(&plan_, &PlanFacet::replanChanged, this, &PlanEditor::refreshReplan);
  refreshReplan();
}

QString PlanEditor::legendText() const { return replanBar_->isHidden() ? QString() : legend_->text(); }

// The review's legend and its state, and the old-action column beside the new one.
void PlanEditor::refreshReplan() {
  const ReplanReview* r = model_->review();
  replanBar_->setVisible(r != nullptr);
  if (r) {
    auto swatch = [](ReplanRow row, const QString& text) {  // a filled square, an open one for unchanged rows
      const QColor c = replanRowColour(row);
      return QStringLiteral("<span style=\"color:%1;\">%2</span>&nbsp;%3")
          .arg(c.isValid() ? c.darker(115).name() : QStringLiteral("#757575"),
               c.isValid() ? QStringLiteral("&#9632;&#9632;") : QStringLiteral("&#9633;&#9633;"), text);
    };
    QStringList parts;
    parts << swatch(ReplanRow::Done, tr("done (ran, locked)")) << swatch(ReplanRow::Changed, tr("changed"))
          << swatch(ReplanRow::Added, tr("added")) << swatch(ReplanRow::Unchanged, tr("unchanged (approval carried over)"));
    QString text = tr("<b>Re-plan %1</b><br>").arg(QString::fromStdString(r->summary()).toHtmlEscaped()) +
                   parts.join(QStringLiteral(" &nbsp; "));
    QStringList removed;
    for (const auto& [id, action] : r->removed())
      removed << QStringLiteral("<s>%1 %2</s>").arg(QString::fromStdString(id), QString::fromStdString(action).toHtmlEscaped());
    if (!removed.isEmpty()) text += tr("<br>Removed: %1").arg(removed.join(QStringLiteral(", ")));
    QStringList moved;
    for (const auto& m : r->moved())
      moved << tr("%1 by %2 cm").arg(QString::fromStdString(m.name).toHtmlEscaped()).arg(m.byM * 100, 0, 'f', 1);
    if (!moved.isEmpty()) text += tr("<br>Moved (ringed in the image and 3D views): %1").arg(moved.join(QStringLiteral(", ")));
    const QString next =
        r->sent()                                      ? tr("Sent: the arm goes on from step %1.").arg(r->executed() + 1)
        : r->confirmedAt(plan_.draft().revision())     ? tr("Confirmed: Send goes on from step %1.").arg(r->executed() + 1)
                                                       : tr("Approve each changed and added step, then Confirm re-plan.");
    text += QStringLiteral("<br><i>%1</i>").arg(next);
    legend_->setText(text);
    // The old action beside the new one.
    QHeaderView* header = table_->horizontalHeader();
    const int visual = header->visualIndex(PlanTableModel::BeforeReplanColumn);
    const int target = header->visualIndex(PlanTableModel::ParametersColumn) + 1;
    if (visual >= 0 && visual != target) header->moveSection(visual, target);
    header->setSectionResizeMode(PlanTableModel::BeforeReplanColumn, QHeaderView::ResizeToContents);
  }
  refresh();
}

void PlanEditor::createActions() {
  PlanFacet& e = plan_;
  add_ = makeAction(this, tr("Add"), QStringLiteral("add"), QKeySequence(Qt::CTRL | Qt::Key_Plus), QStringLiteral("addStep"));
  delete_ = makeAction(this, tr("Delete"), QStringLiteral("delete"), QKeySequence(Qt::CTRL | Qt::Key_Delete), QStringLiteral("deleteStep"));
  up_ = makeAction(this, tr("Up"), QStringLiteral("up"), QKeySequence(Qt::ALT | Qt::Key_Up), QStringLiteral("moveStepUp"));
  down_ = makeAction(this, tr("Down"), QStringLiteral("down"), QKeySequence(Qt::ALT | Qt::Key_Down), QStringLiteral("moveStepDown"));
  approve_ = makeAction(this, tr("Approve"), QStringLiteral("approve"), QKeySequence(Qt::CTRL | Qt::Key_K), QStringLiteral("approveStep"));
  reject_ = makeAction(this, tr("Reject"), QStringLiteral("reject"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_K), QStringLiteral("rejectStep"));
  approveAll_ = makeAction(this, tr("Approve all"), QStringLiteral("approve_all"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_A), QStringLiteral("approveAll"));
  undo_ = makeAction(this, tr("Undo"), QStringLiteral("undo"), QKeySequence::Undo, QStringLiteral("undo"));
  redo_ = makeAction(this, tr("Redo"), QStringLiteral("redo"), QKeySequence::Redo, QStringLiteral("redo"));
  send_ = makeAction(this, tr("Send"), QStringLiteral("send"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Return), QStringLiteral("send"));
  confirmReplan_ = makeAction(this, tr("Confirm re-plan"), QStringLiteral("approve_all"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Y),
                              QStringLiteral("confirmReplan"));
  rejectReplan_ = makeAction(this, tr("Reject re-plan"), QStringLiteral("reject"), QKeySequence(), QStringLiteral("rejectReplan"));
  for (QAction* a : {add_, delete_, up_, down_, approve_, reject_, approveAll_, undo_, redo_, send_, confirmReplan_, rejectReplan_}) {
    a->setShortcutContext(Qt::WindowShortcut);
    addAction(a);
  }
  connect(add_, &QAction::triggered, this, [this, &e] {
    bool ok = false;
    const QString text = QInputDialog::getText(this, tr("Add a step"), tr("Action (e.g. move_to([0.4, 0.1, 0.2])):"),
                                               QLineEdit::Normal, QStringLiteral("release()"), &ok);
    const int at = currentRow() < 0 ? model_->rowCount() : currentRow() + 1;
    if (ok && e.insertStep(at, text)) selectRow(at);
  });
  connect(delete_, &QAction::triggered, this, [this, &e] { e.removeStep(currentRow()); });
  connect(up_, &QAction::triggered, this, [this, &e] {
    const int r = currentRow();
    if (r > 0 && e.moveStep(r, r - 1)) selectRow(r - 1);
  });
  connect(down_, &QAction::triggered, this, [this, &e] {
    const int r = currentRow();
    if (r >= 0 && e.moveStep(r, r + 1)) selectRow(r + 1);
  });
  connect(approve_, &QAction::triggered, this, [this, &e] {
    const int r = currentRow();
    if (e.approve(r) && r + 1 < model_->rowCount()) selectRow(r + 1);  // the next step is the next to read
  });
  connect(reject_, &QAction::triggered, this, [this, &e] { e.reject(currentRow()); });
  connect(approveAll_, &QAction::triggered, this, [&e] { e.approveAll(); });
  connect(confirmReplan_, &QAction::triggered, this, [&e] { (void)e.confirmReplan(); });  // a refusal comes as a message
  connect(rejectReplan_, &QAction::triggered, this, [this, &e] {
    if (confirm_(tr("Reject the re-plan and put back the plan from before it? The run stays stopped."))) (void)e.rejectReplan();
  });
  connect(undo_, &QAction::triggered, &e, &PlanFacet::undo);
  connect(redo_, &QAction::triggered, &e, &PlanFacet::redo);
  connect(&e, &PlanFacet::undoChanged, this, &PlanEditor::refresh);
  connect(send_, &QAction::triggered, this, [this] {
    const document::PlanDraft& d = plan_.draft();
    const ReplanReview* review = model_->review();
    const QString question =
        review && !review->sent()
            ? tr("Send the re-planned plan to %1, going on from step %2 (steps 1 to %3 ran)?\n\nThe arm will move. Stop: F12.")
                  .arg(plan_.targetDescription())
                  .arg(review->executed() + 1)
                  .arg(review->executed())
            : tr("Send the %1 approved step(s) to %2?\n\nThe arm will move. Stop: F12.").arg(d.size()).arg(plan_.targetDescription());
    if (confirm_(question)) (void)plan_.send();  // a refusal is shown through message()
  });
  connect(&plan_, &PlanFacet::executionProgressed, this, [this](const robot::ExecutionEvent& e) {
    if (e.kind == robot::ExecutionEvent::Kind::StepStarted) model_->setExecutingRow(e.step);
    if (robot::isTerminal(e.kind)) model_->setExecutingRow(-1);
  });
  connect(&plan_, &PlanFacet::executionRunningChanged, this, [this](bool) { refresh(); });
}

void PlanEditor::setConfirmation(std::function<bool(const QString&)> confirm) {
  confirm_ = std::move(confirm);
}

int PlanEditor::currentRow() const {
  const QModelIndex i = table_->currentIndex();
  return i.isValid() ? i.row() : -1;
}

void PlanEditor::selectRow(int row) {
  if (row >= 0 && row < model_->rowCount()) table_->setCurrentIndex(model_->index(row, PlanTableModel::ActionColumn));
}

QString PlanEditor::blockerText() const { return blocker_->text(); }

void PlanEditor::refresh() {
  const document::PlanDraft& d = plan_.draft();
  const bool has = !d.empty();
  const bool idle = !loop_.running();
  for (QAction* a : {delete_, up_, down_, approve_, reject_, approveAll_}) a->setEnabled(has && idle);
  add_->setEnabled(idle);
  // Undo and redo take back marker moves and names too: never under the running loop's feet.
  undo_->setEnabled(idle && plan_.canUndo());
  redo_->setEnabled(idle && plan_.canRedo());
  const QString undoKey = undo_->shortcut().toString(QKeySequence::NativeText);
  undo_->setToolTip(plan_.canUndo() ? tr("Undo: %1 (%2)").arg(plan_.undoText(), undoKey) : tr("Undo (%1)").arg(undoKey));
  const ReplanReview* review = model_->review();
  std::vector<std::string> why = d.sendBlockers();
  if (review && !review->sent()) {
    if (const std::string p = review->prefixProblem(d); !p.empty()) why.insert(why.begin(), "refused: " + p);
    else if (!review->confirmedAt(d.revision())) why.push_back("the re-plan is not confirmed yet (Confirm re-plan)");
  }
  send_->setEnabled(idle && !plan_.executing() && why.empty());
  const bool reviewing = review && !review->sent();
  confirmReplan_->setEnabled(reviewing && idle && !review->confirmedAt(d.revision()));
  if (reviewing)  // each changed and added step approved on its own; the rows stay the review's
    for (QAction* a : {approveAll_, add_, delete_, up_, down_}) a->setEnabled(false);
  rejectReplan_->setEnabled(reviewing && idle);
  if (plan_.executing()) {
    blocker_->setText(tr("Executing on %1: Stop with F12.").arg(plan_.targetDescription()));
  } else if (why.empty() && review && !review->sent()) {
    blocker_->setText(tr("Ready to send: the re-plan is confirmed; the arm goes on from step %1.").arg(review->executed() + 1));
  } else if (why.empty()) {
    blocker_->setText(tr("Ready to send: every step approved, the verifier found nothing."));
  } else {
    // Every reason, one a line, so that fixing one does not reveal the next only afterwards.
    QStringList lines;
    for (const auto& w : why) lines << QStringLiteral("&bull; ") + QString::fromStdString(w).toHtmlEscaped();
    if (!idle) lines.prepend(QStringLiteral("&bull; ") + tr("the loop is running"));
    blocker_->setText(tr("Send is disabled:") + QStringLiteral("<br>") + lines.join(QStringLiteral("<br>")));
  }
  send_->setToolTip(why.empty() ? tr("Send the plan to %1 (%2)")
                                      .arg(plan_.targetDescription(),
                                           send_->shortcut().toString(QKeySequence::NativeText))
                                : tr("Send is disabled: %1").arg(QString::fromStdString(why.front())));
  QStringList plan;
  if (has)
    for (const auto& f : d.planFindings()) plan << QString::fromStdString(f.message);
  planFindings_->setText(plan.join(QStringLiteral("\n")));
  planFindings_->setVisible(!plan.isEmpty());
}

}  // namespace gw::ui
