// The dialogue between Groundwork, the VLM and the supervisor, one entry per loop iteration:
// built live from the loop's events, then completed from the outcome. No widgets: the dialogue
// panel shows it, the tests read it.
#pragma once

#include "loop/loop.h"

#include <optional>
#include <string>
#include <vector>

namespace gw::document {

struct DialogueNote {
  std::string text;
  int severity = 1;    // 1 .. 5, as plan::Finding
  std::string type;    // finding type, or the suggestion's source
  std::string stepId;  // "" for the whole plan
};

struct DialogueEntry {
  int iteration = 0;
  std::string kind = "iteration";  // or "fallback"
  std::string stage = "asking";    // "asking", "answered", "checked", "done"
  std::string system, prompt;
  std::vector<models::ChatImage> images;
  std::string backend, model;
  std::string raw;
  nlohmann::json parsed;
  std::string error;  // the call failed or the answer is no plan
  double latencyMs = 0;
  std::optional<models::Usage> usage;
  std::vector<DialogueNote> findings;
  double executability = -1;  // -1 until checked
  std::string supervisorFeedback;
  std::vector<DialogueNote> suggestions;
  double confidence = -1;     // the supervisor's, -1 until it answered
  std::string nextPrompt;     // what the supervisor asked of the VLM next
  bool accepted = false;
};

class DialogueLog {
 public:
  void clear();
  // The images every round sends (the loop's events do not carry them).
  void setImages(std::vector<models::ChatImage> images) { images_ = std::move(images); }

  // Returns the index of the entry the event changed, -1 when it changed none.
  int apply(const loop::LoopEvent& event);
  // Fills every entry from the loop's full record (requests, replies, tokens).
  void applyOutcome(const loop::LoopOutcome& outcome);
  // A recorded run (loop::sessionJson) shown again. Fails, changing nothing, when `j` is not one.
  Status applySessionJson(const nlohmann::json& j);

  const std::vector<DialogueEntry>& entries() const { return entries_; }
  int indexOf(int iteration) const;  // -1 when no entry has it
  const std::string& outcome() const { return outcome_; }
  const std::string& reason() const { return reason_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  bool running() const { return running_; }

  // Confidence per entry that has one: (iteration, confidence).
  std::vector<std::pair<int, double>> confidenceSeries() const;

 private:
  std::vector<DialogueEntry> entries_;
  std::vector<models::ChatImage> images_;
  std::string outcome_, reason_;
  std::vector<std::string> warnings_;
  bool running_ = false;

  DialogueEntry& entryFor(int iteration, const std::string& kind);
};

// Pretty JSON for display: two-space indentation, invalid UTF-8 replaced.
std::string prettyJson(const nlohmann::json& j);

}  // namespace gw::document
