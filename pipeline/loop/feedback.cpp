#include "loop/feedback.h"
#include "core/text.h"
#include "core/numbers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <regex>

namespace gw::loop {

namespace {

std::string normalizedText(const std::string& s) {
  std::string out;
  for (char c : lower(std::string_view(s).substr(0, 4000)))
    if (std::isalnum(static_cast<unsigned char>(c))) out += c;
  return out;
}

bool has(const std::string& text, std::initializer_list<const char*> words) {
  return std::any_of(words.begin(), words.end(),
                     [&](const char* w) { return text.find(w) != std::string::npos; });
}

bool ordered(const std::string& op) { return op == "<=" || op == ">=" || op == "<" || op == ">"; }

bool sameValue(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::fabs(*a - *b) < 1e-6;
}

// The interval a bound allows: [lo, hi] with open ends marked.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;
};

Interval intervalOf(const Correction& c) {
  Interval i;
  const double v = *c.value;
  if (c.op == "<=" || c.op == "<") i.hi = v, i.hiOpen = c.op == "<";
  if (c.op == ">=" || c.op == ">") i.lo = v, i.loOpen = c.op == ">";
  return i;
}

bool disjoint(const Interval& a, const Interval& b) {
  const double lo = std::max(a.lo, b.lo), hi = std::min(a.hi, b.hi);
  if (lo > hi) return true;
  if (lo < hi) return false;
  return (a.lo == lo && a.loOpen) || (b.lo == lo && b.loOpen) || (a.hi == hi && a.hiOpen) ||
         (b.hi == hi && b.hiOpen);
}

}  // namespace

Correction Correction::from(const Suggestion& s, int iteration) {
  Correction c;
  c.iteration = iteration;
  c.stepId = s.stepId;
  c.kind = s.kind;
  c.source = s.source;
  c.text = s.text;
  const nlohmann::json& j = s.correction;
  if (j.is_object()) {
    if (c.stepId.empty() && j.contains("step_id") && j["step_id"].is_string())
      c.stepId = j["step_id"].get<std::string>();
    if (j.contains("dimension") && j["dimension"].is_string()) c.dimension = j["dimension"].get<std::string>();
    if (j.contains("op") && j["op"].is_string()) c.op = j["op"].get<std::string>();
    if (j.contains("value") && j["value"].is_number()) c.value = j["value"].get<double>();
  }
  if (c.dimension.empty()) c.dimension = s.kind;
  return c;
}

nlohmann::json Correction::toJson() const {
  nlohmann::json j = {{"iteration", iteration}, {"step_id", stepId}, {"dimension", dimension},
                      {"op", op},               {"kind", kind},      {"source", source},
                      {"text", text}};
  j["value"] = value ? nlohmann::json(*value) : nlohmann::json();
  return j;
}

nlohmann::json correctionFromText(const std::string& text, std::string* stepId) {
  const std::string t = lower(std::string_view(text).substr(0, 4000));
  nlohmann::json c = nlohmann::json::object();
  static const std::regex stepPattern(R"(step\s*(?:id\s*)?#?\s*([0-9]+[a-z]?))");
  std::smatch m;
  std::string rest = t;
  if (std::regex_search(t, m, stepPattern)) {
    if (stepId) *stepId = m[1].str();
    rest = m.prefix().str() + " " + m.suffix().str();
  }
  std::string dimension = "advice";
  if (has(t, {"force", "grip", "newton"})) dimension = "force";
  else if (has(t, {"speed", "velocity"})) dimension = "speed";
  else if (has(t, {"angle", "rotat", "degree"})) dimension = "angle";
  else if (has(t, {"obstacle", "collision", "collide", "clearance"})) dimension = "path";
  else if (has(t, {"height", "z coordinate", "z-coordinate", "z value"})) dimension = "position.z";
  else if (has(t, {"position", "coordinate", "location", "workspace", "safe zone"})) dimension = "position";
  else if (has(t, {"undefined", "unknown function", "not allowed", "not defined"})) dimension = "function";
  else if (has(t, {"order", "before", "after", "sequence"})) dimension = "order";
  else if (has(t, {"remove", "delete", "extra step", "redundant"})) dimension = "steps";
  c["dimension"] = dimension;
  if (has(t, {"at most", "no more than", "reduce", "lower", "decrease", "less than", "below",
              "under", "smaller", "not exceed"}))
    c["op"] = "<=";
  else if (has(t, {"at least", "increase", "raise", "more than", "higher", "above", "greater"}))
    c["op"] = ">=";
  static const std::regex numberPattern(R"((-?[0-9]+(?:\.[0-9]+)?))");
  if (c.contains("op") && std::regex_search(rest, m, numberPattern))
    if (const auto value = parseDouble(m[1].str())) c["value"] = *value;
  return c;
}

bool FeedbackHistory::repeats(const Correction& c) const {
  const std::string words = normalizedText(c.text);
  return std::any_of(entries_.begin(), entries_.end(), [&](const Correction& e) {
    const bool sameBound = e.stepId == c.stepId && e.dimension == c.dimension && e.op == c.op &&
                           e.kind == c.kind && sameValue(e.value, c.value);
    return sameBound || (!words.empty() && normalizedText(e.text) == words);
  });
}

std::optional<Correction> FeedbackHistory::contradicts(const Correction& c) const {
  if (!ordered(c.op) || !c.value) return std::nullopt;
  for (const Correction& e : entries_) {
    if (e.stepId != c.stepId || e.dimension != c.dimension || !ordered(e.op) || !e.value) continue;
    if (disjoint(intervalOf(e), intervalOf(c))) return e;
  }
  return std::nullopt;
}

std::vector<std::string> FeedbackHistory::lines() const {
  std::vector<std::string> out;
  for (const Correction& e : entries_)
    out.push_back(e.stepId.empty() || e.text.rfind("step ", 0) == 0 ? e.text
                                                                   : "step " + e.stepId + ": " + e.text);
  return out;
}

}  // namespace gw::loop
