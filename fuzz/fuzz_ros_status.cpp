// rosbridge frames as the robot side sends them, one per input line (and the whole input once as
// a binary CBOR frame), through the client's frame decoding (publish, service_response, status, anything else) and the executor's handling of the
// robot's status messages (std_msgs/String JSON: approval_id, state, step_id, message) while an
// approved three-step plan runs. Neither class has a public way to feed a frame without a
// WebSocket server, so both classes befriend gw::rosbridge::FuzzAccess, defined here.
#include <QCoreApplication>
#include <QObject>
#include <QPointer>
#include <QString>
#include <QTimer>
#include <QUrl>
#include <QWebSocket>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "rosbridge/rosbridge_client.h"
#include "rosbridge/rosbridge_executor.h"

#include "plan/plan.h"
#include "robot/approval.h"

namespace gw::rosbridge {

// As execute() leaves an executor once the plan was sent (the client is never connected here).
struct FuzzAccess {
  static void startRun(RosbridgeExecutor& e, const plan::Plan& plan, const std::string& approvalId,
                       std::uint64_t generation) {
    e.ackTimer_.stop();
    e.approvalTimer_.stop();
    e.executing_ = true;
    e.plan_ = plan;
    e.approvalId_ = e.lastApprovalId_ = approvalId;
    e.step_ = -1;
    e.stepDone_ = false;
    e.generation_ = generation;
    e.sent_.clear();
  }
  static void handleFrame(RosbridgeClient& c, const std::string& text) { c.handleFrame(text); }
  static void handleCbor(RosbridgeClient& c, const QByteArray& bytes) { c.handleCbor(bytes); }
};

}  // namespace gw::rosbridge

namespace {

constexpr const char* kRosApprovalId = "0123456789abcdef0123456789abcdef";

struct RosWorld {
  gw::plan::Plan plan;
  gw::robot::ExecutionAuthority authority;
  gw::robot::Approval approval;
  std::unique_ptr<gw::rosbridge::RosbridgeClient> client;
  std::unique_ptr<gw::rosbridge::RosbridgeExecutor> executor;
};

RosWorld& rosWorld() {
  static RosWorld* w = [] {
    static int argc = 1;
    static char name[] = "fuzz_ros_status";
    static char* argv[] = {name, nullptr};
    if (!QCoreApplication::instance()) new QCoreApplication(argc, argv);  // a test has its own
    auto* w = new RosWorld;
    const auto plan = gw::plan::planFromJson(nlohmann::json::parse(R"json({"task_steps": [
        {"step_id": 1, "action": "move_to([0.4, 0.1, 0.3])"},
        {"step_id": "2", "action": "grasp('mug', force=4)"},
        {"step_id": "3b", "action": "release()"}]})json"));
    if (!plan) __builtin_trap();
    w->plan = *plan;
    auto approval = gw::robot::makeApproval(w->plan, std::string(64, 'a'), "scene.json", "fuzz");
    if (!approval) __builtin_trap();
    w->approval = *approval;
    w->approval.id = kRosApprovalId;
    w->authority.grant(w->approval);
    w->client = std::make_unique<gw::rosbridge::RosbridgeClient>();
    w->executor = std::make_unique<gw::rosbridge::RosbridgeExecutor>(*w->client, w->authority);
    return w;
  }();
  return *w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RosWorld& w = rosWorld();
  gw::rosbridge::FuzzAccess::startRun(*w.executor, w.plan, kRosApprovalId, w.authority.generation());
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    gw::rosbridge::FuzzAccess::handleFrame(*w.client, text.substr(at, end - at));
    at = end + 1;
  }
  gw::rosbridge::FuzzAccess::handleCbor(*w.client, QByteArray(reinterpret_cast<const char*>(data), qsizetype(size)));
  // A status never makes the executor run a step the plan does not have.
  const int step = w.executor->currentStep();
  if (step < -1 || step >= static_cast<int>(w.plan.steps.size())) __builtin_trap();
  return 0;
}
