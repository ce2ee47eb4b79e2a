#include "frames/frames_panel.h"

#include "common/resources.h"
#include "recordings/recording.h"
#include "session/file_dialogs.h"
#include "session/input_facet.h"
#include "session/loop_facet.h"
#include "session/scene_facet.h"
#include "session/status_facet.h"

#include <QAction>
#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QMessageBox>
#include <QMimeData>
#include <QSlider>
#include <QTimer>
#include <QToolBar>
#include <QUrl>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace gw::ui {

QStringList droppedPaths(const QMimeData* mime) {
  QStringList paths;
  if (!mime || !mime->hasUrls()) return paths;
  for (const QUrl& u : mime->urls())
    if (u.isLocalFile()) paths << u.toLocalFile();
  if (paths.size() > 2) paths.clear();  // one input, or an RGB-D pair
  return paths;
}

FramesPanel::FramesPanel(InputFacet& input, const SceneFacet& scene, const LoopFacet& loop,
                         const StatusFacet& statuses, QWidget* parent)
    : QWidget(parent), input_(input), loop_(loop) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QToolBar(this);
  bar->setIconSize(QSize(18, 18));
  open_ = bar->addAction(icon(QStringLiteral("open")), tr("Open input..."));
  open_->setShortcut(QKeySequence::Open);
  open_->setObjectName(QStringLiteral("openInput"));
  openSession_ = bar->addAction(tr("Open session..."));
  saveSession_ = bar->addAction(tr("Save session..."));
  saveSession_->setShortcut(QKeySequence::Save);
  openArchived_ = bar->addAction(tr("Replay from archive..."));
  openArchived_->setToolTip(tr("Open a past run from the session archive and replay its dialogue"));
  bar->addSeparator();
  stepBack_ = bar->addAction(tr("<"));
  stepBack_->setToolTip(tr("Previous frame"));
  play_ = bar->addAction(icon(QStringLiteral("play")), tr("Play"));
  play_->setCheckable(true);
  stepForward_ = bar->addAction(icon(QStringLiteral("step")), tr("Step"));
  stepForward_->setToolTip(tr("Next frame"));
  layout->addWidget(bar);
  auto* row = new QHBoxLayout;
  slider_ = new QSlider(Qt::Horizontal, this);
  frame_ = new QLabel(this);
  row->addWidget(slider_, 1);
  row->addWidget(frame_);
  layout->addLayout(row);
  source_ = new QLabel(this);
  source_->setWordWrap(true);
  source_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(source_);
  topicsBox_ = new QWidget(this);
  auto* topics = new QFormLayout(topicsBox_);
  topics->setContentsMargins(0, 0, 0, 0);
  for (auto [combo, label, name] : {std::tuple{&rgbTopic_, tr("Colour"), "rgbTopic"}, {&depthTopic_, tr("Depth"), "depthTopic"},
                                    {&infoTopic_, tr("Camera info"), "infoTopic"}, {&cloudTopic_, tr("Cloud"), "cloudTopic"}}) {
    *combo = new QComboBox(topicsBox_);
    (*combo)->setObjectName(QString::fromLatin1(name));
    topics->addRow(label, *combo);
    QComboBox* c = *combo;
    connect(c, &QComboBox::activated, this, [this, c] { pickTopics(c); });
  }
  topicsBox_->setVisible(false);
  layout->addWidget(topicsBox_);
  layout->addStretch(1);
  timer_ = new QTimer(this);
  for (QAction* a : {open_, saveSession_}) {
    a->setShortcutContext(Qt::WindowShortcut);
    addAction(a);
  }

  connect(open_, &QAction::triggered, this, &FramesPanel::chooseInput);
  connect(openSession_, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open a session"), dialogFolder(QStringLiteral("sessions")),
                                                      sessionFileFilter());
    if (path.isEmpty()) return;
    rememberDialogFolder(QStringLiteral("sessions"), path);
    if (auto st = input_.openSession(path); !st) QMessageBox::warning(this, tr("Open session"), QString::fromStdString(st.error()));
  });
  connect(saveSession_, &QAction::triggered, this, [this] {
    const QString current = input_.sessionFile();
    const QString suggested = !current.isEmpty() ? current
                                                 : dialogFolder(QStringLiteral("sessions")) + QStringLiteral("/session.gwsession.json");
    QString path = QFileDialog::getSaveFileName(this, tr("Save the session"), suggested, sessionFileFilter());
    if (path.isEmpty()) return;
    if (!path.endsWith(QStringLiteral(".json"))) path += QStringLiteral(".gwsession.json");
    rememberDialogFolder(QStringLiteral("sessions"), path);
    // Saved: the status bar says where (Workbench::saveSession) and the window title shows it.
    if (auto st = input_.saveSession(path); !st) QMessageBox::warning(this, tr("Save session"), QString::fromStdString(st.error()));
  });
  connect(openArchived_, &QAction::triggered, this, &FramesPanel::chooseArchived);
  connect(play_, &QAction::toggled, this, &FramesPanel::setPlaying);
  connect(stepBack_, &QAction::triggered, this, [this] { step(-1); });
  connect(stepForward_, &QAction::triggered, this, [this] { step(1); });
  connect(slider_, &QSlider::sliderReleased, this, [this] { input_.showFrame(slider_->value()); });
  connect(timer_, &QTimer::timeout, this, &FramesPanel::tick);
  connect(&input_, &InputFacet::inputOpened, this, [this](const QString& d) {
    source_->setText(d);
    showTopics();
  });
  connect(&scene, &SceneFacet::sceneChanged, this, &FramesPanel::refresh);
  connect(&statuses, &StatusFacet::busyChanged, this, &FramesPanel::refresh);
  refresh();
}

