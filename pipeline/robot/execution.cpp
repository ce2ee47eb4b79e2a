#include "robot/execution.h"

namespace gw::robot {

const char* executionEventName(ExecutionEvent::Kind kind) {
  switch (kind) {
    case ExecutionEvent::Kind::Refused: return "refused";
    case ExecutionEvent::Kind::Started: return "started";
    case ExecutionEvent::Kind::StepStarted: return "step_started";
    case ExecutionEvent::Kind::StepDone: return "step_done";
    case ExecutionEvent::Kind::StepFailed: return "step_failed";
    case ExecutionEvent::Kind::Finished: return "finished";
    case ExecutionEvent::Kind::Stopped: return "stopped";
    case ExecutionEvent::Kind::LinkLost: return "link_lost";
  }
  return "unknown";
}

bool isTerminal(ExecutionEvent::Kind kind) {
  using K = ExecutionEvent::Kind;
  return kind == K::Refused || kind == K::StepFailed || kind == K::Finished ||
         kind == K::Stopped || kind == K::LinkLost;
}

}  // namespace gw::robot
