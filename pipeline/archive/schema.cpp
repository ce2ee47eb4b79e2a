#include "archive/schema.h"

#include "archive/archive.h"

#include <string>

namespace gw::archive {

namespace {

// Migration N takes a database from version N - 1 to N. Never edit one that has shipped: add a
// new one, so that every existing file upgrades the same way.
const char* const kMigrations[] = {
    // 1: sessions, iterations with their findings, operator decisions.
    R"sql(
CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL,
  task TEXT NOT NULL,
  scene_ref TEXT NOT NULL DEFAULT '',
  scene_json TEXT,
  settings_json TEXT NOT NULL DEFAULT '{}',
  outcome TEXT CHECK (outcome IN ('accepted', 'needs_operator', 'failed')),
  outcome_reason TEXT,
  final_plan_json TEXT
);
CREATE TABLE iterations (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  kind TEXT NOT NULL DEFAULT 'iteration' CHECK (kind IN ('iteration', 'fallback')),
  created_at TEXT NOT NULL,
  system_prompt TEXT NOT NULL DEFAULT '',
  prompt TEXT NOT NULL,
  image_ref TEXT NOT NULL DEFAULT '',
  image_sha256 TEXT NOT NULL DEFAULT '',
  backend TEXT NOT NULL DEFAULT '',
  model TEXT NOT NULL DEFAULT '',
  request_json TEXT,
  raw_reply TEXT NOT NULL DEFAULT '',
  plan_json TEXT,
  findings_json TEXT NOT NULL DEFAULT '[]',
  finding_count INTEGER NOT NULL DEFAULT 0,
  supervisor_json TEXT,
  latency_ms REAL NOT NULL DEFAULT 0,
  prompt_tokens INTEGER NOT NULL DEFAULT 0,
  completion_tokens INTEGER NOT NULL DEFAULT 0,
  error TEXT NOT NULL DEFAULT '',
  UNIQUE (session_id, idx)
);
CREATE TABLE findings (
  id INTEGER PRIMARY KEY,
  iteration_id INTEGER NOT NULL REFERENCES iterations(id) ON DELETE CASCADE,
  type TEXT NOT NULL CHECK (type IN ('parameter', 'logic', 'constraint')),
  kind TEXT NOT NULL,
  step_id TEXT,
  message TEXT NOT NULL,
  suggestion TEXT NOT NULL DEFAULT '',
  confidence REAL NOT NULL DEFAULT 1,
  source TEXT NOT NULL DEFAULT 'verifier'
);
CREATE INDEX findings_by_iteration ON findings(iteration_id);
CREATE INDEX findings_by_kind ON findings(kind);
CREATE TABLE operator_decisions (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  iteration_idx INTEGER,
  created_at TEXT NOT NULL,
  decision TEXT NOT NULL CHECK (decision IN ('approve', 'edit', 'reject')),
  before_json TEXT,
  after_json TEXT,
  note TEXT NOT NULL DEFAULT ''
);
)sql",
    // 2: the feedback cache of corrections that fixed a plan.
    R"sql(
CREATE TABLE feedback_cache (
  id INTEGER PRIMARY KEY,
  task_key TEXT NOT NULL,
  scene_signature TEXT NOT NULL,
  finding_kind TEXT NOT NULL,
  correction_text TEXT NOT NULL,
  correction_json TEXT NOT NULL DEFAULT '{}',
  session_id INTEGER REFERENCES sessions(id) ON DELETE SET NULL,
  created_at TEXT NOT NULL,
  last_used_at TEXT NOT NULL,
  uses INTEGER NOT NULL DEFAULT 1
);
CREATE UNIQUE INDEX feedback_cache_entry
  ON feedback_cache(task_key, scene_signature, finding_kind, correction_text);
)sql",
    // 3: approvals that have been executed; an approval runs once.
    R"sql(
