// The one approval unit: every rule between an operator's approval and the arm, for the command
// line (`approve`, `execute`) and the workbench's Send alike. approvePlan binds a plan once (the
// plan as written, as parsed with its targets resolved, the scene file and its obstacle cloud,
// the verifier settings, the arm, the operator, an expiry) after the verifier passes both the
// plan and the bound plan, and signs it with the operator's key when there is one.
// checkForExecution checks an approval against what is about to run and, as its very last step,
// records it as used in the per-user ledger: nothing runs that has not passed every rule, and
// nothing that passed runs twice. Each refusal says which rule refused it.
#pragma once

#include "core/result.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"
#include "robot/approval.h"
#include "robot/approval_ledger.h"

#include <string>

namespace gw::robot {

// The scene an approval binds, read once: the bytes that are hashed are the bytes that are parsed.
struct BoundScene {
  plan::Scene scene;
  std::string path;         // the scene.json as named; "" for a scene held in memory
  std::string sha256;       // of the scene JSON's bytes
  std::string cloudSha256;  // of the obstacle cloud's content; "" when the scene has none
};

// Reads `path` once (a bounded JSON parse of the bytes that were hashed), then its obstacle cloud,
// hashed before and after it is loaded: a cloud that changes while it is read is refused.
Result<BoundScene> readBoundScene(const std::string& path);
// A scene the caller holds in memory (the workbench): its JSON text as hashed, and the hash of
// the cloud the caller computed from the points the verifier uses.
BoundScene boundSceneInMemory(plan::Scene scene, const std::string& sceneJsonText, std::string cloudSha256);

enum class Signing {
  IfKeyExists,  // sign when CONFIG/operator/ed25519.pem exists (the default)
  Required,     // refuse without a key
  Never,
};

struct ApprovalRequest {
  const plan::Plan* plan = nullptr;  // as written
  const BoundScene* scene = nullptr;
  std::string task;  // when not empty, its goal must be reached
  plan::VerifierSettings settings;
  std::string arm;   // "panda", "none" or "urdf:SHA256:BASE:TIP"
  std::string operatorName;
  int validForS = kDefaultApprovalValidityS;
  std::string configDir;  // the operator's key and the trusted keys (operator_keys.h)
  Signing signing = Signing::IfKeyExists;
};

// A version-2 approval of `plan`, or why not: a verifier finding in the plan or in the bound plan,
// a step that does not bind, no operator name, a validity outside 1 s..7 days, a key that is not
// this operator's (CONFIG/operators/NAME.pub must hold the signing key's public half).
Result<Approval> approvePlan(const ApprovalRequest& request);

struct ExecutionRequest {
  const plan::Plan* plan = nullptr;  // as written, as it was approved
  const Approval* approval = nullptr;
  const BoundScene* scene = nullptr;
  plan::VerifierSettings settings;
  std::string arm;
  // The trusted operators' public keys (*.pub, named after their operator). Once one exists an
  // approval must be signed by its own operator's key, unless allowUnsigned.
  std::string operatorsDir;
  bool allowUnsigned = false;
  bool requireSignature = false;  // a signature even when no key is trusted yet
  ApprovalLedger* ledger = nullptr;  // required: where the approval is recorded as used
  std::string robot;                 // what runs it, for the ledger ("sim", "rosbridge", ...)
  double nowEpochS = -1;             // -1: the clock
};

// What may be sent: the bound plan (canonical texts, coordinates for names) and its approval.
struct CheckedPlan {
  plan::Plan plan;
  Approval approval;
};

// Checks, in this order, and refuses with the first that fails: the approval's format, its
// signature (valid, by the operator's own trusted key; required once keys exist), its expiry,
// the plan as written (content hash and step count), the scene file, the obstacle cloud, the plan
// as parsed now (bound steps), the bound plan's hash, the verifier settings, the arm, the
// verifier on the bound plan, and last the ledger (used once).
Result<CheckedPlan> checkForExecution(const ExecutionRequest& request);

}  // namespace gw::robot
