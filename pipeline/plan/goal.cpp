#include "plan/goal.h"
#include "core/numbers.h"
#include "task/task_parser.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace gw::plan {

namespace {

const std::set<std::string> kHoldVerbs = {"pick", "grab", "grasp", "lift", "take", "hold",
                                          "raise", "pickup", "fetch", "remove", "unhook"};
const std::set<std::string> kPlaceVerbs = {"put",      "place", "set",   "lay",    "stack",
                                           "move",     "bring", "drop",  "deposit", "transfer",
                                           "position", "return", "carry", "relocate", "slide",
                                           "push"};
const std::set<std::string> kHangVerbs = {"hang", "hook", "mount"};
const std::set<std::string> kPronouns = {"it", "them", "this", "that", "one"};

bool isVerb(const std::string& w) {
  return kHoldVerbs.count(w) || kPlaceVerbs.count(w) || kHangVerbs.count(w);
}

struct Text {
  std::vector<std::string> words;
  std::vector<Eigen::Vector3d> points;  // word "@<i>" stands for points[i]
};

// "[0.4, 0.2, 0.1]" or "(0.4, 0.2, 0.1)" at s[i]; on success i moves past the closing bracket.
bool readPoint(const std::string& s, std::size_t& i, Eigen::Vector3d& p) {
  const char close = s[i] == '[' ? ']' : ')';
  const char* cursor = s.c_str() + i + 1;
  for (int k = 0; k < 3; ++k) {
    while (*cursor == ' ') ++cursor;
    const auto number = parseDoublePrefix(std::string_view(cursor));
    if (!number) return false;
    p[k] = number->value;
    cursor += number->length;
    while (*cursor == ' ') ++cursor;
    if (k < 2) {
      if (*cursor != ',') return false;
      ++cursor;
    }
  }
  if (*cursor != close) return false;
  i = static_cast<std::size_t>(cursor - s.c_str()) + 1;
  return true;
}

Text tokenize(const std::string& task) {
  Text t;
  std::string cleaned;
  for (std::size_t i = 0; i < task.size() && i < 4000;) {
    const char c = task[i];
    Eigen::Vector3d p;
    std::size_t j = i;
    if ((c == '[' || c == '(') && t.points.size() < 16 && readPoint(task, j, p)) {
      cleaned += " @" + std::to_string(t.points.size()) + " ";
      t.points.push_back(p);
      i = j;
      continue;
    }
    const auto u = static_cast<unsigned char>(c);
    const bool decimalPoint = c == '.' && i > 0 && i + 1 < task.size() &&
                              std::isdigit(static_cast<unsigned char>(task[i - 1])) &&
                              std::isdigit(static_cast<unsigned char>(task[i + 1]));
    if (std::isalnum(u) || decimalPoint) cleaned += static_cast<char>(std::tolower(u));
    else if (c == ',' || c == ';') cleaned += std::string(" ") + c + " ";
    else cleaned += ' ';
    ++i;
  }
  std::istringstream in(cleaned);
  for (std::string w; in >> w;) t.words.push_back(w);
  return t;
}

std::vector<std::vector<std::string>> splitClauses(const std::vector<std::string>& words) {
  std::vector<std::vector<std::string>> clauses(1);
  auto nextIsVerb = [&](std::size_t i) {
    for (std::size_t k = i + 1; k < words.size(); ++k) {
      if (words[k] == "then" || words[k] == "and" || words[k] == ",") continue;
      return isVerb(words[k]);
    }
    return false;
  };
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    const bool hard = w == "then" || w == ";";
    const bool soft = (w == "and" || w == ",") && nextIsVerb(i);
    if (hard || soft) {
      if (!clauses.back().empty()) clauses.emplace_back();
      continue;
    }
    if (w != ",") clauses.back().push_back(w);
  }
  if (clauses.back().empty()) clauses.pop_back();
  return clauses;
}

struct Mention {
  std::size_t at = 0, length = 0;
  int object = -1;
};

