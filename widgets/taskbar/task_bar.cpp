#include "taskbar/task_bar.h"

#include "prompts/prompt_builder.h"

#include "common/resources.h"
#include "session/input_facet.h"
#include "session/loop_facet.h"
#include "session/plan_facet.h"
#include "session/scene_facet.h"
#include "session/settings_facet.h"
#include "session/status_facet.h"

#include <QAction>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QToolButton>

namespace gw::ui {
namespace {

QToolButton* buttonFor(QAction* a, QWidget* parent) {
  auto* b = new QToolButton(parent);
  b->setDefaultAction(a);
  b->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  return b;
}

void selectText(QComboBox* box, const std::string& text) {
  const int i = box->findText(QString::fromStdString(text));
  if (i >= 0) box->setCurrentIndex(i);
  else if (box->isEditable()) box->setEditText(QString::fromStdString(text));
}

}  // namespace

TaskBar::TaskBar(LoopFacet& loop, PlanFacet& plan, const SceneFacet& scene, const InputFacet& input,
                 const StatusFacet& statuses, SettingsFacet& settings, QWidget* parent)
    : QWidget(parent),
      loop_(loop),
      plan_(plan),
      scene_(scene),
      input_(input),
      statuses_(statuses),
      settings_(settings) {
  auto* l = new QHBoxLayout(this);
  l->setContentsMargins(4, 2, 4, 2);
  l->addWidget(new QLabel(tr("Task"), this));
  task_ = new QLineEdit(this);
  task_->setObjectName(QStringLiteral("taskEdit"));
  task_->setPlaceholderText(tr("e.g. pick up the mug and place it 20 cm to the left"));
  task_->setMinimumWidth(260);
  l->addWidget(task_, 1);
  strategy_ = new QComboBox(this);
  for (const auto& s : prompts::vlmStrategies()) strategy_->addItem(QString::fromStdString(s));
  strategy_->setToolTip(tr("Prompt strategy"));
  backend_ = new QComboBox(this);
  backend_->setObjectName(QStringLiteral("backendChoice"));
  backend_->addItems({QStringLiteral("offline"), QStringLiteral("openai"), QStringLiteral("ollama")});
  backend_->setToolTip(tr("Model backend (offline: the built-in rule-based planner, not a model)"));
  model_ = new QLineEdit(this);
  model_->setPlaceholderText(tr("model"));
  model_->setMaximumWidth(140);
  weights_ = new QComboBox(this);
  weights_->setEditable(true);
  weights_->addItems({QStringLiteral("default"), QStringLiteral("precision"), QStringLiteral("dynamic"),
                      QStringLiteral("cluttered")});
  weights_->setToolTip(tr("Confidence weights: a preset or l1,l2,l3,l4"));
  for (QWidget* w : std::initializer_list<QWidget*>{strategy_, backend_, model_, weights_}) l->addWidget(w);
  createActions(l);
  syncFromSettings();
  connectControls();
  refresh();
}

void TaskBar::createActions(QHBoxLayout* l) {
  run_ = new QAction(icon(QStringLiteral("run")), tr("Run"), this);
  run_->setObjectName(QStringLiteral("run"));
  run_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  cancel_ = new QAction(icon(QStringLiteral("cancel")), tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("cancel"));
  cancel_->setShortcut(QKeySequence(Qt::Key_Escape));
  stop_ = new QAction(icon(QStringLiteral("stop")), tr("Stop"), this);
  stop_->setObjectName(QStringLiteral("stop"));
  stop_->setShortcuts({QKeySequence(Qt::Key_F12), QKeySequence(Qt::Key_Pause)});
  stop_->setToolTip(tr("Stop: cancel the loop and void every approval (F12)"));
  for (QAction* a : {run_, cancel_, stop_}) {
    a->setShortcutContext(Qt::WindowShortcut);
    addAction(a);
    l->addWidget(buttonFor(a, this));
  }
}

void TaskBar::connectControls() {
  connect(run_, &QAction::triggered, this, [this] { (void)loop_.run(task_->text()); });  // errors: message()
  connect(cancel_, &QAction::triggered, &loop_, &LoopFacet::cancel);
  connect(stop_, &QAction::triggered, &plan_, &PlanFacet::stop);
  connect(strategy_, &QComboBox::currentIndexChanged, this, &TaskBar::pushSettings);
  connect(backend_, &QComboBox::currentIndexChanged, this, &TaskBar::pushSettings);
  connect(model_, &QLineEdit::editingFinished, this, &TaskBar::pushSettings);
  connect(weights_, &QComboBox::currentTextChanged, this, &TaskBar::pushSettings);  // re-perceives
  connect(task_, &QLineEdit::textChanged, this, [this](const QString& t) { loop_.setTask(t); });
  connect(&statuses_, &StatusFacet::busyChanged, this, &TaskBar::refresh);
  connect(&scene_, &SceneFacet::sceneChanged, this, [this] {
    if (task_->text().isEmpty()) task_->setText(loop_.task());
    refresh();
  });
  connect(&input_, &InputFacet::inputOpened, this, [this] { task_->setText(loop_.task()); });
}

void TaskBar::syncFromSettings() {
  const WorkbenchSettings& s = settings_.get();
  const QSignalBlocker a(strategy_), b(backend_), c(weights_);
  selectText(strategy_, s.strategy);
  selectText(backend_, s.vlm.kind);
  model_->setText(QString::fromStdString(s.vlm.model));
  selectText(weights_, s.weights);
}

void TaskBar::pushSettings() {
  WorkbenchSettings s = settings_.get();
  s.strategy = strategy_->currentText().toStdString();
  s.vlm.kind = backend_->currentText().toStdString();
  s.vlm.model = model_->text().trimmed().toStdString();
  const std::string weights = weights_->currentText().trimmed().toStdString();
  if (confidence::parseWeights(weights)) s.weights = weights;
  if (s.validate()) settings_.set(s);
}

void TaskBar::refresh() {
  const bool busy = loop_.running();
  run_->setEnabled(!busy && scene_.current() != nullptr && !input_.perceiving());
  cancel_->setEnabled(busy);
}

}  // namespace gw::ui
