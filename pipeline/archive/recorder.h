// The archive as the supervision loop's session recorder and feedback store: one session per
// loop run, one row (one transaction) per iteration, and the corrections that fixed a plan.
#pragma once

#include "archive/archive.h"
#include "loop/loop.h"

#include <cstdint>

namespace gw::archive {

class ArchiveRecorder : public loop::SessionRecorder, public loop::FeedbackStore {
 public:
  // `extraSettings` (backends, models, file names) is stored with the loop's settings.
  explicit ArchiveRecorder(Archive& archive, nlohmann::json extraSettings = nlohmann::json::object())
      : archive_(archive), extra_(std::move(extraSettings)) {}

  Status begin(const loop::LoopInput& input, const loop::LoopSettings& settings) override;
  Status record(const loop::LoopInput& input, const loop::Iteration& iteration) override;
  Status finish(const loop::LoopOutcome& outcome) override;

  std::vector<loop::Suggestion> knownCorrections(const std::string& task,
                                                 const plan::Scene& scene) override;
  Status remember(const std::string& task, const plan::Scene& scene,
                  const loop::Correction& correction) override;

  std::int64_t sessionId() const { return session_; }
  const std::string& lastError() const { return lastError_; }

 private:
  Archive& archive_;
  nlohmann::json extra_;
  std::int64_t session_ = 0;
  std::string imageHash_;
  std::string lastError_;
};

IterationRow iterationRow(const loop::LoopInput& input, const loop::Iteration& it,
                          const std::string& imageSha256);

}  // namespace gw::archive
