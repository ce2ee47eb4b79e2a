#include "archive/sqlite.h"
#include "core/encoding.h"

#include <chrono>
#include <thread>

#include <sqlite3.h>

#include <limits>

namespace gw::archive {

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(other.stmt_), bindError_(other.bindError_) {
  other.stmt_ = nullptr;
}

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

Statement& Statement::bind(int index, const std::string& text) {
  if (text.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    bindError_ = SQLITE_TOOBIG;
    return *this;
  }
  const int rc = sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                                   SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) bindError_ = rc;
  return *this;
}

Statement& Statement::bind(int index, std::int64_t value) {
  if (const int rc = sqlite3_bind_int64(stmt_, index, value); rc != SQLITE_OK) bindError_ = rc;
  return *this;
}

Statement& Statement::bind(int index, double value) {
  if (const int rc = sqlite3_bind_double(stmt_, index, value); rc != SQLITE_OK) bindError_ = rc;
  return *this;
}

Statement& Statement::bindNull(int index) {
  if (const int rc = sqlite3_bind_null(stmt_, index); rc != SQLITE_OK) bindError_ = rc;
  return *this;
}

Statement& Statement::bindOptional(int index, const std::optional<std::string>& text) {
  return text ? bind(index, *text) : bindNull(index);
}

Result<bool> Statement::step() {
  if (bindError_ != SQLITE_OK)
    return makeError(db_->path() + ": cannot bind a value: " + sqlite3_errstr(bindError_));
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return makeError(db_->errorText("statement failed"));
}

Status Statement::run() {
  for (;;) {
    auto more = step();
    if (!more) return Error{more.error()};
    if (!*more) return {};
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bindError_ = SQLITE_OK;
}

std::string Statement::text(int column) const {
  const auto* p = sqlite3_column_text(stmt_, column);
  if (!p) return {};
  return std::string(reinterpret_cast<const char*>(p),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::int64_t Statement::integer(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::real(int column) const { return sqlite3_column_double(stmt_, column); }
bool Statement::isNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

Result<std::unique_ptr<Database>> Database::open(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw,
                                 SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                                 nullptr);
  if (rc != SQLITE_OK) {
    std::string message = raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc);
    sqlite3_close(raw);
    return makeError(path + ": cannot open the database: " + message);
  }
  std::unique_ptr<Database> db(new Database(raw, path));
  sqlite3_busy_timeout(raw, 5000);
  sqlite3_extended_result_codes(raw, 1);
  // Switching a new file to WAL needs a lock the busy handler does not wait for: when another
  // connection opens the same new archive at that moment, SQLite answers "locked" at once, so the
  // switch is retried for up to 5 s.
  auto switchToWal = [&]() -> Result<std::string> {
    auto mode = db->prepare("PRAGMA journal_mode=WAL");
    if (!mode) return Error{mode.error()};
    auto row = mode->step();
    if (!row) return Error{row.error()};
    return *row ? mode->text(0) : std::string();
  };
  auto journal = switchToWal();
  for (int attempt = 0; !journal && attempt < 100 &&
                        (journal.error().find("locked") != std::string::npos || journal.error().find("busy") != std::string::npos);
       ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    journal = switchToWal();
  }
  if (!journal) return Error{journal.error()};
  if (*journal != "wal")
    return makeError(path + ": the database refuses write-ahead logging (journal mode '" + *journal + "')");
  if (auto st = db->exec("PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;"); !st)
    return Error{st.error()};
  return db;
}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

Result<Statement> Database::prepare(const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    sqlite3_finalize(stmt);
    return makeError(errorText("cannot prepare '" + truncateUtf8(sql, 60) + "'"));
  }
  return Statement(*this, stmt);
}

Status Database::exec(const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    return makeError(path_ + ": " + text);
  }
  return {};
}

std::int64_t Database::lastInsertId() const { return sqlite3_last_insert_rowid(db_); }

std::string Database::errorText(const std::string& what) const {
  return path_ + ": " + what + ": " + sqlite3_errmsg(db_);
}

Result<std::unique_ptr<Transaction>> Transaction::begin(Database& db) {
  if (auto st = db.exec("BEGIN IMMEDIATE"); !st) return Error{st.error()};
  return std::unique_ptr<Transaction>(new Transaction(db));
}

Transaction::~Transaction() {
  if (!done_) (void)db_.exec("ROLLBACK");
}

Status Transaction::commit() {
  auto st = db_.exec("COMMIT");
  if (st) done_ = true;
  return st;
}

}  // namespace gw::archive
