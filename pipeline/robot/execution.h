// What an execution reports, whichever arm runs it (the simulated arm, a rosbridge robot): step
// progress, the end, and the safe states it can stop in. The GUI's execution panel and
// `groundwork execute` read only these.
#pragma once

#include <string>

namespace gw::robot {

struct ExecutionEvent {
  enum class Kind {
    Refused,      // nothing was sent: the plan is not approved, or the approval is stale
    Started,      // the plan was handed to the arm
    StepStarted,  // step `step` (0-based) began
    StepDone,
    StepFailed,   // the arm could not do the step; the execution stops there
    Finished,     // every step done
    Stopped,      // the operator stopped it (or the approval went stale mid-run)
    LinkLost,     // the connection to the arm dropped; the arm's state is unknown
  };
  Kind kind = Kind::Started;
  int step = -1;           // 0-based index into the plan, -1 when not about one step
  std::string stepId;      // the plan's step_id
  std::string message;     // one line for the operator
  double progress = 0;     // 0..1 within the step (StepStarted/StepDone), when known
};

const char* executionEventName(ExecutionEvent::Kind kind);
// True for the events after which nothing runs any more.
bool isTerminal(ExecutionEvent::Kind kind);

}  // namespace gw::robot
