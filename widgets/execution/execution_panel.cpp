#include "execution/execution_panel.h"
#include "core/qstring.h"

#include "common/resources.h"
#include "session/plan_facet.h"
#include "session/status_facet.h"

#include <QAction>
#include <QColor>
#include <QDateTime>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>

namespace gw::ui {
namespace {

constexpr int kMaxLogLines = 500;

}  // namespace

ExecutionPanel::ExecutionPanel(PlanFacet& plan, const StatusFacet& statuses, QWidget* parent)
    : QWidget(parent), plan_(plan) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  target_ = new QLabel(this);
  target_->setObjectName(QStringLiteral("executionTarget"));
  link_ = new QLabel(this);
  link_->setObjectName(QStringLiteral("executionLink"));
  link_->setWordWrap(true);
  state_ = new QLabel(tr("Nothing sent yet."), this);
  state_->setObjectName(QStringLiteral("executionState"));
  state_->setWordWrap(true);
  stop_ = new QPushButton(icon(QStringLiteral("stop")), tr("Stop (F12)"), this);
  stop_->setObjectName(QStringLiteral("executionStop"));
  stop_->setStyleSheet(QStringLiteral("QPushButton { background: #c62828; color: white; font-weight: bold; padding: 6px 14px; }"));
  stop_->setToolTip(tr("Stops the arm now and voids the approval"));
  auto* top = new QHBoxLayout;
  auto* labels = new QVBoxLayout;
  labels->addWidget(target_);
  labels->addWidget(link_);
  top->addLayout(labels, 1);
  top->addWidget(stop_);
  layout->addLayout(top);
  replan_ = new QAction(icon(QStringLiteral("run")), tr("Re-plan from step ..."), this);
  replan_->setObjectName(QStringLiteral("replanFromStep"));
  replan_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_R));
  replan_->setShortcutContext(Qt::WindowShortcut);
  addAction(replan_);
  replanButton_ = new QPushButton(this);
  replanButton_->setObjectName(QStringLiteral("replanButton"));
  layout->addWidget(replanButton_);
  connect(replanButton_, &QPushButton::clicked, replan_, &QAction::trigger);
  connect(replan_, &QAction::triggered, this, [this] { (void)plan_.replanFromStep(); });  // a refusal: message()
  connect(&plan_, &PlanFacet::replanChanged, this, &ExecutionPanel::refreshReplan);
  connect(&plan_, &PlanFacet::executionRunningChanged, this, [this](bool) { refreshReplan(); });
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setFormat(tr("%v / %m steps"));
  layout->addWidget(progress_);
  layout->addWidget(state_);
  steps_ = new QListWidget(this);
  steps_->setObjectName(QStringLiteral("executionSteps"));
  layout->addWidget(steps_, 2);
  log_ = new QPlainTextEdit(this);
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(kMaxLogLines);
  log_->setObjectName(QStringLiteral("executionLog"));
  layout->addWidget(log_, 1);

  target_->setText(tr("Target: %1").arg(plan_.targetDescription()));
  link_->setText(statuses.status(document::Component::Robot).reason);
  refreshReplan();
  connect(stop_, &QPushButton::clicked, &plan_, &PlanFacet::stop);
  connect(&plan_, &PlanFacet::planSent, this, [this](const QString&) { onSent(); });
  connect(&plan_, &PlanFacet::startedAfresh, this, [this](const QString& why) {
    // The steps and the log were about the old input's plan.
    steps_->clear();
    progress_->setRange(0, 1);
    progress_->setValue(0);
    state_->setText(tr("Nothing sent for this input yet."));
    state_->setStyleSheet(QString());
    log_->clear();
    appendLog(why);
  });
  connect(&plan_, &PlanFacet::executionProgressed, this, [this](const robot::ExecutionEvent& e) { onEvent(e); });
  connect(&plan_, &PlanFacet::linkStatus, this, [this](bool ok, const QString& text) {
    target_->setText(tr("Target: %1").arg(plan_.targetDescription()));
    link_->setText(text);
    link_->setStyleSheet(ok ? QStringLiteral("color: #2e7d32;") : QStringLiteral("color: #b26a00;"));
  });
}

