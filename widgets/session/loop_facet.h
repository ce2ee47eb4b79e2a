// The workbench's supervision loop as panels see it: the task, running and cancelling the loop
// on the current scene (on a worker thread), its dialogue as it grows and its outcome.
#pragma once

#include "core/result.h"
#include "document/dialogue_log.h"
#include "loop/loop.h"

#include <QObject>
#include <QString>

#include <optional>

namespace gw::ui {

class Workbench;

class LoopFacet : public QObject {
  Q_OBJECT

 public:
  QString task() const;
  void setTask(const QString& task);
  // Starts the loop on the current scene; refused while the loop runs or a plan executes.
  Status run(const QString& task);
  void cancel();
  bool running() const;
  const document::DialogueLog& dialogue() const;
  const std::optional<loop::LoopOutcome>& outcome() const;

 signals:
  void loopStarted();
  void dialogueChanged(int entry);  // -1: the whole log
  void loopFinished(bool accepted);

 private:
  friend class Workbench;
  explicit LoopFacet(Workbench& wb) : wb_(wb) {}
  Workbench& wb_;
};

}  // namespace gw::ui
