// Approval files as execute reads them: robot::loadApproval (format, hex ids, version 2's bound
// steps), then robot::checkForExecution, which holds every rule (signature by the operator's own
// trusted key, expiry, the plan's hash and steps, the scene and its cloud, the bound plan, the
// settings, the arm, the ledger) against the plan and scene of fuzz/seeds/approval_fixture (what
// the seed approvals were made for), with alice's trusted key and a ledger in /dev/shm. The reader takes a path: the
// bytes go to a file in /dev/shm.
#include "fuzz_support.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "robot/approval.h"
#include "robot/approval_ledger.h"
#include "robot/approval_unit.h"
#include "robot/operator_keys.h"

#include <fstream>
#include <memory>

namespace {

struct ApprovalFixture {
  gw::plan::Plan plan;
  gw::robot::BoundScene scene;
  std::string operators;
  std::unique_ptr<gw::robot::ApprovalLedger> ledger;
};

std::string readApprovalSeed(const std::string& name) {
  std::ifstream in(std::string(GW_FUZZ_SEEDS) + "/approval_fixture/" + name, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

ApprovalFixture& approvalFixture() {
  static ApprovalFixture f = [] {
    ApprovalFixture x;
    auto plan = gw::plan::planFromJson(nlohmann::json::parse(readApprovalSeed("plan.json")));
    if (!plan) std::abort();
    x.plan = *plan;
    const std::string sceneText = readApprovalSeed("scene.json");
    auto scene = gw::plan::sceneFromJson(nlohmann::json::parse(sceneText), "scene.json", false);
    if (!scene) std::abort();
    // The scene and cloud the seed approvals were made on (their hashes), and the public key of
    // alice, who signed seeds/approval/signed.json.
    x.scene = gw::robot::boundSceneInMemory(*scene, sceneText, readApprovalSeed("cloud_sha256.txt"));
    x.operators = std::string(GW_FUZZ_SEEDS) + "/approval_fixture/operators";
    auto ledger = gw::robot::ApprovalLedger::open(gw::fuzz::scratchPath("approvals.sqlite"));
    if (!ledger) std::abort();
    x.ledger = std::move(*ledger);
    return x;
  }();
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("approval.json");
  ApprovalFixture& f = approvalFixture();
  gw::fuzz::writeFile(path, data, size);
  auto approval = gw::robot::loadApproval(path);
  if (!approval) return 0;
  (void)gw::robot::approvalSigningText(*approval);
  (void)gw::robot::parseUtc(approval->approvedAt);
  (void)gw::robot::approvalExpired(*approval, 1.7e9);
  (void)gw::robot::approvalMismatch(f.plan, *approval);
  for (bool allowUnsigned : {false, true}) {
    gw::robot::ExecutionRequest request;
    request.plan = &f.plan;
    request.approval = &*approval;
    request.scene = &f.scene;
    request.arm = "none";
    request.operatorsDir = f.operators;
    request.allowUnsigned = allowUnsigned;
    request.ledger = f.ledger.get();
    request.robot = "fuzz";
    // A minute after it was approved: an approval the input dates gets past its expiry check.
    const auto approvedAt = gw::robot::parseUtc(approval->approvedAt);
    request.nowEpochS = approvedAt ? *approvedAt + 60 : 1.7e9;
    (void)gw::robot::checkForExecution(request);
  }
  return 0;
}
