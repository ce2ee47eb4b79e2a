// The sessions and frames dock: open an input (file dialog or drag and drop on the window), play,
// pause and step through a frame sequence at its recorded rate, open and save a session.
#pragma once

#include <QStringList>
#include <QWidget>

class QAction;
class QLabel;
class QMimeData;
class QSlider;
class QTimer;

namespace gw::ui {

class Workbench;

class FramesPanel : public QWidget {
  Q_OBJECT

 public:
  explicit FramesPanel(Workbench& workbench, QWidget* parent = nullptr);

  QAction* openAction() const { return open_; }
  QAction* openSessionAction() const { return openSession_; }
  QAction* saveSessionAction() const { return saveSession_; }
  QAction* openArchivedAction() const { return openArchived_; }
  bool playing() const;
  void setPlaying(bool on);
  void step(int delta);

 private:
  Workbench& workbench_;
  QAction *open_, *openSession_, *saveSession_, *openArchived_, *play_, *stepBack_, *stepForward_;
  QSlider* slider_;
  QLabel *source_, *frame_;
  QTimer* timer_;

  void refresh();
  void tick();
  void chooseInput();
  void chooseArchived();
};

// The paths a drop names, local files only; empty when none can be opened.
QStringList droppedPaths(const QMimeData* mime);

}  // namespace gw::ui
