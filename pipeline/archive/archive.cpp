#include "archive/archive.h"

#include "archive/schema.h"
#include "archive/sqlite.h"
#include "core/files.h"
#include "core/json_limits.h"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <unistd.h>

namespace gw::archive {

namespace {

constexpr std::size_t kMaxRowBytes = 64ull * 1024 * 1024;

std::string nowUtc() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

// A JSON column as stored; a row edited by hand into something that is not JSON (or is nested
// deeper than any row Groundwork writes) reads as its text.
nlohmann::json parseColumn(const Statement& st, int column) {
  if (st.isNull(column)) return nullptr;
  auto j = parseJsonBounded(st.text(column), "an archive column");
  return j ? std::move(j).value() : nlohmann::json(st.text(column));
}

std::string findingText(const nlohmann::json& f, const char* key) {
  return f.contains(key) && f[key].is_string() ? f[key].get<std::string>() : std::string();
}

Status insertFindings(Database& db, std::int64_t iteration, const nlohmann::json& findings) {
  auto st = db.prepare(
      "INSERT INTO findings(iteration_id, type, kind, step_id, message, suggestion, confidence,"
      " source) VALUES(?, ?, ?, ?, ?, ?, ?, ?)");
  if (!st) return Error{st.error()};
  for (const auto& f : findings) {
    if (!f.is_object()) return makeError(db.path() + ": a finding must be a JSON object");
    st->reset();
    st->bind(1, iteration).bind(2, findingText(f, "type")).bind(3, findingText(f, "kind"));
    if (f.contains("step_id") && f["step_id"].is_string()) st->bind(4, f["step_id"].get<std::string>());
    else st->bindNull(4);
    st->bind(5, findingText(f, "message")).bind(6, findingText(f, "suggestion"));
    st->bind(7, f.contains("confidence") && f["confidence"].is_number() ? f["confidence"].get<double>()
                                                                          : 1.0);
    const std::string source = findingText(f, "source");
    st->bind(8, source.empty() ? std::string("verifier") : source);
    if (auto r = st->run(); !r) return r;
  }
  return {};
}

}  // namespace

namespace {

// The process that runs a session, as the sessions table keeps it: this host's name, a pid and
// that process's start time (field 22 of /proc/<pid>/stat, clock ticks since boot), so that a pid
// the system reused for another process is not mistaken for the session's own.
struct ProcessId {
  std::string host, start;
  std::int64_t pid = 0;
};

std::string hostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return {};
  return name;
}

// "" when there is no such process.
std::string processStart(std::int64_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return {};
  const auto close = stat.rfind(')');  // the command name may hold spaces and parentheses
  if (close == std::string::npos) return {};
  std::istringstream fields(stat.substr(close + 1));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i)
    if (i == 22) return field;
  return {};
}

ProcessId thisProcess() {
  ProcessId p;
  p.host = hostName();
  p.pid = ::getpid();
  p.start = processStart(p.pid);
  return p;
}

// Sessions without an outcome whose process, on this host, is gone: outcome "interrupted". A
// session of another host, or of an older build that did not record its process, is left alone.
Status markInterruptedSessions(Database& db) {
  auto st = db.prepare("SELECT id, owner_pid, owner_start FROM sessions WHERE outcome IS NULL AND owner_pid > 0"
                       " AND owner_host = ?");
  if (!st) return Error{st.error()};
  st->bind(1, hostName());
  std::vector<std::int64_t> dead;
  for (;;) {
    auto row = st->step();
    if (!row) return Error{row.error()};
    if (!*row) break;
    const std::int64_t pid = st->integer(1);
    const std::string start = processStart(pid);
    if (start.empty() || start != st->text(2)) dead.push_back(st->integer(0));
  }
  for (std::int64_t id : dead) {
    auto mark = db.prepare(
        "UPDATE sessions SET outcome = 'interrupted', outcome_reason = ?, updated_at = ?"
        " WHERE id = ? AND outcome IS NULL");
    if (!mark) return Error{mark.error()};
    mark->bind(1, std::string("the process running the session ended before it finished (killed or crashed)"))
        .bind(2, nowUtc())
        .bind(3, id);
    if (auto r = mark->run(); !r) return r;
  }
  return {};
}

}  // namespace