// The re-plan action's text names the step it goes on from; its tooltip why it is disabled.
void ExecutionPanel::refreshReplan() {
  const int from = plan_.replanFromStepNumber();
  const QString text = from > 0 ? tr("Re-plan from step %1").arg(from) : tr("Re-plan from step ...");
  const QString key = replan_->shortcut().toString(QKeySequence::NativeText);
  replan_->setText(text);
  replan_->setEnabled(plan_.canReplan());
  replan_->setToolTip(plan_.canReplan() ? tr("%1 on the newest view of the cell (%2)").arg(text, key)
                                        : tr("%1 (%2): %3").arg(text, key, plan_.replanBlocker()));
  replanButton_->setText(QStringLiteral("%1 (%2)").arg(text, key));
  replanButton_->setEnabled(replan_->isEnabled());
  replanButton_->setToolTip(replan_->toolTip());
}

QString ExecutionPanel::linkText() const { return link_->text(); }
QString ExecutionPanel::stateText() const { return state_->text(); }
QString ExecutionPanel::logText() const { return log_->toPlainText(); }

void ExecutionPanel::onSent() {
  const document::PlanDraft& d = plan_.draft();
  steps_->clear();
  for (std::size_t i = 0; i < d.size(); ++i)
    steps_->addItem(QStringLiteral("%1  %2  -  pending").arg(i + 1).arg(qs(d.step(i).actionText)));
  progress_->setRange(0, std::max<int>(1, static_cast<int>(d.size())));
  progress_->setValue(0);
  // A re-plan goes on from step K+1: the first K ran before the stop.
  if (const ReplanReview* r = plan_.replanReview(); r && r->sent()) {
    for (std::size_t i = 0; i < r->executed() && i < d.size(); ++i)
      markStep(static_cast<int>(i), tr("done before the stop"), QColor(207, 216, 220));
    progress_->setValue(static_cast<int>(r->executed()));
  }
  // Sending starts the arm on its first step before planSent reaches this panel: that step's
  // event came when the list was still empty.
  if (plan_.executing() && plan_.executingStep() >= 0) {
    markStep(plan_.executingStep(), tr("running"), QColor(255, 236, 153));
    steps_->setCurrentRow(plan_.executingStep());
  }
  const auto approval = plan_.approvalInForce();
  state_->setText(tr("Sent to %1 under approval %2.")
                      .arg(plan_.targetDescription(),
                           approval ? qs(approval->id) : tr("(none)")));
  appendLog(state_->text());
}

void ExecutionPanel::markStep(int row, const QString& state, const QColor& colour) {
  QListWidgetItem* item = steps_->item(row);
  if (!item) return;
  QString text = item->text();
  const int dash = text.lastIndexOf(QStringLiteral("  -  "));
  if (dash >= 0) text.truncate(dash);
  item->setText(text + QStringLiteral("  -  ") + state);
  item->setBackground(colour);
  steps_->scrollToItem(item);
}

void ExecutionPanel::onEvent(const robot::ExecutionEvent& e) {
  using K = robot::ExecutionEvent::Kind;
  const QString text = qs(e.message);
  switch (e.kind) {
    case K::StepStarted:
      markStep(e.step, tr("running"), QColor(255, 236, 153));
      steps_->setCurrentRow(e.step);
      break;
    case K::StepDone:
      markStep(e.step, tr("done"), QColor(200, 230, 201));
      progress_->setValue(e.step + 1);
      break;
    case K::StepFailed: markStep(e.step, tr("FAILED"), QColor(255, 205, 210)); break;
    case K::Finished: progress_->setValue(progress_->maximum()); break;
    default: break;
  }
  if (robot::isTerminal(e.kind) || e.kind == K::Started) {
    state_->setText(QStringLiteral("%1: %2").arg(qs(robot::executionEventName(e.kind)), text));
    const bool bad = e.kind == K::StepFailed || e.kind == K::LinkLost;
    state_->setStyleSheet(bad ? QStringLiteral("color: #c62828; font-weight: bold;") : QString());
  }
  appendLog(text);
}

void ExecutionPanel::appendLog(const QString& line) {
  log_->appendPlainText(QDateTime::currentDateTime().toString(QStringLiteral("HH:mm:ss.zzz  ")) + line);
}

}  // namespace gw::ui