CREATE TABLE consumed_approvals (
  approval_id TEXT PRIMARY KEY,
  plan_sha256 TEXT NOT NULL,
  operator TEXT NOT NULL DEFAULT '',
  robot TEXT NOT NULL DEFAULT '',
  consumed_at TEXT NOT NULL
);
)sql",
    // 4: a session knows the process that runs it (host, pid, that process's start time), so that
    // one whose process died before it finished is marked 'interrupted' when the archive is next
    // opened. The outcome's CHECK gains 'interrupted': SQLite changes a CHECK only by rebuilding
    // the table (foreign keys are off while migrations run, so nothing cascades).
    R"sql(
CREATE TABLE sessions_v4 (
  id INTEGER PRIMARY KEY,
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL,
  task TEXT NOT NULL,
  scene_ref TEXT NOT NULL DEFAULT '',
  scene_json TEXT,
  settings_json TEXT NOT NULL DEFAULT '{}',
  outcome TEXT CHECK (outcome IN ('accepted', 'needs_operator', 'failed', 'interrupted')),
  outcome_reason TEXT,
  final_plan_json TEXT,
  owner_host TEXT NOT NULL DEFAULT '',
  owner_pid INTEGER NOT NULL DEFAULT 0,
  owner_start TEXT NOT NULL DEFAULT ''
);
INSERT INTO sessions_v4(id, created_at, updated_at, task, scene_ref, scene_json, settings_json, outcome,
                        outcome_reason, final_plan_json)
  SELECT id, created_at, updated_at, task, scene_ref, scene_json, settings_json, outcome, outcome_reason,
         final_plan_json FROM sessions;
DROP TABLE sessions;
ALTER TABLE sessions_v4 RENAME TO sessions;
CREATE INDEX sessions_running ON sessions(outcome) WHERE outcome IS NULL;
)sql",
};

constexpr int kMigrationCount = static_cast<int>(sizeof kMigrations / sizeof kMigrations[0]);
static_assert(kMigrationCount == kSchemaVersion, "one migration per schema version");

}  // namespace

Result<int> userVersion(Database& db) {
  auto st = db.prepare("PRAGMA user_version");
  if (!st) return Error{st.error()};
  auto row = st->step();
  if (!row) return Error{row.error()};
  return *row ? static_cast<int>(st->integer(0)) : 0;
}

// The version check and every migration run in one immediate transaction: a second process
// opening the same new file waits for the first one's commit, then reads the version it wrote
// and has nothing left to do.
Status migrateTo(Database& db, int version) {
  if (version > kMigrationCount) version = kMigrationCount;
  // A migration that rebuilds a table must not cascade deletes into the tables that refer to it;
  // SQLite lets foreign keys be switched only outside a transaction. They are checked before the
  // commit and switched back on however this returns.
  if (auto st = db.exec("PRAGMA foreign_keys=OFF"); !st) return st;
  struct ForeignKeysBackOn {
    Database& db;
    ~ForeignKeysBackOn() { (void)db.exec("PRAGMA foreign_keys=ON"); }
  } backOn{db};
  auto tx = Transaction::begin(db);
  if (!tx) return makeError(db.path() + ": cannot lock the archive to check its schema: " + tx.error());
  auto current = userVersion(db);
  if (!current) return Error{current.error()};
  if (*current > kMigrationCount)
    return makeError(db.path() + ": the archive has schema version " + std::to_string(*current) +
                     ", newer than this build knows (" + std::to_string(kMigrationCount) +
                     "); use a newer Groundwork");
  if (*current >= version) return (*tx)->commit();
  for (int v = *current + 1; v <= version; ++v)
    if (auto st = db.exec(kMigrations[v - 1]); !st)
      return makeError("migrating to schema version " + std::to_string(v) + ": " + st.error());
  if (auto st = db.exec("PRAGMA user_version = " + std::to_string(version)); !st) return st;
  auto dangling = db.prepare("PRAGMA foreign_key_check");
  if (!dangling) return Error{dangling.error()};
  auto row = dangling->step();
  if (!row) return Error{row.error()};
  if (*row) return makeError(db.path() + ": migrating to schema version " + std::to_string(version) +
                             " left rows of '" + dangling->text(0) + "' without their parent");
  return (*tx)->commit();
}

}  // namespace gw::archive