Archive::Archive(std::unique_ptr<Database> db) : db_(std::move(db)) {}
Archive::~Archive() = default;

const std::string& Archive::path() const { return db_->path(); }
Database& Archive::database() { return *db_; }

Result<std::unique_ptr<Archive>> Archive::open(const std::string& path) {
  if (path.empty()) return makeError("no archive file given");
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty())
    if (auto st = ensureDirectory(parent.string()); !st) return Error{st.error()};
  auto db = Database::open(path);
  if (!db) return Error{db.error()};
  if (auto st = migrateTo(**db, kSchemaVersion); !st) return Error{st.error()};
  if (auto st = markInterruptedSessions(**db); !st)
    return makeError(path + ": cannot mark the sessions of ended processes as interrupted: " + st.error());
  return std::unique_ptr<Archive>(new Archive(std::move(db).value()));
}

Result<int> Archive::schemaVersion() { return userVersion(*db_); }

Result<std::string> Archive::integrityCheck() {
  auto st = db_->prepare("PRAGMA integrity_check");
  if (!st) return Error{st.error()};
  std::string out;
  for (;;) {
    auto row = st->step();
    if (!row) return Error{row.error()};
    if (!*row) break;
    out += (out.empty() ? "" : "\n") + st->text(0);
  }
  return out;
}

