#include "robot/approval_ledger.h"

#include "archive/sqlite.h"
#include "core/files.h"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

namespace gw::robot {
namespace {

std::string nowUtc() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

}  // namespace

std::string defaultLedgerPath() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/groundwork/approvals.sqlite";
  const char* home = std::getenv("HOME");
  return std::string(home && *home ? home : ".") + "/.local/share/groundwork/approvals.sqlite";
}

ApprovalLedger::ApprovalLedger(std::unique_ptr<archive::Database> db, std::string path)
    : db_(std::move(db)), path_(std::move(path)) {}
ApprovalLedger::~ApprovalLedger() = default;

Result<std::unique_ptr<ApprovalLedger>> ApprovalLedger::open(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty())
    if (auto st = ensureDirectory(folder.string()); !st)
      return makeError("the ledger of used approvals: " + st.error());
  auto db = archive::Database::open(path);
  if (!db) return makeError("the ledger of used approvals: " + db.error());
  ::chmod(path.c_str(), 0600);  // only this user's Groundwork writes it
  if (auto st = (*db)->exec(
          "CREATE TABLE IF NOT EXISTS used_approvals ("
          " approval_id TEXT PRIMARY KEY NOT NULL,"
          " plan_sha256 TEXT NOT NULL,"
          " operator TEXT NOT NULL,"
          " robot TEXT NOT NULL,"
          " used_at TEXT NOT NULL)");
      !st)
    return makeError("the ledger of used approvals: " + st.error());
  return std::unique_ptr<ApprovalLedger>(new ApprovalLedger(std::move(db).value(), path));
}

Status ApprovalLedger::consume(const Approval& approval, const std::string& robot) {
  if (approval.id.empty()) return makeError("an approval without an id cannot be recorded as used");
  auto tx = archive::Transaction::begin(*db_);
  if (!tx) return Error{tx.error()};
  {
    auto seen = db_->prepare("SELECT used_at, robot FROM used_approvals WHERE approval_id = ?");
    if (!seen) return Error{seen.error()};
    seen->bind(1, approval.id);
    auto row = seen->step();
    if (!row) return Error{row.error()};
    if (*row)
      return makeError("approval " + approval.id + " was already used at " + seen->text(0) + " (" + seen->text(1) +
                       ", ledger " + path_ + "); an approval runs once, approve the plan again");
  }
  auto st = db_->prepare(
      "INSERT INTO used_approvals (approval_id, plan_sha256, operator, robot, used_at) VALUES (?, ?, ?, ?, ?)");
  if (!st) return Error{st.error()};
  st->bind(1, approval.id).bind(2, approval.planSha256).bind(3, approval.operatorName).bind(4, robot).bind(5, nowUtc());
  if (auto done = st->run(); !done) return done;
  return (*tx)->commit();
}

Result<bool> ApprovalLedger::used(const std::string& approvalId) {
  auto st = db_->prepare("SELECT 1 FROM used_approvals WHERE approval_id = ?");
  if (!st) return Error{st.error()};
  st->bind(1, approvalId);
  auto row = st->step();
  if (!row) return Error{row.error()};
  return *row;
}

}  // namespace gw::robot
