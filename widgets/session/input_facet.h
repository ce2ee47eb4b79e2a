// The workbench's input as panels see it: open files or a live stream, the opened input and its
// frames, which frame is perceived (perception runs on a worker thread), and the session files
// and archived runs that reopen an input with its markers, plan and dialogue.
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

class Workbench;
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
  Status open(const QStringList& paths, const sensors::TopicChoice& topics = {});
  void setDiscardConfirmation(std::function<bool(const QString& question)> confirm);
  // The draft holds operator edits (plan edits, marker moves, names) made since it was loaded
  // or last sent.
  bool hasUnsentEdits() const;
  const document::OpenedInput* opened() const;
  int frameCount() const;
  int frameIndex() const;
  double frameRateHz() const;
  bool showFrame(int index);  // perceives frame `index` of the opened input
  bool perceiving() const;
  // Subscribes to camera (or point cloud) topics on a rosbridge or Foxglove server (the Foxglove
  // channels of those topics, once advertised) and perceives the newest frame whenever
  // perception is free (document/live_input.h). The stream holds (frames are dropped and
  // counted, never queued) while the loop runs, while any step is approved and while a plan
  // executes, so that the scene under a plan never changes behind the operator's back.
  Status openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics,
                  LiveProtocol protocol = LiveProtocol::Rosbridge);
  bool live() const;
  const transport::LiveFrameSource* liveSource() const;

  // A session file: the input, frame, task, the operator's marker corrections and object names,
  // the plan draft (approvals are never stored: they hold for one sitting) and the recorded dialogue.
  Status saveSession(const QString& path);
  // The session file last saved or opened; "" when the sitting has none (a new input clears it).
  QString sessionFile() const;
  // Opens the session's input; markers, plan and dialogue follow once its frame is perceived.
  Status openSession(const QString& path);
  // A past run from the archive (settings' archive, else the default one): its input reopened
  // when the file is still there, its dialogue replayed, its final plan in the editor.
  Status openArchivedSession(std::int64_t sessionId);
  // "id  date  task  (outcome)" per archived session, newest first, for the chooser.
  Result<std::vector<std::pair<std::int64_t, QString>>> archivedSessions() const;
  QString archivePath() const;

 signals:
  void inputOpened(const QString& description);
  void openRefused(const QString& message);  // the whole message, for a dialog
  void sessionFileChanged(const QString& path);

 private:
  friend class Workbench;
  explicit InputFacet(Workbench& wb) : wb_(wb) {}
  Workbench& wb_;
};

}  // namespace gw::ui
