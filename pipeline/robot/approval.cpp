#include "robot/approval.h"

#include "core/sha256.h"
#include "core/files.h"

#include <chrono>
#include <ctime>
#include <random>

namespace gw::robot {

std::string planContentHash(const plan::Plan& plan) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : plan.steps) steps.push_back({s.id, s.actionText});
  return sha256Hex(steps.dump());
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

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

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

nlohmann::json toJson(const Approval& a) {
  return {{"approval_id", a.id},     {"plan_sha256", a.planSha256},
          {"scene_sha256", a.sceneSha256}, {"scene", a.scenePath},
          {"operator", a.operatorName},    {"approved_at", a.approvedAt},
          {"steps", a.steps}};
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
  return a;
}

Result<Approval> loadApproval(const std::string& path) {
  auto bytes = readFile(path, 1 << 20);
  if (!bytes) return Error{bytes.error()};
  const auto j = nlohmann::json::parse(*bytes, nullptr, false);
  if (j.is_discarded()) return makeError(path + ": not valid JSON");
  return approvalFromJson(j, path);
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
