// The ledger of used approvals: one SQLite file per user ($XDG_DATA_HOME/groundwork/
// approvals.sqlite, else ~/.local/share/groundwork/approvals.sqlite), whichever session archive a
// command names. An approval id is recorded once (the table's primary key, inside an IMMEDIATE
// transaction), so two executes of one approval, in parallel or years apart, run it once. A robot
// behind rosbridge gets the approval id and the plan hash and must keep a ledger of its own: this
// one protects only what this user's Groundwork sends.
#pragma once

#include "core/result.h"
#include "robot/approval.h"

#include <memory>
#include <string>

namespace gw::archive {
class Database;
}

namespace gw::robot {

// $XDG_DATA_HOME/groundwork/approvals.sqlite, else ~/.local/share/groundwork/approvals.sqlite.
std::string defaultLedgerPath();

class ApprovalLedger {
 public:
  // Creates the file (mode 0600) and its folder when missing.
  static Result<std::unique_ptr<ApprovalLedger>> open(const std::string& path);
  ~ApprovalLedger();

  const std::string& path() const { return path_; }
  // Records that `approval` is being executed on `robot`. Fails, naming when and where it ran,
  // when the id was recorded before: an approval runs once.
  Status consume(const Approval& approval, const std::string& robot);
  Result<bool> used(const std::string& approvalId);

 private:
  ApprovalLedger(std::unique_ptr<archive::Database> db, std::string path);
  std::unique_ptr<archive::Database> db_;
  std::string path_;
};

}  // namespace gw::robot
