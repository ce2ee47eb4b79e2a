// The session archive: one SQLite file holding every planning session (task, scene, settings),
// every iteration (prompt, image hash, backend, raw reply, plan, findings, supervisor answer,
// latency, tokens), operator decisions and outcomes, plus the feedback cache. One transaction per
// iteration, WAL journal: a crash loses at most the call in flight.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::archive {

class Database;

struct SessionInfo {
  std::string task;
  std::string sceneRef;        // the scene.json path as given
  nlohmann::json scene;        // its contents, so the session stays checkable when files move
  nlohmann::json settings;     // loop and verifier settings, backends, models
};

struct IterationRow {
  int index = 0;                    // 1-based within the session
  std::string kind = "iteration";   // "iteration" or "fallback"
  std::string systemPrompt, prompt;
  std::string imageRef, imageSha256;
  std::string backend, model;
  nlohmann::json request;           // as sent, without any key
  std::string rawReply;
  nlohmann::json plan;              // the parsed plan; null when the reply had none
  nlohmann::json findings = nlohmann::json::array();  // plan::Finding as JSON
  nlohmann::json supervisor;        // {confidence, suggestions, prompt_for_vlm, feedback, slm}
  double latencyMs = 0;
  int promptTokens = 0, completionTokens = 0;
  std::string error;                // why the call or the answer failed; "" when it did not
};

struct OperatorDecision {
  std::optional<int> iteration;  // the iteration index it concerns
  std::string decision;          // "approve", "edit" or "reject"
  nlohmann::json before, after;
  std::string note;
};

struct SessionRow {
  std::int64_t id = 0;
  std::string createdAt, task, sceneRef;
  nlohmann::json scene, settings;
  std::string outcome, outcomeReason;  // "" while running; "interrupted" when its process died first
  nlohmann::json finalPlan;
  int iterations = 0;
};

// A correction that fixed a plan before, offered first for the same task in a similar scene.
struct CachedCorrection {
  std::string findingKind;
  std::string text;
  nlohmann::json correction;
  int uses = 0;
  double sceneDistance = 0;  // largest marker displacement from the scene it was learnt in, m
};

constexpr int kSchemaVersion = 4;

class Archive {
 public:
  // Creates the file and its folder when missing and migrates older schemas; refuses a file
  // written by a newer schema or one that is not an SQLite database.
  // Opening marks the sessions whose process (on this host) ended before they finished as
  // outcome "interrupted"; sessions of processes still running are left as they are.
  static Result<std::unique_ptr<Archive>> open(const std::string& path);
  ~Archive();

  const std::string& path() const;
  Result<int> schemaVersion();
  Result<std::string> integrityCheck();  // "ok" when sound

  Result<std::int64_t> beginSession(const SessionInfo& info);
  Status addIteration(std::int64_t session, const IterationRow& row);
  Status finishSession(std::int64_t session, const std::string& outcome,
                       const std::string& reason, const nlohmann::json& finalPlan);
  Status addOperatorDecision(std::int64_t session, const OperatorDecision& decision);

  Result<std::vector<SessionRow>> sessions();
  Result<SessionRow> session(std::int64_t id);
  Result<std::vector<IterationRow>> iterations(std::int64_t session);
  Result<std::vector<OperatorDecision>> operatorDecisions(std::int64_t session);

  // `signature` is sceneSignature() of the scene (feedback_cache.h).
  Status rememberCorrection(const std::string& task, const nlohmann::json& signature,
                            const CachedCorrection& correction, std::int64_t session);
  Result<std::vector<CachedCorrection>> lookupCorrections(const std::string& task,
                                                          const nlohmann::json& signature,
                                                          double maxDistance = 0.05,
                                                          int limit = 8);

  // Records that approval `approvalId` is being executed. Fails, naming when and where it ran,
  // when the approval was consumed before: an approval runs once.
  Status consumeApproval(const std::string& approvalId, const std::string& planSha256,
                         const std::string& operatorName, const std::string& robot);
  Result<bool> approvalConsumed(const std::string& approvalId);

  Database& database();

 private:
  explicit Archive(std::unique_ptr<Database> db);
  std::unique_ptr<Database> db_;
};

// $XDG_DATA_HOME/groundwork/archive.sqlite, else ~/.local/share/groundwork/archive.sqlite.
std::string defaultArchivePath();

// Lowercase, punctuation and articles dropped, spaces collapsed: the key tasks are compared by.
std::string taskKey(const std::string& task);

}  // namespace gw::archive
