// A thin RAII layer over the SQLite C API: a connection, prepared statements with typed binds and
// columns, and a transaction guard that rolls back unless committed. Errors name the file.
#pragma once

#include "core/result.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace gw::archive {

class Database;

class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  ~Statement();

  Statement& bind(int index, const std::string& text);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bindNull(int index);
  Statement& bindOptional(int index, const std::optional<std::string>& text);

  // Runs one step: true when a row is available, false when done; errors name the database.
  Result<bool> step();
  Status run();  // steps to the end, for statements that return no rows
  void reset();

  std::string text(int column) const;  // "" for NULL
  std::int64_t integer(int column) const;
  double real(int column) const;
  bool isNull(int column) const;

 private:
  friend class Database;
  Statement(Database& db, sqlite3_stmt* stmt) : db_(&db), stmt_(stmt) {}
  Database* db_;
  sqlite3_stmt* stmt_;
  int bindError_ = 0;
};

class Database {
 public:
  // Opens (creating when missing) a database file in WAL mode with synchronous=FULL, foreign
  // keys on and a busy timeout, so that a crash loses at most the transaction in flight.
  static Result<std::unique_ptr<Database>> open(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  Result<Statement> prepare(const std::string& sql);
  Status exec(const std::string& sql);  // one or more statements without parameters
  std::int64_t lastInsertId() const;
  const std::string& path() const { return path_; }
  std::string errorText(const std::string& what) const;  // "<path>: <what>: <sqlite message>"

 private:
  Database(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  sqlite3* db_;
  std::string path_;
};

// BEGIN IMMEDIATE on construction; ROLLBACK on destruction unless commit() succeeded.
class Transaction {
 public:
  static Result<std::unique_ptr<Transaction>> begin(Database& db);
  ~Transaction();
  Status commit();

 private:
  explicit Transaction(Database& db) : db_(db) {}
  Database& db_;
  bool done_ = false;
};

}  // namespace gw::archive