void FramesPanel::chooseInput() {
  const QStringList paths = QFileDialog::getOpenFileNames(
      this, tr("Open a scene, a PCD, a KITTI frame (any of its files), an RGB-D pair (both images) or a recording"),
      dialogFolder(QStringLiteral("inputs")), inputFileFilter());
  if (paths.isEmpty()) return;
  rememberDialogFolder(QStringLiteral("inputs"), paths.front());
  (void)input_.open(paths);  // a refusal is shown through openRefused() and message()
}

// Each role lists the topics of its message types; the cloud and the colour/depth pair exclude
// each other, so both offer "(none)".
void FramesPanel::showTopics() {
  const document::OpenedInput* in = input_.opened();
  topicsBox_->setVisible(in && !in->topics.empty());
  if (!in || in->topics.empty()) return;
  using recordings::MessageKind;
  auto fill = [&](QComboBox* combo, std::initializer_list<MessageKind> kinds, const std::string& chosen) {
    const QSignalBlocker block(combo);
    combo->clear();
    combo->addItem(tr("(none)"), QString());
    for (const auto& t : in->topics) {
      const MessageKind k = recordings::kindOfType(t.type);
      if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) continue;
      combo->addItem(tr("%1 (%2, %n message(s))", nullptr, t.messages).arg(QString::fromStdString(t.topic), QString::fromStdString(t.type)),
                     QString::fromStdString(t.topic));
    }
    combo->setCurrentIndex(std::max(0, combo->findData(QString::fromStdString(chosen))));
  };
  fill(rgbTopic_, {MessageKind::Image, MessageKind::CompressedImage}, in->chosen.rgb);
  fill(depthTopic_, {MessageKind::Image, MessageKind::CompressedImage}, in->chosen.depth);
  fill(infoTopic_, {MessageKind::CameraInfo}, in->chosen.info);
  fill(cloudTopic_, {MessageKind::PointCloud2}, in->chosen.cloud);
}

void FramesPanel::pickTopics(QComboBox* changed) {
  const document::OpenedInput* in = input_.opened();
  if (!in) return;
  auto topic = [](QComboBox* c) { return c->currentData().toString().toStdString(); };
  sensors::TopicChoice choice{topic(rgbTopic_), topic(depthTopic_), topic(infoTopic_), topic(cloudTopic_)};
  if (changed == cloudTopic_ && !choice.cloud.empty()) choice.rgb.clear(), choice.depth.clear();
  if (changed != cloudTopic_) choice.cloud.clear();
  QStringList paths;
  for (const auto& p : in->paths) paths << QString::fromStdString(p);
  if (!input_.open(paths, choice)) showTopics();  // refused: the panel shows what is open
}

void FramesPanel::chooseArchived() {
  auto sessions = input_.archivedSessions();
  if (!sessions || sessions->empty()) {
    QMessageBox::information(this, tr("Archive"), sessions ? tr("%1 holds no session yet.").arg(input_.archivePath())
                                                           : QString::fromStdString(sessions.error()));
    return;
  }
  QStringList items;
  for (const auto& s : *sessions) items << s.second;
  bool ok = false;
  const QString choice = QInputDialog::getItem(this, tr("Replay from the archive"), input_.archivePath(), items, 0, false, &ok);
  if (!ok) return;
  const auto id = (*sessions)[static_cast<std::size_t>(items.indexOf(choice))].first;
  if (auto st = input_.openArchivedSession(id); !st) QMessageBox::warning(this, tr("Archive"), QString::fromStdString(st.error()));
}

bool FramesPanel::playing() const { return timer_->isActive(); }

void FramesPanel::setPlaying(bool on) {
  const double rate = input_.frameRateHz();
  if (on && rate > 0 && input_.frameCount() > 1) {
    timer_->start(static_cast<int>(std::lround(1000.0 / rate)));
  } else {
    timer_->stop();
  }
  const QSignalBlocker block(play_);
  play_->setChecked(timer_->isActive());
  play_->setIcon(icon(timer_->isActive() ? QStringLiteral("pause") : QStringLiteral("play")));
  play_->setText(timer_->isActive() ? tr("Pause") : tr("Play"));
}

// At the recorded rate when perception keeps up; a frame is skipped rather than queued when not.
void FramesPanel::tick() {
  if (input_.perceiving() || loop_.running()) return;
  const int next = input_.frameIndex() + 1;
  if (next >= input_.frameCount()) return setPlaying(false);
  input_.showFrame(next);
}

void FramesPanel::step(int delta) {
  setPlaying(false);
  input_.showFrame(input_.frameIndex() + delta);
}

void FramesPanel::refresh() {
  const int count = input_.frameCount();
  const int index = input_.frameIndex();
  const bool busy = input_.perceiving();
  slider_->setRange(0, std::max(0, count - 1));
  if (!slider_->isSliderDown()) slider_->setValue(std::max(0, index));
  slider_->setEnabled(count > 1 && !busy);
  frame_->setText(count > 0 ? tr("frame %1 / %2%3").arg(index + 1).arg(count)
                                 .arg(input_.frameRateHz() > 0 ? tr(" at %1 Hz").arg(input_.frameRateHz()) : QString())
                            : tr("no input"));
  stepBack_->setEnabled(count > 1 && index > 0);
  stepForward_->setEnabled(count > 1 && index + 1 < count);
  play_->setEnabled(count > 1 && input_.frameRateHz() > 0);
  saveSession_->setEnabled(input_.opened() != nullptr);
}

}  // namespace gw::ui
