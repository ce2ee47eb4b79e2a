// The workbench's supervision loop as panels see it: the task, running and cancelling the loop
// on the current scene (on a worker thread), its dialogue as it grows and its outcome.
// An interface: the Workbench implements it (workbench_facets.h); a panel's test may give a fake.
#pragma once

#include "core/result.h"
#include "document/dialogue_log.h"
#include "loop/loop.h"

#include <QObject>
#include <QString>

#include <optional>

namespace gw::ui {

class LoopFacet : public QObject {
  Q_OBJECT

 public:
  virtual QString task() const = 0;
  virtual void setTask(const QString& task) = 0;
  // Starts the loop on the current scene; refused while the loop runs or a plan executes.
  virtual Status run(const QString& task) = 0;
  virtual void cancel() = 0;
  virtual bool running() const = 0;
  virtual const document::DialogueLog& dialogue() const = 0;
  virtual const std::optional<loop::LoopOutcome>& outcome() const = 0;

 signals:
  void loopStarted();
  void dialogueChanged(int entry);  // -1: the whole log
  void loopFinished(bool accepted);

 protected:
  explicit LoopFacet(QObject* parent = nullptr) : QObject(parent) {}
};

}  // namespace gw::ui