std::vector<std::string> wordsOf(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<Mention> findMentions(const std::vector<std::string>& clause, const Scene& scene,
                                  int previous) {
  std::vector<std::string> singular;
  for (const auto& w : clause) singular.push_back(normalizedObjectName(w));
  std::vector<std::vector<std::string>> names;
  for (const auto& o : scene.objects) {
    std::vector<std::string> n;
    for (const auto& w : wordsOf(normalizedObjectName(o.name))) n.push_back(normalizedObjectName(w));
    names.push_back(n);
  }
  std::vector<Mention> out;
  for (std::size_t i = 0; i < clause.size();) {
    Mention best;
    for (std::size_t o = 0; o < names.size(); ++o) {
      const auto& n = names[o];
      if (n.empty() || n.size() <= best.length || i + n.size() > clause.size()) continue;
      bool same = true;
      for (std::size_t k = 0; k < n.size() && same; ++k) same = singular[i + k] == n[k];
      if (same) best = Mention{i, n.size(), static_cast<int>(o)};
    }
    if (best.object < 0 && kPronouns.count(clause[i]) && previous >= 0)
      best = Mention{i, 1, previous};
    if (best.object >= 0) {
      out.push_back(best);
      i += best.length;
    } else {
      ++i;
    }
  }
  return out;
}

enum class Relation { None, On, In, Near, To, From };

// The relation word(s) between position `from` and `to` in the clause.
Relation relationBetween(const std::vector<std::string>& c, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to && i < c.size(); ++i) {
    const std::string& w = c[i];
    if (w == "on" || w == "onto" || w == "over" || w == "atop" || w == "upon" || w == "top" ||
        w == "above")
      return Relation::On;
    if (w == "in" || w == "into" || w == "inside") return Relation::In;
    if (w == "next" || w == "beside" || w == "near" || w == "by" || w == "besides")
      return Relation::Near;
    if (w == "to" || w == "at" || w == "towards" || w == "toward") return Relation::To;
    if (w == "off" || w == "from") return Relation::From;
  }
  return Relation::None;
}

// "20 cm to the left", "10 cm forward", "left by 0.1 m": a displacement in the base frame (x
// forward, y left, z up); false when the clause has no distance with a unit and a direction.
bool readOffset(const std::vector<std::string>& c, std::size_t from, Eigen::Vector3d& offset) {
  static const std::map<std::string, double> units = {
      {"mm", 0.001},       {"millimeter", 0.001}, {"millimeters", 0.001}, {"millimetre", 0.001},
      {"millimetres", 0.001}, {"cm", 0.01},       {"centimeter", 0.01},   {"centimeters", 0.01},
      {"centimetre", 0.01}, {"centimetres", 0.01}, {"m", 1.0},            {"meter", 1.0},
      {"meters", 1.0},     {"metre", 1.0},        {"metres", 1.0}};
  static const std::map<std::string, Eigen::Vector3d> directions = {
      {"left", {0, 1, 0}},      {"right", {0, -1, 0}},    {"forward", {1, 0, 0}},
      {"forwards", {1, 0, 0}},  {"ahead", {1, 0, 0}},     {"backward", {-1, 0, 0}},
      {"backwards", {-1, 0, 0}}, {"back", {-1, 0, 0}},    {"up", {0, 0, 1}},
      {"upwards", {0, 0, 1}},   {"down", {0, 0, -1}},     {"downwards", {0, 0, -1}}};
  std::optional<double> metres;
  std::optional<Eigen::Vector3d> axis;
  for (std::size_t i = from; i < c.size(); ++i) {
    if (const auto d = directions.find(c[i]); d != directions.end() && !axis) axis = d->second;
    if (i + 1 >= c.size() || metres) continue;
    const auto u = units.find(c[i + 1]);
    const auto value = parseDouble(c[i]);
    if (u != units.end() && value && std::isfinite(*value)) metres = *value * u->second;
  }
  if (!metres || !axis) return false;
  offset = *axis * *metres;
  return true;
}

struct ClauseRead {
  bool understood = false;
  bool empty = false;  // no verb and no object: filler text
  GoalClause clause;
  std::string reason;
};

