#include "settings/settings_dialog.h"

#include "prompts/prompt_builder.h"

#include <QCheckBox>
#include <QComboBox>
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

QString qs(const std::string& s) { return QString::fromStdString(s); }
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
  tabs->addTab(backendsPage(), tr("Backends"));
  tabs->addTab(robotPage(), tr("Robot constraints"));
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

QWidget* SettingsDialog::robotPage() {
  auto* page = new QWidget(this);
  auto* f = new QFormLayout(page);
  const plan::VerifierSettings& c = base_.limits;
  maxForce_ = number(page, 0.1, 1000, c.maxForceN, 1, tr(" N"));
  fragileForce_ = number(page, 0.1, 1000, c.fragileForceN, 1, tr(" N"));
  clearance_ = number(page, 0, 2, c.obstacleClearance, 3, tr(" m"));
  f->addRow(tr("Max grip force"), maxForce_);
  f->addRow(tr("Fragile grip force"), fragileForce_);
  f->addRow(tr("Obstacle clearance"), clearance_);
  for (int a = 0; a < 3; ++a) {
    auto* row = new QHBoxLayout;
    safeMin_[static_cast<std::size_t>(a)] = number(page, -10, 10, c.safeZone.min[a], 3, tr(" m"));
    safeMax_[static_cast<std::size_t>(a)] = number(page, -10, 10, c.safeZone.max[a], 3, tr(" m"));
    row->addWidget(safeMin_[static_cast<std::size_t>(a)]);
    row->addWidget(new QLabel(tr("to"), page));
    row->addWidget(safeMax_[static_cast<std::size_t>(a)]);
    f->addRow(tr("Safe zone %1").arg(QChar("xyz"[a])), row);
  }
  workspace_ = new QLineEdit(qs(base_.workspace), page);
  workspace_->setObjectName(QStringLiteral("workspace"));
  workspace_->setPlaceholderText(tr("xmin,ymin,zmin,xmax,ymax,zmax; empty: the arm's reach above the support"));
  workspace_->setToolTip(tr("The box of the robot base frame (metres) the built-in segmenter looks for objects in. "
                            "Empty: the arm's reach above the support plane when the camera is calibrated, "
                            "else everything the sensor sees."));
  f->addRow(tr("Workspace"), workspace_);
  outbox_ = new QLineEdit(qs(base_.outboxFolder), page);
  outbox_->setPlaceholderText(tr("default: the user's data folder/outbox"));
  f->addRow(tr("Record of sent plans"), outbox_);
  robotTarget_ = kinds(page, {QStringLiteral("sim"), QStringLiteral("rosbridge")}, base_.robotTarget);
  robotTarget_->setToolTip(tr("sim: the simulated arm; rosbridge: a robot behind a rosbridge server"));
  f->addRow(tr("Send plans to"), robotTarget_);
  rosUrl_ = new QLineEdit(qs(base_.rosbridgeUrl), page);
  f->addRow(tr("rosbridge URL"), rosUrl_);
  rosPlanTopic_ = new QLineEdit(qs(base_.rosPlanTopic), page);
  f->addRow(tr("Plan topic"), rosPlanTopic_);
  rosStatusTopic_ = new QLineEdit(qs(base_.rosStatusTopic), page);
  f->addRow(tr("Status topic"), rosStatusTopic_);
  rosStopTopic_ = new QLineEdit(qs(base_.rosStopTopic), page);
  f->addRow(tr("Stop topic"), rosStopTopic_);
  rosTargetsTopic_ = new QLineEdit(qs(base_.rosTargetsTopic), page);
  f->addRow(tr("Targets topic (PoseArray)"), rosTargetsTopic_);
  rosStartService_ = new QLineEdit(qs(base_.rosStartService), page);
  f->addRow(tr("Start service"), rosStartService_);
  rosStopService_ = new QLineEdit(qs(base_.rosStopService), page);
  f->addRow(tr("Stop service"), rosStopService_);
  operator_ = new QLineEdit(qs(base_.operatorName), page);
  operator_->setPlaceholderText(tr("default: the login name"));
  f->addRow(tr("Operator (on approvals)"), operator_);
  allowUnsigned_ = new QCheckBox(tr("Allow unsigned approvals although operators' keys exist"), page);
  allowUnsigned_->setChecked(base_.allowUnsignedApprovals);
  allowUnsigned_->setToolTip(tr("Off: once CONFIG/operators/*.pub exist, Send needs the operator's own signing key."));
  f->addRow(QString(), allowUnsigned_);
  return page;
}

QWidget* SettingsDialog::perceptionPage() {
  auto* page = new QWidget(this);
  auto* f = new QFormLayout(page);
  weights_ = new QLineEdit(qs(base_.weights), page);
  weights_->setToolTip(tr("default | precision | dynamic | cluttered | l1,l2,l3,l4"));
  QStringList strategies;
  for (const auto& s : prompts::vlmStrategies()) strategies << QString::fromStdString(s);
  strategy_ = kinds(page, strategies, base_.strategy);
  iterations_ = new QSpinBox(page);
  iterations_->setRange(1, 50);
  iterations_->setValue(base_.maxIterations);
  tau_ = number(page, 0.01, 0.99, base_.tau, 2, QString());
  prompts_ = new QLineEdit(qs(base_.promptsFolder), page);
  prompts_->setPlaceholderText(tr("empty: the standard search path"));
  archive_ = new QLineEdit(qs(base_.archivePath), page);
  f->addRow(tr("Confidence weights"), weights_);
  f->addRow(tr("Strategy"), strategy_);
  f->addRow(tr("Max iterations (N_max)"), iterations_);
  f->addRow(tr("Accept above (tau)"), tau_);
  f->addRow(tr("Prompts folder"), prompts_);
  f->addRow(tr("Archive file"), archive_);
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
  s.workspace = text(workspace_);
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
  s.weights = text(weights_);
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
