// The workbench's input as panels see it: open files or a live stream, the opened input and its
// frames, which frame is perceived (perception runs on a worker thread), and the session files
// and archived runs that reopen an input with its markers, plan and dialogue.
// An interface: the Workbench implements it (workbench_facets.h); a panel's test may give a fake.
#pragma once

#include "core/result.h"
#include "document/input_source.h"
#include "document/live_input.h"

#include <QObject>
#include <QStringList>

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace gw::ui {

using document::LiveProtocol;

class InputFacet : public QObject {
  Q_OBJECT

 public:
  // Opens an input and perceives its last frame (a sequence: its first). An error when the paths
  // cannot be opened (the sensor status says why too) or perception is busy.
  // A recording's frames come from `topics` (the defaults where they are empty).
  // Another input than the one open starts a clean draft: the plan (archived when it has steps),
  // the dialogue, the execution log and the picked point are cleared. When the draft holds
  // edits not sent, the discard confirmation is asked first (none set: it goes ahead); a "no"
  // keeps everything. A refused input changes nothing and emits openRefused with the full
  // message and the formats that open.
  virtual Status open(const QStringList& paths, const sensors::TopicChoice& topics = {}) = 0;
  virtual void setDiscardConfirmation(std::function<bool(const QString& question)> confirm) = 0;
  // The draft holds operator edits (plan edits, marker moves, names) made since it was loaded
  // or last sent.
  virtual bool hasUnsentEdits() const = 0;
  virtual const document::OpenedInput* opened() const = 0;
  virtual int frameCount() const = 0;
  virtual int frameIndex() const = 0;
  virtual double frameRateHz() const = 0;
  virtual bool showFrame(int index) = 0;  // perceives frame `index` of the opened input
  virtual bool perceiving() const = 0;
  // Subscribes to camera (or point cloud) topics on a rosbridge or Foxglove server (the Foxglove
  // channels of those topics, once advertised) and perceives the newest frame whenever
  // perception is free (document/live_input.h). The stream holds (frames are dropped and
  // counted, never queued) while the loop runs, while any step is approved and while a plan
  // executes, so that the scene under a plan never changes behind the operator's back.
  virtual Status openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics,
                          LiveProtocol protocol = LiveProtocol::Rosbridge) = 0;
  virtual bool live() const = 0;
  virtual const transport::LiveFrameSource* liveSource() const = 0;

  // A session file: the input, frame, task, the operator's marker corrections and object names,
  // the plan draft (approvals are never stored: they hold for one sitting) and the recorded dialogue.
  virtual Status saveSession(const QString& path) = 0;
  // The session file last saved or opened; "" when the sitting has none (a new input clears it).
  virtual QString sessionFile() const = 0;
  // Opens the session's input; markers, plan and dialogue follow once its frame is perceived.
  virtual Status openSession(const QString& path) = 0;
  // A past run from the archive (settings' archive, else the default one): its input reopened
  // when the file is still there, its dialogue replayed, its final plan in the editor.
  virtual Status openArchivedSession(std::int64_t sessionId) = 0;
  // "id  date  task  (outcome)" per archived session, newest first, for the chooser.
  virtual Result<std::vector<std::pair<std::int64_t, QString>>> archivedSessions() const = 0;
  virtual QString archivePath() const = 0;

 signals:
  void inputOpened(const QString& description);
  void openRefused(const QString& message);  // the whole message, for a dialog
  void sessionFileChanged(const QString& path);

 protected:
  explicit InputFacet(QObject* parent = nullptr) : QObject(parent) {}
};

}  // namespace gw::ui