ClauseRead readClause(const std::vector<std::string>& c, const Scene& scene, int previous,
                      const std::vector<Eigen::Vector3d>& points) {
  ClauseRead r;
  std::string text;
  for (const auto& w : c) text += (text.empty() ? "" : " ") + w;
  r.clause.text = text;
  std::size_t verbAt = c.size();
  for (std::size_t i = 0; i < c.size() && verbAt == c.size(); ++i)
    if (isVerb(c[i])) verbAt = i;
  const auto mentions = findMentions(c, scene, previous);
  int point = -1;
  std::size_t pointAt = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].size() > 1 && c[i][0] == '@') point = std::atoi(c[i].c_str() + 1), pointAt = i;
  if (verbAt == c.size()) {
    r.empty = mentions.empty() && point < 0;
    r.reason = "no action verb in '" + text + "'";
    return r;
  }
  const std::string& verb = c[verbAt];
  const Mention* x = nullptr;
  for (const auto& m : mentions)
    if (m.at > verbAt) {
      x = &m;
      break;
    }
  if (!x) {
    r.reason = "no object of the scene named in '" + text + "'";
    return r;
  }
  r.clause.object = x->object;
  const Mention* y = nullptr;
  for (const auto& m : mentions)
    if (m.at > x->at && m.object != x->object) {
      y = &m;
      break;
    }
  const std::size_t after = x->at + x->length;
  if (point >= 0 && pointAt > x->at && static_cast<std::size_t>(point) < points.size()) {
    r.clause.kind = GoalKind::At;
    r.clause.point = points[static_cast<std::size_t>(point)];
    r.understood = true;
    return r;
  }
  Eigen::Vector3d offset;
  if (!kHoldVerbs.count(verb) && readOffset(c, after, offset)) {
    // Relative to the object itself, or to Y in "20 cm to the left of Y" (at X's height).
    const auto& self = scene.objects[static_cast<std::size_t>(x->object)];
    Eigen::Vector3d from = self.marker;
    if (y && y->at > 0 && c[y->at - 1] == "of") from.head<2>() = scene.objects[static_cast<std::size_t>(y->object)].marker.head<2>();
    if (y && y->at > 1 && c[y->at - 1] != "of" && c[y->at - 2] == "of")
      from.head<2>() = scene.objects[static_cast<std::size_t>(y->object)].marker.head<2>();
    r.clause.kind = GoalKind::At;
    r.clause.point = from + offset;
    r.understood = true;
    return r;
  }
  if (y) {
    const Relation rel = relationBetween(c, after, y->at);
    r.clause.support = y->object;
    r.understood = true;
    const std::string& xName = scene.objects[static_cast<std::size_t>(x->object)].name;
    const std::string& yName = scene.objects[static_cast<std::size_t>(y->object)].name;
    if (kHangVerbs.count(verb)) r.clause.kind = GoalKind::Hang;
    else if (rel == Relation::From) r.clause.kind = GoalKind::Held, r.clause.support = -1;
    else if (rel == Relation::On && task::meansHanging(xName, yName, text)) r.clause.kind = GoalKind::Hang;
    else if (rel == Relation::In) r.clause.kind = GoalKind::In;
    else if (rel == Relation::Near) r.clause.kind = GoalKind::Near;
    else if (rel != Relation::None) r.clause.kind = GoalKind::On;
    else r.understood = false, r.reason = "no relation between the objects in '" + text + "'";
    return r;
  }
  if (kHoldVerbs.count(verb)) {
    r.clause.kind = GoalKind::Held;
    r.understood = true;
    return r;
  }
  r.reason = "no destination in '" + text + "'";
  return r;
}

std::string fmt(double v, int decimals = 2) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

}  // namespace

Goal parseGoal(const std::string& task, const Scene& scene) {
  Goal goal;
  goal.task = task;
  std::vector<std::string> names;
  for (const auto& o : scene.objects) names.push_back(o.name);
  const Text t = tokenize(gw::task::expandAbstractTask(task, names));
  if (t.words.empty()) {
    goal.reason = "no task given";
    return goal;
  }
  std::vector<GoalClause> read;
  int previous = -1;
  for (const auto& c : splitClauses(t.words)) {
    const ClauseRead r = readClause(c, scene, previous, t.points);
    if (r.empty) continue;
    if (!r.understood) {
      goal.reason = "cannot read a goal from the task: " + r.reason;
      return goal;
    }
    previous = r.clause.object;
    read.push_back(r.clause);
  }
  if (read.empty()) {
    goal.reason = "cannot read a goal from the task";
    return goal;
  }
  // The last clause about each object is its final state ("pick up X and put it on Y").
  for (std::size_t i = 0; i < read.size(); ++i) {
    bool superseded = false;
    for (std::size_t k = i + 1; k < read.size(); ++k) superseded |= read[k].object == read[i].object;
    if (!superseded) goal.clauses.push_back(read[i]);
  }
  goal.understood = true;
  return goal;
}

std::string describeClause(const GoalClause& c, const Scene& scene, double tolerance) {
  auto name = [&](int i) {
    return i >= 0 && static_cast<std::size_t>(i) < scene.objects.size()
               ? scene.objects[static_cast<std::size_t>(i)].name
               : std::string("?");
  };
  const std::string cm = fmt(tolerance * 100, 0) + " cm";
  switch (c.kind) {
    case GoalKind::On: return name(c.object) + " resting within " + cm + " above " + name(c.support);
    case GoalKind::In: return name(c.object) + " inside " + name(c.support);
    case GoalKind::Hang:
      return name(c.object) + " hung within " + cm + " above " + name(c.support);
    case GoalKind::Held: return name(c.object) + " held in the gripper";
    case GoalKind::At:
      return name(c.object) + " within " + cm + " of [" + fmt(c.point.x()) + ", " +
             fmt(c.point.y()) + ", " + fmt(c.point.z()) + "]";
    case GoalKind::Near: return name(c.object) + " next to " + name(c.support);
  }
  return c.text;
}

}  // namespace gw::plan
