#include "settings/settings_dialog.h"
#include "core/qstring.h"

#include "prompts/prompt_builder.h"
#include "settings/weights_editor.h"
#include "settings/workspace_editor.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QGroupBox>
#include <QPushButton>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QLocale>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <QTabWidget>
#include <QVBoxLayout>

#include <algorithm>

namespace gw::ui {
namespace {

std::string text(const QLineEdit* e) { return e->text().trimmed().toStdString(); }

QDoubleSpinBox* number(QWidget* parent, double lo, double hi, double value, int decimals, const QString& suffix) {
  auto* s = new QDoubleSpinBox(parent);
  s->setLocale(QLocale::c());  // limits read as the plan writes them: 0.5, never 0,5
  s->setRange(lo, hi);
  s->setDecimals(decimals);
  s->setValue(value);
  s->setSuffix(suffix);
  return s;
}

QComboBox* kinds(QWidget* parent, const QStringList& items, const std::string& current) {
  auto* c = new QComboBox(parent);
  c->addItems(items);
  c->setCurrentIndex(std::max(0, c->findText(qs(current))));
  return c;
}

}  // namespace

SettingsDialog::SettingsDialog(const WorkbenchSettings& s, QWidget* parent) : QDialog(parent), base_(s) {
  setWindowTitle(tr("Groundwork settings"));
  auto* layout = new QVBoxLayout(this);
  auto* tabs = new QTabWidget(this);
  tabs->setObjectName(QStringLiteral("settingsTabs"));
  tabs->addTab(backendsPage(), tr("Backends"));
  tabs->addTab(robotPage(), tr("Robot limits"));
  tabs->addTab(linkPage(), tr("Robot link and operator"));
  tabs->addTab(perceptionPage(), tr("Confidence and loop"));
  layout->addWidget(tabs);
  error_ = new QLabel(this);
  error_->setStyleSheet(QStringLiteral("color: #c62828;"));
  error_->setWordWrap(true);
  layout->addWidget(error_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &SettingsDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &SettingsDialog::reject);
}

QWidget* SettingsDialog::backendsPage() {
  auto* page = new QWidget(this);
  auto* f = new QFormLayout(page);
  vlmKind_ = kinds(page, {QStringLiteral("offline"), QStringLiteral("openai"), QStringLiteral("ollama")}, base_.vlm.kind);
  vlmUrl_ = new QLineEdit(qs(base_.vlm.baseUrl), page);
  vlmUrl_->setPlaceholderText(tr("default: $OPENAI_BASE_URL / $OLLAMA_HOST"));
  vlmModel_ = new QLineEdit(qs(base_.vlm.model), page);
  vlmKey_ = new QLineEdit(qs(base_.vlm.apiKey), page);
  vlmKey_->setEchoMode(QLineEdit::Password);
  vlmKey_->setPlaceholderText(tr("empty: taken from $OPENAI_API_KEY"));
  rememberKey_ = new QCheckBox(tr("Remember the key (in the desktop keyring, else a file only you can read)"), page);
  rememberKey_->setToolTip(tr("Never written to the settings file. Without a keyring the key goes to the "
                              "folder 'keys' beside the settings file, readable only by you."));
  rememberKey_->setChecked(base_.rememberApiKey);
  imageFormat_ = kinds(page, {QStringLiteral("png"), QStringLiteral("jpeg")}, base_.imageFormat);
  imageFormat_->setObjectName(QStringLiteral("imageFormat"));
  imageFormat_->setToolTip(tr("png: lossless, larger requests; jpeg: smaller requests. Encoded once per frame."));
  slmKind_ = kinds(page, {QStringLiteral("none"), QStringLiteral("openai"), QStringLiteral("ollama")}, base_.supervisorKind);
  slmUrl_ = new QLineEdit(qs(base_.slm.baseUrl), page);
  slmModel_ = new QLineEdit(qs(base_.slm.model), page);
  f->addRow(tr("VLM backend"), vlmKind_);
  f->addRow(tr("VLM base URL"), vlmUrl_);
  f->addRow(tr("VLM model"), vlmModel_);
  f->addRow(tr("API key"), vlmKey_);
  f->addRow(QString(), rememberKey_);
  f->addRow(tr("Image sent as"), imageFormat_);
  f->addRow(tr("Supervisor model"), slmKind_);
  f->addRow(tr("Supervisor base URL"), slmUrl_);
  f->addRow(tr("Supervisor model name"), slmModel_);
  return page;
}

// What the verifier holds a plan to: grip forces, clearance, the safe zone; and the box the
// segmenter looks for objects in.
QWidget* SettingsDialog::robotPage() {
  auto* page = new QWidget(this);
  auto* layout = new QVBoxLayout(page);
  auto* limits = new QGroupBox(tr("Limits every plan is checked against"), page);
  auto* f = new QFormLayout(limits);
  const plan::VerifierSettings& c = base_.limits;
  maxForce_ = number(limits, 0.1, 1000, c.maxForceN, 1, tr(" N"));
  fragileForce_ = number(limits, 0.1, 1000, c.fragileForceN, 1, tr(" N"));
  clearance_ = number(limits, 0, 2, c.obstacleClearance, 3, tr(" m"));
  f->addRow(tr("Max grip force"), maxForce_);
  f->addRow(tr("Fragile grip force"), fragileForce_);
  f->addRow(tr("Obstacle clearance"), clearance_);
  for (int a = 0; a < 3; ++a) {
    auto* row = new QHBoxLayout;
    safeMin_[static_cast<std::size_t>(a)] = number(limits, -10, 10, c.safeZone.min[a], 3, tr(" m"));
    safeMax_[static_cast<std::size_t>(a)] = number(limits, -10, 10, c.safeZone.max[a], 3, tr(" m"));
    safeMin_[static_cast<std::size_t>(a)]->setObjectName(QStringLiteral("safeMin%1").arg(QChar("xyz"[a])));
    safeMax_[static_cast<std::size_t>(a)]->setObjectName(QStringLiteral("safeMax%1").arg(QChar("xyz"[a])));
    row->addWidget(safeMin_[static_cast<std::size_t>(a)]);
    row->addWidget(new QLabel(tr("to"), limits));
    row->addWidget(safeMax_[static_cast<std::size_t>(a)]);
    f->addRow(tr("Safe zone %1").arg(QChar("xyz"[a])), row);
  }
  layout->addWidget(limits);
  auto* box = new QGroupBox(tr("Workspace (where the segmenter looks for objects; amber in the 3D view)"), page);
  auto* boxLayout = new QVBoxLayout(box);
  workspace_ = new WorkspaceEditor(box);
  workspace_->setObjectName(QStringLiteral("workspace"));
  workspace_->setText(base_.workspace);
  boxLayout->addWidget(workspace_);
  layout->addWidget(box);
  layout->addStretch(1);
  return page;
}

// Where plans go (the simulated arm or a rosbridge robot, and the record of what was sent), and
// who approves them.
QWidget* SettingsDialog::linkPage() {
  auto* page = new QWidget(this);
  auto* layout = new QVBoxLayout(page);
  auto* link = new QGroupBox(tr("Robot link"), page);
  link->setObjectName(QStringLiteral("robotLinkGroup"));
  auto* f = new QFormLayout(link);
  robotTarget_ = kinds(link, {QStringLiteral("sim"), QStringLiteral("rosbridge")}, base_.robotTarget);
  robotTarget_->setToolTip(tr("sim: the simulated arm; rosbridge: a robot behind a rosbridge server"));
  f->addRow(tr("Send plans to"), robotTarget_);
  rosUrl_ = new QLineEdit(qs(base_.rosbridgeUrl), link);
  f->addRow(tr("rosbridge URL"), rosUrl_);
  rosPlanTopic_ = new QLineEdit(qs(base_.rosPlanTopic), link);
  f->addRow(tr("Plan topic"), rosPlanTopic_);
  rosStatusTopic_ = new QLineEdit(qs(base_.rosStatusTopic), link);
  f->addRow(tr("Status topic"), rosStatusTopic_);
  rosStopTopic_ = new QLineEdit(qs(base_.rosStopTopic), link);
  f->addRow(tr("Stop topic"), rosStopTopic_);
  rosTargetsTopic_ = new QLineEdit(qs(base_.rosTargetsTopic), link);
  f->addRow(tr("Targets topic (PoseArray)"), rosTargetsTopic_);
  rosStartService_ = new QLineEdit(qs(base_.rosStartService), link);
  f->addRow(tr("Start service"), rosStartService_);
  rosStopService_ = new QLineEdit(qs(base_.rosStopService), link);
  f->addRow(tr("Stop service"), rosStopService_);
  outbox_ = new QLineEdit(qs(base_.outboxFolder), link);
  outbox_->setObjectName(QStringLiteral("outboxFolder"));
  outbox_->setPlaceholderText(tr("default: the user's data folder/outbox"));
  f->addRow(tr("Record of sent plans"), withBrowse(outbox_, PathKind::Folder, tr("Folder for the record of sent plans"), QString()));
  layout->addWidget(link);
  auto* people = new QGroupBox(tr("Operator and approvals"), page);
  people->setObjectName(QStringLiteral("operatorGroup"));
  auto* g = new QFormLayout(people);
  operator_ = new QLineEdit(qs(base_.operatorName), people);
  operator_->setPlaceholderText(tr("default: the login name"));
  g->addRow(tr("Operator (on approvals)"), operator_);
  allowUnsigned_ = new QCheckBox(tr("Allow unsigned approvals although operators' keys exist"), people);
  allowUnsigned_->setChecked(base_.allowUnsignedApprovals);
  allowUnsigned_->setToolTip(tr("Off: once CONFIG/operators/*.pub exist, Send needs the operator's own signing key."));
  g->addRow(QString(), allowUnsigned_);
  layout->addWidget(people);
  auto* watch = new QGroupBox(tr("Watching the cell while a plan executes"), page);
  watch->setObjectName(QStringLiteral("watchGroup"));
  auto* w = new QFormLayout(watch);
  watchRate_ = number(watch, 0.1, 30, base_.watchRateHz, 1, tr(" Hz"));
  watchRate_->setObjectName(QStringLiteral("watchRate"));
  watchRate_->setToolTip(tr("How often the live stream is perceived and compared with the approved scene during a run"));
  w->addRow(tr("Perceive the live stream at"), watchRate_);
  watchTolerance_ = number(watch, 0.2, 50, base_.watchToleranceM * 100, 1, tr(" cm"));
  watchTolerance_->setObjectName(QStringLiteral("watchTolerance"));
  watchTolerance_->setToolTip(tr("A target, grasped or carried object that moved more than this stops the arm before its next step"));
  w->addRow(tr("Stop when a target moved more than"), watchTolerance_);
  layout->addWidget(watch);
  layout->addStretch(1);
  return page;
}

// A path field with a Browse button beside it that opens a file dialog where the field points
// (or the home folder), with the filter given.
QWidget* SettingsDialog::withBrowse(QLineEdit* field, PathKind kind, const QString& caption, const QString& filter) {
  auto* row = new QWidget(field->parentWidget());
  auto* l = new QHBoxLayout(row);
  l->setContentsMargins(0, 0, 0, 0);
  field->setParent(row);
  l->addWidget(field, 1);
  auto* browse = new QPushButton(tr("Browse..."), row);
  browse->setObjectName(field->objectName() + QStringLiteral("Browse"));
  browse->setAutoDefault(false);
  l->addWidget(browse);
  connect(browse, &QPushButton::clicked, this, [this, field, kind, caption, filter] {
    const QString current = field->text().trimmed();
    const QString start = current.isEmpty() ? QDir::homePath() : current;
    const QString chosen = kind == PathKind::Folder ? QFileDialog::getExistingDirectory(this, caption, start)
                                                    : QFileDialog::getSaveFileName(this, caption, start, filter, nullptr,
                                                                                   QFileDialog::DontConfirmOverwrite);
    if (!chosen.isEmpty()) field->setText(QDir::toNativeSeparators(chosen));
  });
  return row;
}

QWidget* SettingsDialog::perceptionPage() {
  auto* page = new QWidget(this);
  auto* f = new QFormLayout(page);
  weights_ = new WeightsEditor(page);
  weights_->setObjectName(QStringLiteral("weights"));
  weights_->setText(base_.weights);
  QStringList strategies;
  for (const auto& s : prompts::vlmStrategies()) strategies << QString::fromStdString(s);
  strategy_ = kinds(page, strategies, base_.strategy);
  iterations_ = new QSpinBox(page);
  iterations_->setRange(1, 50);
  iterations_->setValue(base_.maxIterations);
  tau_ = number(page, 0.01, 0.99, base_.tau, 2, QString());
  prompts_ = new QLineEdit(qs(base_.promptsFolder), page);
  prompts_->setObjectName(QStringLiteral("promptsFolder"));
  prompts_->setPlaceholderText(tr("empty: the standard search path"));
  archive_ = new QLineEdit(qs(base_.archivePath), page);
  archive_->setObjectName(QStringLiteral("archiveFile"));
  f->addRow(tr("Confidence weights"), weights_);
  f->addRow(tr("Strategy"), strategy_);
  f->addRow(tr("Max iterations (N_max)"), iterations_);
  f->addRow(tr("Accept above (tau)"), tau_);
  f->addRow(tr("Prompts folder"), withBrowse(prompts_, PathKind::Folder, tr("Prompts folder"), QString()));
  f->addRow(tr("Archive file"), withBrowse(archive_, PathKind::File, tr("Archive file"),
                                           tr("SQLite archives (*.sqlite *.sqlite3 *.db);;All files (*)")));
  return page;
}

WorkbenchSettings SettingsDialog::settings() const {
  WorkbenchSettings s = base_;
  s.vlm.kind = vlmKind_->currentText().toStdString();
  s.vlm.baseUrl = text(vlmUrl_);
  s.vlm.model = text(vlmModel_);
  s.vlm.apiKey = text(vlmKey_);
  s.rememberApiKey = rememberKey_->isChecked();
  s.imageFormat = imageFormat_->currentText().toStdString();
  s.supervisorKind = slmKind_->currentText().toStdString();
  s.slm.baseUrl = text(slmUrl_);
  s.slm.model = text(slmModel_);
  s.slm.apiKey = s.vlm.apiKey;
  s.limits.maxForceN = maxForce_->value();
  s.limits.fragileForceN = fragileForce_->value();
  s.limits.obstacleClearance = clearance_->value();
  for (int a = 0; a < 3; ++a) {
    s.limits.safeZone.min[a] = safeMin_[static_cast<std::size_t>(a)]->value();
    s.limits.safeZone.max[a] = safeMax_[static_cast<std::size_t>(a)]->value();
  }
  s.workspace = workspace_->text();
  s.outboxFolder = text(outbox_);
  s.robotTarget = robotTarget_->currentText().toStdString();
  s.rosbridgeUrl = text(rosUrl_);
  s.rosPlanTopic = text(rosPlanTopic_);
  s.rosStatusTopic = text(rosStatusTopic_);
  s.rosStopTopic = text(rosStopTopic_);
  s.rosTargetsTopic = text(rosTargetsTopic_);
  s.rosStartService = text(rosStartService_);
  s.rosStopService = text(rosStopService_);
  s.operatorName = text(operator_);
  s.allowUnsignedApprovals = allowUnsigned_->isChecked();
  s.watchRateHz = watchRate_->value();
  s.watchToleranceM = watchTolerance_->value() / 100;
  s.weights = weights_->text();
  s.strategy = strategy_->currentText().toStdString();
  s.maxIterations = iterations_->value();
  s.tau = tau_->value();
  s.promptsFolder = text(prompts_);
  s.archivePath = text(archive_);
  return s;
}

void SettingsDialog::accept() {
  if (auto st = settings().validate(); !st) {
    error_->setText(QString::fromStdString(st.error()));
    return;
  }
  QDialog::accept();
}

}  // namespace gw::ui
