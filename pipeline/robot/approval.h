// Operator approvals and the authority that every path to the arm asks before sending anything.
// An approval binds the plan's content hash, the scene's frame and the operator, under an id; the
// authority holds the one approval that is in force and voids it on any change (an edit, a new
// frame, a moved marker, Stop). A transport that is refused sends nothing.
#pragma once

#include "core/result.h"
#include "plan/plan.h"
#include "plan/scene.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

namespace gw::robot {

// SHA-256 of what the robot would run: the steps' ids and action texts, in order (descriptions,
// issues and the scene description are commentary and do not count).
std::string planContentHash(const plan::Plan& plan);

struct Approval {
  std::string id;            // 32 hex digits, random
  std::string planSha256;    // planContentHash of the approved plan (version 2: of the bound plan)
  std::string sceneSha256;   // SHA-256 of the scene file's bytes: the frame it was planned on
  std::string cloudSha256;   // version 2: SHA-256 of the scene's obstacle cloud ("" when it has none)
  std::string scenePath;
  std::string operatorName;
  std::string approvedAt;    // UTC, ISO 8601
  int steps = 0;

  // Version 2 (`groundwork approve`): what the plan means, not only how it is written.
  int version = 1;
  std::string sourceSha256;    // planContentHash of the plan as written
  nlohmann::json boundSteps;   // toJson(bindSteps(...)): step ids, texts, canonical texts, targets
  std::string settingsSha256;  // SHA-256 of the verifier settings in force (approvalSettingsSha256)
  std::string arm;             // "panda", "none" or "urdf:SHA256:BASE:TIP"
  std::string expiresAt;       // UTC, ISO 8601; refused afterwards
  std::string signatureKey;    // Ed25519 public key (hex) when signed, else ""
  std::string signature;       // Ed25519 signature (hex) of approvalSigningText, else ""
};

constexpr int kDefaultApprovalValidityS = 600;

// Records an approval; refuses an empty operator name or a plan with unparsed steps. The caller
// has verified the plan (the verifier's verdict is not this function's business).
Result<Approval> makeApproval(const plan::Plan& plan, const std::string& sceneSha256,
                              const std::string& scenePath, const std::string& operatorName);

// What `approve` binds beyond the plan and the scene file.
struct ApprovalBinding {
  const plan::Scene* scene = nullptr;  // resolves named targets; required
  std::string settingsSha256;
  std::string arm;
  std::string cloudSha256;  // the scene's obstacle cloud, "" when it has none
  int validForS = kDefaultApprovalValidityS;
};

// A version-2 approval: the plan's steps bound (canonical texts, resolved targets, see
// bound_plan.h), the settings and the arm, an expiry. planSha256 is the hash of boundPlan(), the
// plan that is executed and sent.
Result<Approval> makeBoundApproval(const plan::Plan& plan, const std::string& sceneSha256,
                                   const std::string& scenePath, const std::string& operatorName,
                                   const ApprovalBinding& binding);

// SHA-256 of the verifier settings as JSON (plan::toJson), the hash an approval binds.
std::string approvalSettingsSha256(const nlohmann::json& settingsJson);

// The text an operator signs: the approval as JSON without its signature fields.
std::string approvalSigningText(const Approval& a);

nlohmann::json toJson(const Approval& a);
Result<Approval> approvalFromJson(const nlohmann::json& j, const std::string& what);
Result<Approval> loadApproval(const std::string& path);
Result<std::string> fileSha256(const std::string& path);

// "" when `plan` is the plan `approval` was given for; otherwise why not, in one line.
std::string approvalMismatch(const plan::Plan& plan, const Approval& approval);

// "" while `approval` is within its validity at `nowEpochS` (an approval without an expiry, from
// the workbench, is valid); otherwise why not.
std::string approvalExpired(const Approval& approval, double nowEpochS);

// Seconds since the epoch of an ISO 8601 UTC time "YYYY-MM-DDTHH:MM:SSZ"; nullopt if malformed.
std::optional<double> parseUtc(const std::string& iso);

// The approval in force, for the GUI and the transports. Thread-safe.
class ExecutionAuthority {
 public:
  // Puts `approval` in force (replacing any earlier one).
  void grant(const Approval& approval);
  // Voids the approval in force; `reason` is what refusals say afterwards ("the plan was edited").
  void revoke(const std::string& reason);
  // "" when `plan` may be sent under `approvalId` now; else why not. Every message to a robot
  // is checked with this first.
  std::string refusal(const plan::Plan& plan, const std::string& approvalId) const;
  std::optional<Approval> current() const;
  std::uint64_t generation() const;  // bumps on every grant and revoke

 private:
  mutable std::mutex mutex_;
  std::optional<Approval> current_;
  std::string revokedBecause_ = "nothing has been approved";
  std::uint64_t generation_ = 0;
};

}  // namespace gw::robot
