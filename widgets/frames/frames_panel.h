// The sessions and frames dock: open an input (file dialog or drag and drop on the window), play,
// pause and step through a frame sequence at its recorded rate, open and save a session. For a
// recording (a ROS 1 bag or an MCAP file) it lists the topics by role (colour, depth, camera info,
// cloud), preset to the defaults the recording was opened with; picking another reopens it.
#pragma once

#include <QStringList>
#include <QWidget>

class QAction;
class QComboBox;
class QLabel;
class QMimeData;
class QSlider;
class QTimer;

namespace gw::ui {

class InputFacet;
class LoopFacet;
class SceneFacet;
class StatusFacet;

class FramesPanel : public QWidget {
  Q_OBJECT

 public:
  // Opens and steps through the input and its session files; follows the scene (a new frame), the
  // busy state and the loop (no frame is played while it runs).
  FramesPanel(InputFacet& input, const SceneFacet& scene, const LoopFacet& loop, const StatusFacet& statuses,
              QWidget* parent = nullptr);

  QAction* openAction() const { return open_; }
  QAction* openSessionAction() const { return openSession_; }
  QAction* saveSessionAction() const { return saveSession_; }
  QAction* openArchivedAction() const { return openArchived_; }
  bool playing() const;
  void setPlaying(bool on);
  void step(int delta);

 private:
  InputFacet& input_;
  const LoopFacet& loop_;
  QAction *open_, *openSession_, *saveSession_, *openArchived_, *play_, *stepBack_, *stepForward_;
  QSlider* slider_;
  QLabel *source_, *frame_;
  QTimer* timer_;
  QWidget* topicsBox_;
  QComboBox *rgbTopic_, *depthTopic_, *infoTopic_, *cloudTopic_;

  void refresh();
  void tick();
  void chooseInput();
  void chooseArchived();
  void showTopics();
  void pickTopics(QComboBox* changed);
};

// The paths a drop names, local files only; empty when none can be opened.
QStringList droppedPaths(const QMimeData* mime);

}  // namespace gw::ui
