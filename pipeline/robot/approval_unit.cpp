#include "robot/approval_unit.h"

#include "core/files.h"
#include "core/json_limits.h"
#include "plan/object_points.h"
#include "core/sha256.h"
#include "plan/obstacles.h"
#include "robot/bound_plan.h"
#include "robot/operator_keys.h"

#include <ctime>
#include <filesystem>

namespace gw::robot {
namespace {

constexpr std::uint64_t kMaxSceneBytes = 64ull << 20;
constexpr std::uint64_t kMaxCloudBytes = 1024ull << 20;  // ObstacleCloud::load reads no more

std::string firstFinding(const plan::Verification& v) {
  const plan::Finding& f = v.findings.front();
  return (f.stepId.empty() ? std::string("plan") : "step " + f.stepId) + (f.kind.empty() ? "" : " [" + f.kind + "]") +
         ": " + f.message;
}

std::string allFindings(const plan::Verification& v) {
  std::string out;
  for (const auto& f : v.findings)
    out += "\n  " + (f.stepId.empty() ? std::string("plan") : "step " + f.stepId) +
           (f.kind.empty() ? "" : " [" + f.kind + "]") + ": " + f.message;
  return out;
}

std::string firstStepDifference(const nlohmann::json& approved, const nlohmann::json& now) {
  for (std::size_t i = 0; i < approved.size() || i < now.size(); ++i) {
    const nlohmann::json a = i < approved.size() ? approved[i] : nlohmann::json();
    const nlohmann::json b = i < now.size() ? now[i] : nlohmann::json();
    if (a == b) continue;
    auto text = [](const nlohmann::json& s) {
      return s.is_object() && s.contains("canonical") && s["canonical"].is_string() ? s["canonical"].get<std::string>()
                                                                                   : std::string("(no step)");
    };
    return "step " + std::to_string(i + 1) + ": approved '" + text(a) + "', now '" + text(b) + "'";
  }
  return "the steps are the same";
}

// The trusted key named after `name`, "" when there is none.
std::string trustedKeyOf(const std::vector<TrustedKey>& keys, const std::string& name) {
  for (const auto& k : keys)
    if (k.name == name) return k.publicKeyHex;
  return {};
}

std::string ownerOf(const std::vector<TrustedKey>& keys, const std::string& publicKeyHex) {
  for (const auto& k : keys)
    if (k.publicKeyHex == publicKeyHex) return k.name;
  return {};
}

Status checkSignature(const ExecutionRequest& r, const Approval& a) {
  const std::vector<TrustedKey> keys = trustedKeys(r.operatorsDir);
  if (a.signature.empty()) {
    if (r.requireSignature)
      return makeError("refused: approval " + a.id + " is not signed and --require-signature is set");
    if (!keys.empty() && !r.allowUnsigned)
      return makeError("refused: approval " + a.id + " is not signed, and operators' keys exist in " + r.operatorsDir +
                       ": an unsigned approval runs only with --allow-unsigned (or the workbench's "
                       "\"allow unsigned approvals\" setting)");
    return {};
  }
  if (!verifySignature({a.signatureKey, a.signature}, approvalSigningText(a)))
    return makeError("refused: the signature of approval " + a.id +
                     " does not match its contents (forged or edited after signing)");
  const std::string own = trustedKeyOf(keys, a.operatorName);
  if (!own.empty() && own == a.signatureKey) return {};
  const std::string owner = ownerOf(keys, a.signatureKey);
  if (!owner.empty())
    return makeError("refused: approval " + a.id + " is given by " + a.operatorName + " but signed with " + owner +
                     "'s key: a key signs only for its own operator");
  if (!keys.empty() || r.requireSignature)
    return makeError("refused: approval " + a.id + " is signed by a key that is not among the trusted operators' keys in " +
                     r.operatorsDir + (own.empty() ? " (there is no " + a.operatorName + ".pub)" : std::string()));
  return {};  // no key is trusted here yet: a valid signature is no less than none
}

}  // namespace

Result<BoundScene> readBoundScene(const std::string& path) {
  auto bytes = readFile(path, kMaxSceneBytes);
  if (!bytes) return Error{bytes.error()};
  BoundScene out;
  out.path = path;
  out.sha256 = sha256Hex(*bytes);
  auto j = parseJsonBounded(*bytes, path);
  if (!j) return Error{j.error()};
  auto scene = plan::sceneFromJson(*j, path, false);
  if (!scene) return Error{scene.error()};
  out.scene = std::move(scene).value();
  if (!out.scene.cloudPath.empty()) {
    const std::string& cloud = out.scene.cloudPath;
    auto hashOf = [&cloud]() -> Result<std::string> {
      auto data = readFile(cloud, kMaxCloudBytes);
      if (!data) return Error{data.error()};
      return sha256Hex(*data);  // the bytes are not kept while PCL reads the file
    };
    auto before = hashOf();
    if (!before) return makeError(path + ": its cloud: " + before.error());
    auto loaded = plan::ObstacleCloud::load(cloud);
    if (!loaded) return makeError(path + ": its cloud: " + loaded.error());
    auto after = hashOf();
    if (!after || *after != *before)
      return makeError(path + ": its cloud " + cloud + " changed while it was read; refusing to bind it");
    const std::string hash = *before;
    out.scene.cloud = *loaded;
    out.cloudSha256 = hash;
  }
  // The objects' points the verifier's geometry checks judge (objects_base.pcd, or the cloud's
  // points inside their extents), as loadScene gives them.
  if (auto st = plan::loadObjectPoints(out.scene, path); !st) return Error{st.error()};
  return out;
}

BoundScene boundSceneInMemory(plan::Scene scene, const std::string& sceneJsonText, std::string cloudSha256) {
  BoundScene out;
  out.scene = std::move(scene);
  out.sha256 = sha256Hex(sceneJsonText);
  out.cloudSha256 = out.scene.cloud ? std::move(cloudSha256) : std::string();
  return out;
}

Result<Approval> approvePlan(const ApprovalRequest& r) {
  if (!r.plan || !r.scene) return makeError("not approved: no plan or no scene to approve it on");
  const plan::Verification v = plan::verifyPlan(*r.plan, r.scene->scene, r.task, r.settings);
  if (!v.clean())
    return makeError("not approved: the verifier reports " + std::to_string(v.findings.size()) + " finding(s):" +
                     allFindings(v));
  ApprovalBinding binding;
  binding.scene = &r.scene->scene;
  binding.settingsSha256 = approvalSettingsSha256(plan::toJson(r.settings));
  binding.arm = r.arm;
  binding.cloudSha256 = r.scene->cloudSha256;
  binding.validForS = r.validForS;
  auto approval = makeBoundApproval(*r.plan, r.scene->sha256, r.scene->path, r.operatorName, binding);
  if (!approval) return makeError("not approved: " + approval.error());
  // What is sent is the bound plan (named targets as coordinates): it must pass on its own.
  auto bound = bindSteps(*r.plan, r.scene->scene);
  if (!bound) return makeError("not approved: " + bound.error());
  const plan::Verification boundCheck = plan::verifyPlan(boundPlan(*r.plan, *bound), r.scene->scene, r.task, r.settings);
  if (!boundCheck.clean())
    return makeError("not approved: with its targets resolved to coordinates the verifier reports: " +
                     firstFinding(boundCheck));
  if (r.signing == Signing::Never) return approval;
  const std::string keyPath = operatorKeyFiles(r.configDir, "").privateKey;
  std::error_code ec;
  if (!std::filesystem::exists(keyPath, ec)) {
    if (r.signing == Signing::Required)
      return makeError("not approved: no operator key at " + keyPath + " (run 'groundwork operator init --name " +
                       r.operatorName + "')");
    return approval;
  }
  auto sig = signMessage(keyPath, approvalSigningText(*approval));
  if (!sig) return makeError("not approved: " + sig.error());
  // A key signs only for its own operator: the trusted key file of that name must hold it.
  const std::string operatorsDir = r.configDir + "/operators";
  const std::vector<TrustedKey> keys = trustedKeys(operatorsDir);
  const std::string own = trustedKeyOf(keys, approval->operatorName);
  if (own != sig->publicKeyHex) {
    const std::string owner = ownerOf(keys, sig->publicKeyHex);
    return makeError("not approved: the key at " + keyPath + " is " +
                     (owner.empty() ? std::string("no trusted operator's") : owner + "'s") + ", not " +
                     approval->operatorName + "'s" +
                     (own.empty() ? " (there is no " + operatorsDir + "/" + approval->operatorName + ".pub)"
                                  : std::string()) +
                     ": a key signs only for its own operator");
  }
  approval->signatureKey = sig->publicKeyHex;
  approval->signature = sig->valueHex;
  return approval;
}

Result<CheckedPlan> checkForExecution(const ExecutionRequest& r) {
  if (!r.plan || !r.approval || !r.scene || !r.ledger)
    return makeError("refused: the plan, its approval, the scene and the ledger are all needed to check it");
  const Approval& a = *r.approval;
  if (a.version < 2)
    return makeError("refused: approval " + a.id +
                     " does not bind the parsed plan, settings and arm (an older format); approve the plan again");
  if (auto st = checkSignature(r, a); !st) return Error{st.error()};
  const double now = r.nowEpochS >= 0 ? r.nowEpochS : static_cast<double>(std::time(nullptr));
  if (const std::string why = approvalExpired(a, now); !why.empty())
    return makeError("refused: " + why + "; approve the plan again");
  if (planContentHash(*r.plan) != a.sourceSha256 || static_cast<int>(r.plan->steps.size()) != a.steps)
    return makeError("refused: the plan changed after approval " + a.id + " was given (by " + a.operatorName + " at " +
                     a.approvedAt + "); approve the plan again");
  if (r.scene->sha256 != a.sceneSha256)
    return makeError("refused: " + (r.scene->path.empty() ? std::string("the scene") : r.scene->path) +
                     " is not the scene (frame) approval " + a.id + " was given for");
  if (r.scene->cloudSha256 != a.cloudSha256)
    return makeError("refused: the obstacle cloud " +
                     (r.scene->scene.cloudPath.empty() ? std::string("of the scene") : r.scene->scene.cloudPath) +
                     " is not the cloud approval " + a.id + " was given for (" +
                     (a.cloudSha256.empty() ? std::string("none") : a.cloudSha256.substr(0, 12)) + " approved, " +
                     (r.scene->cloudSha256.empty() ? std::string("none") : r.scene->cloudSha256.substr(0, 12)) + " now)");
  auto bound = bindSteps(*r.plan, r.scene->scene);
  if (!bound) return makeError("refused: " + bound.error());
  const nlohmann::json boundJson = toJson(*bound);
  if (boundJson != a.boundSteps)
    return makeError("refused: the plan reads differently now than when approval " + a.id + " was given (" +
                     firstStepDifference(a.boundSteps, boundJson) + ")");
  CheckedPlan out{boundPlan(*r.plan, *bound), a};
  if (planContentHash(out.plan) != a.planSha256)
    return makeError("refused: the bound plan's content hash is not the one approval " + a.id +
                     " carries (plan_sha256 edited or forged); approve the plan again");
  if (approvalSettingsSha256(plan::toJson(r.settings)) != a.settingsSha256)
    return makeError("refused: the verifier settings (--settings, --home) differ from those approval " + a.id +
                     " was given under");
  if (r.arm != a.arm)
    return makeError("refused: the arm '" + r.arm + "' is not the arm approval " + a.id + " was given for ('" + a.arm +
                     "')");
  const plan::Verification v = plan::verifyPlan(out.plan, r.scene->scene, "", r.settings);
  if (!v.clean())
    return makeError("refused: the verifier now reports " + std::to_string(v.findings.size()) + " finding(s), the first: " +
                     firstFinding(v));
  if (auto st = r.ledger->consume(a, r.robot); !st) return makeError("refused: " + st.error());
  return out;
}

}  // namespace gw::robot
