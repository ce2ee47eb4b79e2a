#include "robot/approval.h"

#include "core/json_limits.h"
#include "core/sha256.h"
#include "core/files.h"
#include "robot/bound_plan.h"

#include <chrono>
#include <ctime>
#include <random>

namespace gw::robot {

using nlohmann::json;

std::string planContentHash(const plan::Plan& plan) {
  nlohmann::json steps = nlohmann::json::array();
  std::string raw;
  for (const auto& s : plan.steps) {
    steps.push_back({s.id, s.actionText});
    raw += std::to_string(s.id.size()) + ":" + s.id + std::to_string(s.actionText.size()) + ":" + s.actionText;
  }
  // A step id cut inside a UTF-8 character cannot be dumped strictly; its bytes are hashed too so
  // that two different cuts never share a hash.
  const std::string text = steps.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return sha256Hex(text == steps.dump(-1, ' ', false, nlohmann::json::error_handler_t::ignore) ? text
                                                                                                : text + raw);
}

namespace {

std::string randomId() {
  std::random_device rd;
  std::mt19937_64 rng((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
                      static_cast<std::uint64_t>(
                          std::chrono::steady_clock::now().time_since_epoch().count()));
  static const char* hex = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 2; ++i) {
    std::uint64_t v = rng();
    for (int k = 0; k < 16; ++k, v >>= 4) id.push_back(hex[v & 15]);
  }
  return id;
}

std::string utcAt(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string utcNow() { return utcAt(std::time(nullptr)); }

bool isHex(const std::string& s, std::size_t n) {
  if (s.size() != n) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

}  // namespace

Result<Approval> makeApproval(const plan::Plan& plan, const std::string& sceneSha256,
                              const std::string& scenePath, const std::string& operatorName) {
  if (operatorName.find_first_not_of(" \t") == std::string::npos)
    return makeError("an approval needs the operator's name");
  if (plan.steps.empty()) return makeError("the plan has no steps to approve");
  for (const auto& s : plan.steps)
    if (!s.parse.ok())
      return makeError("step " + s.id + " is not an action of the plan language: " +
                       s.parse.error->message);
  Approval a;
  a.id = randomId();
  a.planSha256 = planContentHash(plan);
  a.sceneSha256 = sceneSha256;
  a.scenePath = scenePath;
  a.operatorName = operatorName;
  a.approvedAt = utcNow();
  a.steps = static_cast<int>(plan.steps.size());
  return a;
}

Result<Approval> makeBoundApproval(const plan::Plan& plan, const std::string& sceneSha256,
                                   const std::string& scenePath, const std::string& operatorName,
                                   const ApprovalBinding& binding) {
  if (!binding.scene) return makeError("an approval needs the scene to resolve the plan's targets");
  if (binding.validForS <= 0 || binding.validForS > 7 * 24 * 3600)
    return makeError("an approval is valid for 1 s to 7 days, not " + std::to_string(binding.validForS) + " s");
  auto base = makeApproval(plan, sceneSha256, scenePath, operatorName);
  if (!base) return base;
  auto bound = bindSteps(plan, *binding.scene);
  if (!bound) return Error{bound.error()};
  Approval a = *base;
  a.version = 2;
  a.sourceSha256 = a.planSha256;
  a.planSha256 = planContentHash(boundPlan(plan, *bound));
  a.boundSteps = toJson(*bound);
  a.settingsSha256 = binding.settingsSha256;
  a.arm = binding.arm;
  a.cloudSha256 = binding.cloudSha256;
  const auto approved = parseUtc(a.approvedAt);
  a.expiresAt = utcAt(static_cast<std::time_t>(approved.value_or(0)) + binding.validForS);
  return a;
}

std::string approvalSettingsSha256(const nlohmann::json& settingsJson) {
  return sha256Hex(settingsJson.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

namespace {

nlohmann::json unsignedJson(const Approval& a) {
  nlohmann::json j = {{"approval_id", a.id},     {"plan_sha256", a.planSha256},
                      {"scene_sha256", a.sceneSha256}, {"scene", a.scenePath},
                      {"operator", a.operatorName},    {"approved_at", a.approvedAt},
                      {"steps", a.steps}};
  if (a.version >= 2) {
    j["format"] = "groundwork-approval";
    j["version"] = a.version;
    j["source_sha256"] = a.sourceSha256;
    j["bound_steps"] = a.boundSteps;
    j["settings_sha256"] = a.settingsSha256;
    j["arm"] = a.arm;
    j["expires_at"] = a.expiresAt;
    j["cloud_sha256"] = a.cloudSha256;
  }
  return j;
}

}  // namespace

std::string approvalSigningText(const Approval& a) {
  return "groundwork-approval-signature-v1\n" +
         unsignedJson(a).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json toJson(const Approval& a) {
  nlohmann::json j = unsignedJson(a);
  if (!a.signature.empty())
    j["signature"] = {{"algorithm", "ed25519"}, {"public_key", a.signatureKey}, {"value", a.signature}};
  return j;
}

std::optional<double> parseUtc(const std::string& iso) {
  std::tm tm{};
  if (iso.size() != 20 || iso[4] != '-' || iso[7] != '-' || iso[10] != 'T' || iso[13] != ':' ||
      iso[16] != ':' || iso[19] != 'Z')
    return std::nullopt;
  const char* end = strptime(iso.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  if (!end || *end) return std::nullopt;
  return static_cast<double>(timegm(&tm));
}

std::string approvalExpired(const Approval& approval, double nowEpochS) {
  if (approval.version < 2) return {};
  const auto expires = parseUtc(approval.expiresAt);
  const auto approved = parseUtc(approval.approvedAt);
  if (!expires || !approved) return "approval " + approval.id + " has no readable time of approval or expiry";
  if (nowEpochS > *expires)
    return "approval " + approval.id + " expired at " + approval.expiresAt + " (given at " + approval.approvedAt + ")";
  if (*approved > nowEpochS + 300)
    return "approval " + approval.id + " is dated " + approval.approvedAt + ", in the future; check the clocks";
  return {};
}

Result<Approval> approvalFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) return makeError(what + ": an approval must be a JSON object");
  auto text = [&](const char* key, std::string& out) -> Status {
    if (!j.contains(key) || !j[key].is_string())
      return makeError(what + ": \"" + key + "\" is missing or not a string");
    out = j[key].get<std::string>();
    return {};
  };
  Approval a;
  for (auto [key, out] : {std::pair<const char*, std::string*>{"approval_id", &a.id},
                          {"plan_sha256", &a.planSha256},
                          {"scene_sha256", &a.sceneSha256},
                          {"scene", &a.scenePath},
                          {"operator", &a.operatorName},
                          {"approved_at", &a.approvedAt}})
    if (auto s = text(key, *out); !s) return Error{s.error()};
  if (!isHex(a.id, 32)) return makeError(what + ": \"approval_id\" is not 32 hex digits");
  if (!isHex(a.planSha256, 64)) return makeError(what + ": \"plan_sha256\" is not a SHA-256");
  if (!j.contains("steps") || !j["steps"].is_number_integer())
    return makeError(what + ": \"steps\" is missing or not an integer");
  a.steps = j["steps"].get<int>();
  if (!j.contains("version")) return a;
  if (!j["version"].is_number_integer() || j["version"].get<long long>() != 2)
    return makeError(what + ": \"version\" is not 2, the approval format this build reads");
  a.version = 2;
  for (auto [key, out] : {std::pair<const char*, std::string*>{"source_sha256", &a.sourceSha256},
                          {"settings_sha256", &a.settingsSha256},
                          {"arm", &a.arm},
                          {"expires_at", &a.expiresAt}})
    if (auto s = text(key, *out); !s) return Error{s.error()};
  if (!isHex(a.sourceSha256, 64)) return makeError(what + ": \"source_sha256\" is not a SHA-256");
  // The obstacle cloud is bound too: an approval written before it was has no "cloud_sha256".
  if (!j.contains("cloud_sha256") || !j["cloud_sha256"].is_string())
    return makeError(what + ": \"cloud_sha256\" is missing or not a string (an approval from an older build: "
                     "approve the plan again)");
  a.cloudSha256 = j["cloud_sha256"].get<std::string>();
  if (!a.cloudSha256.empty() && !isHex(a.cloudSha256, 64))
    return makeError(what + ": \"cloud_sha256\" is not a SHA-256");
  if (!j.contains("bound_steps") || !j["bound_steps"].is_array())
    return makeError(what + ": \"bound_steps\" is missing or not a list");
  a.boundSteps = j["bound_steps"];
  if (j.contains("signature")) {
    const auto& sig = j["signature"];
    if (!sig.is_object() || !sig.contains("public_key") || !sig["public_key"].is_string() ||
        !sig.contains("value") || !sig["value"].is_string() || sig.value("algorithm", json()) != "ed25519")
      return makeError(what + ": \"signature\" is not {algorithm: ed25519, public_key, value}");
    a.signatureKey = sig["public_key"].get<std::string>();
    a.signature = sig["value"].get<std::string>();
  }
  return a;
}

Result<Approval> loadApproval(const std::string& path) {
  auto bytes = readFile(path, 1 << 20);
  if (!bytes) return Error{bytes.error()};
  auto j = parseJsonBounded(*bytes, path);
  if (!j) return Error{j.error()};
  return approvalFromJson(*j, path);
}

Result<std::string> fileSha256(const std::string& path) {
  auto bytes = readFile(path, 256u << 20);
  if (!bytes) return Error{bytes.error()};
  return sha256Hex(*bytes);
}

std::string approvalMismatch(const plan::Plan& plan, const Approval& approval) {
  if (static_cast<int>(plan.steps.size()) != approval.steps ||
      planContentHash(plan) != approval.planSha256)
    return "the plan changed after approval " + approval.id + " was given (by " +
           approval.operatorName + " at " + approval.approvedAt + ")";
  return {};
}

void ExecutionAuthority::grant(const Approval& approval) {
  std::lock_guard<std::mutex> lock(mutex_);
  current_ = approval;
  ++generation_;
}

void ExecutionAuthority::revoke(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (current_) revokedBecause_ = "approval " + current_->id + " is stale: " + reason;
  current_.reset();
  ++generation_;
}

std::string ExecutionAuthority::refusal(const plan::Plan& plan,
                                        const std::string& approvalId) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!current_) return revokedBecause_;
  if (approvalId != current_->id)
    return "approval " + approvalId + " is not the one in force (" + current_->id + ")";
  return approvalMismatch(plan, *current_);
}

std::optional<Approval> ExecutionAuthority::current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return current_;
}

std::uint64_t ExecutionAuthority::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

}  // namespace gw::robot
