// Corrections and the feedback history of the supervision loop: each round asks the VLM for one
// correction (single-dimension adjustment), and no round repeats or contradicts an earlier one.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gw::loop {

// One suggestion of the supervisor: from the verifier (authoritative), from the SLM (advice), or
// from the loop itself (re-examine a low-confidence step).
struct Suggestion {
  std::string id;
  std::string text;
  double confidence = 1.0;  // that following it is right
  std::string stepId;       // empty when it concerns the whole plan
  std::string source;       // "verifier", "slm", "loop" or "cache"
  std::string kind;         // the finding kind, or "advice" / "low_confidence"
  int severity = 1;         // 1 .. 5, as plan::Finding
  nlohmann::json correction = nlohmann::json::object();  // {dimension, op, value, ...}
};

// A correction asked of the VLM, in comparable form.
struct Correction {
  int iteration = 0;
  std::string stepId;
  std::string dimension;  // "force", "position.z", "order", "function", "goal", ...
  std::string op;         // "<=", ">=", "<", ">", "=", "via", "" when not ordered
  std::optional<double> value;
  std::string kind;
  std::string source;
  std::string text;

  static Correction from(const Suggestion& s, int iteration);
  nlohmann::json toJson() const;
};

// Reads the dimension, direction and value of a free-text SLM suggestion ("reduce the grip force
// of step 2 to 4 N" -> step 2, force, <=, 4) so that it can be compared with other corrections.
nlohmann::json correctionFromText(const std::string& text, std::string* stepId);

class FeedbackHistory {
 public:
  // True when an earlier correction asked the same thing (same step, dimension, direction and
  // value, or the same words).
  bool repeats(const Correction& c) const;
  // The earlier correction this one contradicts: the same step and dimension with bounds that
  // cannot both hold (force <= 5 then force >= 8).
  std::optional<Correction> contradicts(const Correction& c) const;
  void add(Correction c) { entries_.push_back(std::move(c)); }
  const std::vector<Correction>& entries() const { return entries_; }
  std::vector<std::string> lines() const;  // "force of step 2 <= 5: use at most 5 N", oldest first

 private:
  std::vector<Correction> entries_;
};

}  // namespace gw::loop