Result<std::int64_t> Archive::beginSession(const SessionInfo& info) {
  auto st = db_->prepare(
      "INSERT INTO sessions(created_at, updated_at, task, scene_ref, scene_json, settings_json,"
      " owner_host, owner_pid, owner_start) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!st) return Error{st.error()};
  const std::string now = nowUtc();
  st->bind(1, now).bind(2, now).bind(3, info.task).bind(4, info.sceneRef);
  st->bindOptional(5, info.scene.is_null() ? std::nullopt
                                           : std::optional<std::string>(dumpLenient(info.scene)));
  st->bind(6, info.settings.is_null() ? std::string("{}") : dumpLenient(info.settings));
  static const ProcessId self = thisProcess();
  st->bind(7, self.host).bind(8, self.pid).bind(9, self.start);
  if (auto r = st->run(); !r) return Error{r.error()};
  return db_->lastInsertId();
}

Status Archive::addIteration(std::int64_t session, const IterationRow& row) {
  const std::string request = dumpLenient(row.request), plan = dumpLenient(row.plan),
                    findings = dumpLenient(row.findings), supervisor = dumpLenient(row.supervisor);
  const std::size_t bytes = row.prompt.size() + row.systemPrompt.size() + row.rawReply.size() +
                            request.size() + plan.size() + findings.size() + supervisor.size();
  if (bytes > kMaxRowBytes)
    return makeError(db_->path() + ": iteration " + std::to_string(row.index) + " is " +
                     std::to_string(bytes) + " bytes, more than the limit of " +
                     std::to_string(kMaxRowBytes));
  if (!row.findings.is_array()) return makeError(db_->path() + ": findings must be a list");
  auto tx = Transaction::begin(*db_);
  if (!tx) return Error{tx.error()};
  auto st = db_->prepare(
      "INSERT INTO iterations(session_id, idx, kind, created_at, system_prompt, prompt, image_ref,"
      " image_sha256, backend, model, request_json, raw_reply, plan_json, findings_json,"
      " finding_count, supervisor_json, latency_ms, prompt_tokens, completion_tokens, error)"
      " VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!st) return Error{st.error()};
  st->bind(1, session).bind(2, row.index).bind(3, row.kind).bind(4, nowUtc());
  st->bind(5, row.systemPrompt).bind(6, row.prompt).bind(7, row.imageRef).bind(8, row.imageSha256);
  st->bind(9, row.backend).bind(10, row.model).bind(11, request).bind(12, row.rawReply);
  if (row.plan.is_null()) st->bindNull(13);
  else st->bind(13, plan);
  st->bind(14, findings).bind(15, static_cast<std::int64_t>(row.findings.size()));
  st->bind(16, supervisor).bind(17, row.latencyMs).bind(18, row.promptTokens);
  st->bind(19, row.completionTokens).bind(20, row.error);
  if (auto r = st->run(); !r) return r;
  if (auto r = insertFindings(*db_, db_->lastInsertId(), row.findings); !r) return r;
  auto touch = db_->prepare("UPDATE sessions SET updated_at = ? WHERE id = ?");
  if (!touch) return Error{touch.error()};
  touch->bind(1, nowUtc()).bind(2, session);
  if (auto r = touch->run(); !r) return r;
  return (*tx)->commit();
}

Status Archive::finishSession(std::int64_t session, const std::string& outcome,
                              const std::string& reason, const nlohmann::json& finalPlan) {
  auto st = db_->prepare(
      "UPDATE sessions SET outcome = ?, outcome_reason = ?, final_plan_json = ?, updated_at = ?"
      " WHERE id = ?");
  if (!st) return Error{st.error()};
  st->bind(1, outcome).bind(2, reason);
  if (finalPlan.is_null()) st->bindNull(3);
  else st->bind(3, dumpLenient(finalPlan));
  st->bind(4, nowUtc()).bind(5, session);
  return st->run();
}

Status Archive::addOperatorDecision(std::int64_t session, const OperatorDecision& d) {
  auto st = db_->prepare(
      "INSERT INTO operator_decisions(session_id, iteration_idx, created_at, decision,"
      " before_json, after_json, note) VALUES(?, ?, ?, ?, ?, ?, ?)");
  if (!st) return Error{st.error()};
  st->bind(1, session);
  if (d.iteration) st->bind(2, *d.iteration);
  else st->bindNull(2);
  st->bind(3, nowUtc()).bind(4, d.decision).bind(5, dumpLenient(d.before)).bind(6, dumpLenient(d.after));
  st->bind(7, d.note);
  return st->run();
}

namespace {

const char* kSessionColumns =
    "SELECT s.id, s.created_at, s.task, s.scene_ref, s.scene_json, s.settings_json, s.outcome,"
    " s.outcome_reason, s.final_plan_json, (SELECT COUNT(*) FROM iterations i WHERE"
    " i.session_id = s.id) FROM sessions s";

SessionRow readSession(const Statement& st) {
  SessionRow s;
  s.id = st.integer(0);
  s.createdAt = st.text(1);
  s.task = st.text(2);
  s.sceneRef = st.text(3);
  s.scene = parseColumn(st, 4);
  s.settings = parseColumn(st, 5);
  s.outcome = st.text(6);
  s.outcomeReason = st.text(7);
  s.finalPlan = parseColumn(st, 8);
  s.iterations = static_cast<int>(st.integer(9));
  return s;
}

}  // namespace

Result<std::vector<SessionRow>> Archive::sessions() {
  auto st = db_->prepare(std::string(kSessionColumns) + " ORDER BY s.id");
  if (!st) return Error{st.error()};
  std::vector<SessionRow> out;
  for (;;) {
    auto row = st->step();
    if (!row) return Error{row.error()};
    if (!*row) return out;
    out.push_back(readSession(*st));
  }
}

Result<SessionRow> Archive::session(std::int64_t id) {
  auto st = db_->prepare(std::string(kSessionColumns) + " WHERE s.id = ?");
  if (!st) return Error{st.error()};
  st->bind(1, id);
  auto row = st->step();
  if (!row) return Error{row.error()};
  if (!*row) return makeError(db_->path() + ": no session " + std::to_string(id));
  return readSession(*st);
}

Result<std::vector<IterationRow>> Archive::iterations(std::int64_t session) {
  auto st = db_->prepare(
      "SELECT idx, kind, system_prompt, prompt, image_ref, image_sha256, backend, model,"
      " request_json, raw_reply, plan_json, findings_json, supervisor_json, latency_ms,"
      " prompt_tokens, completion_tokens, error FROM iterations WHERE session_id = ? ORDER BY idx");
  if (!st) return Error{st.error()};
  st->bind(1, session);
  std::vector<IterationRow> out;
  for (;;) {
    auto row = st->step();
    if (!row) return Error{row.error()};
    if (!*row) return out;
    IterationRow r;
    r.index = static_cast<int>(st->integer(0));
    r.kind = st->text(1);
    r.systemPrompt = st->text(2);
    r.prompt = st->text(3);
    r.imageRef = st->text(4);
    r.imageSha256 = st->text(5);
    r.backend = st->text(6);
    r.model = st->text(7);
    r.request = parseColumn(*st, 8);
    r.rawReply = st->text(9);
    r.plan = parseColumn(*st, 10);
    r.findings = parseColumn(*st, 11);
    r.supervisor = parseColumn(*st, 12);
    r.latencyMs = st->real(13);
    r.promptTokens = static_cast<int>(st->integer(14));
    r.completionTokens = static_cast<int>(st->integer(15));
    r.error = st->text(16);
    out.push_back(std::move(r));
  }
}

Result<std::vector<OperatorDecision>> Archive::operatorDecisions(std::int64_t session) {
  auto st = db_->prepare(
      "SELECT iteration_idx, decision, before_json, after_json, note FROM operator_decisions"
      " WHERE session_id = ? ORDER BY id");
  if (!st) return Error{st.error()};
  st->bind(1, session);
  std::vector<OperatorDecision> out;
  for (;;) {
    auto row = st->step();
    if (!row) return Error{row.error()};
    if (!*row) return out;
    OperatorDecision d;
    if (!st->isNull(0)) d.iteration = static_cast<int>(st->integer(0));
    d.decision = st->text(1);
    d.before = parseColumn(*st, 2);
    d.after = parseColumn(*st, 3);
    d.note = st->text(4);
    out.push_back(std::move(d));
  }
}

Status Archive::consumeApproval(const std::string& approvalId, const std::string& planSha256,
                                const std::string& operatorName, const std::string& robot) {
  auto tx = Transaction::begin(*db_);
  if (!tx) return Error{tx.error()};
  {
    auto seen = db_->prepare("SELECT consumed_at, robot FROM consumed_approvals WHERE approval_id = ?");
    if (!seen) return Error{seen.error()};
    seen->bind(1, approvalId);
    auto row = seen->step();
    if (!row) return Error{row.error()};
    if (*row)
      return makeError("approval " + approvalId + " was already used at " + seen->text(0) + " (" +
                       seen->text(1) + "); an approval runs once, approve the plan again");
  }
  auto st = db_->prepare(
      "INSERT INTO consumed_approvals (approval_id, plan_sha256, operator, robot, consumed_at)"
      " VALUES (?, ?, ?, ?, ?)");
  if (!st) return Error{st.error()};
  st->bind(1, approvalId).bind(2, planSha256).bind(3, operatorName).bind(4, robot).bind(5, nowUtc());
  if (auto done = st->run(); !done) return done;
  return (*tx)->commit();
}

Result<bool> Archive::approvalConsumed(const std::string& approvalId) {
  auto st = db_->prepare("SELECT 1 FROM consumed_approvals WHERE approval_id = ?");
  if (!st) return Error{st.error()};
  st->bind(1, approvalId);
  auto row = st->step();
  if (!row) return Error{row.error()};
  return *row;
}

std::string defaultArchivePath() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/groundwork/archive.sqlite";
  const char* home = std::getenv("HOME");
  return std::string(home && *home ? home : ".") + "/.local/share/groundwork/archive.sqlite";
}

std::string taskKey(const std::string& task) {
  std::string out, word;
  auto flush = [&] {
    if (!word.empty() && word != "the" && word != "a" && word != "an")
      out += (out.empty() ? "" : " ") + word;
    word.clear();
  };
  for (char c : task.substr(0, 4000)) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) word += static_cast<char>(std::tolower(u));
    else flush();
  }
  flush();
  return out;
}

}  // namespace gw::archive
