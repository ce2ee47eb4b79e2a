#include "task/task_parser.h"
#include "core/numbers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <regex>

namespace gw::task {

namespace {

constexpr std::size_t kMaxTaskChars = 4000;

struct VerbWord {
  const char* words;
  IntentKind kind;
};

// Longer phrases first so "pick up" wins over "pick" and "let go" over nothing.
const VerbWord kVerbs[] = {
    {"pick up", IntentKind::Pick},   {"let go", IntentKind::Release},   {"open the gripper", IntentKind::Release},
    {"pick", IntentKind::Pick},      {"grab", IntentKind::Pick},        {"grasp", IntentKind::Pick},
    {"take", IntentKind::Pick},      {"lift", IntentKind::Pick},        {"get", IntentKind::Pick},
    {"put", IntentKind::PutOn},      {"place", IntentKind::PutOn},      {"set", IntentKind::PutOn},
    {"move", IntentKind::PutOn},     {"bring", IntentKind::PutOn},      {"carry", IntentKind::PutOn},
    {"transfer", IntentKind::PutOn}, {"stack", IntentKind::PutOn},      {"drop", IntentKind::PutOn},
    {"push", IntentKind::PutOn},     {"slide", IntentKind::PutOn},      {"go", IntentKind::MoveTo},
    {"hang", IntentKind::Hang},      {"rotate", IntentKind::Rotate},    {"turn", IntentKind::Rotate},
    {"twist", IntentKind::Rotate},   {"spin", IntentKind::Rotate},      {"release", IntentKind::Release},
    {"remove", IntentKind::Pick},    {"mount", IntentKind::Hang},
};

const char* kTargetWords[] = {" on top of ", " onto ", " on ",   " into ",   " inside ", " in ",
                              " over ",      " to ",   " at ",   " from ",   " next to ", " beside ",
                              " near ",      " off of ", " off "};

bool isWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }

// Lower case; '_' and the hyphen of hyphenated words become spaces, but a minus sign before a
// number stays ("[0.4, -0.2, 0.1]").
// Lower case, '_' and a '-' that is no minus sign as spaces, and every run of white space as one
// space (so that no pattern below meets a long run of blanks to backtrack over).
std::string normalizeText(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const bool minus = c == '-' && i + 1 < s.size() &&
                       (std::isdigit(static_cast<unsigned char>(s[i + 1])) || s[i + 1] == '.');
    const char mapped = (c == '_' || (c == '-' && !minus) || std::isspace(c)) ? ' ' : static_cast<char>(std::tolower(c));
    if (mapped == ' ' && !out.empty() && out.back() == ' ') continue;
    out += mapped;
  }
  return out;
}

// The longest run of digits in the text. A longer run than kMaxDigits is no quantity anyone means,
// and the number patterns below would spend time quadratic in it.
constexpr std::size_t kMaxDigits = 24;
std::size_t longestDigitRun(const std::string& s) {
  std::size_t longest = 0, run = 0;
  for (const char c : s) {
    run = std::isdigit(static_cast<unsigned char>(c)) ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return longest;
}

// Position of `word` in `text` as a whole word (or phrase), npos when absent.
std::size_t findWord(const std::string& text, const std::string& word, std::size_t from = 0) {
  for (auto pos = text.find(word, from); pos != std::string::npos; pos = text.find(word, pos + 1)) {
    const bool startOk = pos == 0 || !isWordChar(text[pos - 1]);
    const std::size_t end = pos + word.size();
    const bool endOk = end >= text.size() || !isWordChar(text[end]) ||
                       ((text[end] == 's') && (end + 1 >= text.size() || !isWordChar(text[end + 1])));
    if (startOk && endOk) return pos;
  }
  return std::string::npos;
}

struct Mention {
  std::size_t pos;
  int object;
};

class ClauseReader {
 public:
  const std::string& name(int i) const { return names_[static_cast<std::size_t>(i)]; }

  ClauseReader(const std::vector<std::string>& names, const std::vector<int>& labels)
      : labels_(labels) {
    for (const auto& n : names) names_.push_back(normalizeText(n));
  }

  std::vector<Mention> mentions(const std::string& text, int previous) const {
    std::vector<Mention> found;
    std::vector<bool> taken(text.size(), false);
    std::vector<int> order(names_.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return names_[a].size() > names_[b].size(); });
    for (int i : order) {
      if (names_[i].empty()) continue;
      for (auto pos = findWord(text, names_[i]); pos != std::string::npos; pos = findWord(text, names_[i], pos + 1)) {
        if (std::any_of(taken.begin() + pos, taken.begin() + pos + names_[i].size(), [](bool t) { return t; }))
          continue;
        std::fill(taken.begin() + pos, taken.begin() + pos + names_[i].size(), true);
        found.push_back({pos, i});
      }
    }
    static const std::regex labelRef(R"((?:object|label|#)\s*#?\s*(\d+))");
    for (std::sregex_iterator it(text.begin(), text.end(), labelRef), end; it != end; ++it) {
      const auto parsed = parseInteger((*it)[1].str());
      if (!parsed || *parsed > INT32_MAX) continue;  // no object has such a label
      const int label = static_cast<int>(*parsed);
      for (std::size_t i = 0; i < labels_.size(); ++i)
        if (labels_[i] == label) found.push_back({static_cast<std::size_t>(it->position()), static_cast<int>(i)});
    }
    for (const char* pronoun : {"it", "them", "that"})
      for (auto pos = findWord(text, pronoun); pos != std::string::npos && previous >= 0;
           pos = findWord(text, pronoun, pos + 1))
        found.push_back({pos, previous});
    std::sort(found.begin(), found.end(), [](const Mention& a, const Mention& b) { return a.pos < b.pos; });
    return found;
  }

 private:
  std::vector<std::string> names_;
  std::vector<int> labels_;
};

// A number the patterns below matched, in the C locale; NaN when it is out of range.
double number(const std::ssub_match& m) { return parseDouble(m.str()).value_or(std::nan("")); }

bool finite(const Eigen::Vector3d& p) { return p.allFinite(); }

double unitScale(const std::string& unit) {
  if (unit.rfind("mm", 0) == 0 || unit.rfind("milli", 0) == 0) return 0.001;
  if (unit.rfind("cm", 0) == 0 || unit.rfind("centi", 0) == 0) return 0.01;
  return 1.0;
}

bool parsePoint(const std::string& text, Eigen::Vector3d& point) {
  // A number is written -?(?:\d+(?:\.\d+)?|\.\d+) throughout: one way to match each number (the
  // spelling \d*\.?\d+ splits a run of digits every way there is and backtracks exponentially).
  static const std::regex named(
      R"(x\s*[=:]?\s*(-?(?:\d+(?:\.\d+)?|\.\d+))[\s,]+y\s*[=:]?\s*(-?(?:\d+(?:\.\d+)?|\.\d+))[\s,]+z\s*[=:]?\s*(-?(?:\d+(?:\.\d+)?|\.\d+)))");
  static const std::regex triple(
      R"((-?(?:\d+(?:\.\d+)?|\.\d+))\s*,\s*(-?(?:\d+(?:\.\d+)?|\.\d+))\s*,\s*(-?(?:\d+(?:\.\d+)?|\.\d+))\s*[\])]?\s*(mm|cm|m\b)?)");
  std::smatch m;
  if (std::regex_search(text, m, named)) {
    point = {number(m[1]), number(m[2]), number(m[3])};
    return finite(point);
  }
  if (std::regex_search(text, m, triple)) {
    const double scale = m[4].matched ? unitScale(m[4].str()) : 1.0;
    point = Eigen::Vector3d(number(m[1]), number(m[2]), number(m[3])) * scale;
    return finite(point);
  }
  return false;
}

// "left by 10 cm", "5 cm up": a displacement in the base frame (x forward, y left, z up).
bool parseOffset(const std::string& text, Eigen::Vector3d& offset) {
  static const std::regex distance(R"(((?:\d+(?:\.\d+)?|\.\d+))\s*(mm|millimet\w*|cm|centimet\w*|m\b|met\w*))");
  struct Direction {
    const char* word;
    Eigen::Vector3d axis;
  };
  const Direction directions[] = {{"left", {0, 1, 0}},    {"right", {0, -1, 0}},  {"forward", {1, 0, 0}},
                                  {"backward", {-1, 0, 0}}, {"back", {-1, 0, 0}}, {"up", {0, 0, 1}},
                                  {"down", {0, 0, -1}}};
  std::smatch m;
  if (!std::regex_search(text, m, distance)) return false;
  const double metres = number(m[1]) * unitScale(m[2].str());
  if (!std::isfinite(metres)) return false;
  for (const auto& d : directions)
    if (findWord(text, d.word) != std::string::npos) {
      offset = d.axis * metres;
      return true;
    }
  return false;
}

double parseDegrees(const std::string& text) {
  static const std::regex angle(R"((-?(?:\d+(?:\.\d+)?|\.\d+))\s*(?:degrees|degree|deg|°))");
  std::smatch m;
  double degrees = std::regex_search(text, m, angle) ? number(m[1]) : 90.0;
  if (!std::isfinite(degrees)) degrees = HUGE_VAL;  // too large to write: refused as more than a turn
  if (findWord(text, "counterclockwise") == std::string::npos && findWord(text, "anticlockwise") == std::string::npos &&
      findWord(text, "clockwise") != std::string::npos)
    degrees = -degrees;
  return degrees;
}

// Where the first target preposition ("on", "into", ...) ends in `text`; npos when none.
std::size_t targetWordEnd(const std::string& text, std::string& word) {
  const std::string padded = " " + text + " ";
  std::size_t best = std::string::npos, bestEnd = std::string::npos;
  for (const char* w : kTargetWords) {
    const auto pos = padded.find(w);
    if (pos != std::string::npos && (best == std::string::npos || pos < best)) {
      best = pos;
      bestEnd = pos + std::string(w).size() - 1;
      word = w;
    }
  }
  return bestEnd;
}

bool isDestinationWord(const std::string& word) {
  return word == " to " || word == " onto " || word == " into " || word == " on top of ";
}

bool isBesideWord(const std::string& word) { return word == " next to " || word == " beside " || word == " near "; }

bool containsAny(const std::string& text, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (text.find(w) != std::string::npos) return true;
  return false;
}

bool startsWithVerb(const std::string& piece) {
  std::string s = piece;
  for (const char* filler : {"and then ", "then ", "and ", "finally ", "next ", "after that ", "afterwards "}) {
    const auto first = s.find_first_not_of(' ');
    if (first != std::string::npos && s.compare(first, std::string(filler).size(), filler) == 0)
      s = s.substr(first + std::string(filler).size());
  }
  const auto first = s.find_first_not_of(' ');
  if (first == std::string::npos) return false;
  for (const auto& v : kVerbs)
    if (findWord(s, v.words) == first) return true;
  return false;
}

// Splits at ';', sentence ends, "then", and at ',' / "and" when a verb follows, never inside
// brackets, so "[0.4, 0.1, 0.3]" and "x=0.4, y=0.1" stay whole.
std::vector<std::string> splitClauses(const std::string& text) {
  std::vector<std::string> pieces{""};
  int depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '[' || c == '(') ++depth;
    if ((c == ']' || c == ')') && depth > 0) --depth;
    const bool sentenceEnd = c == '.' && (i + 1 >= text.size() || !std::isdigit(static_cast<unsigned char>(text[i + 1])));
    if (depth == 0 && (c == ';' || c == ',' || sentenceEnd)) {
      pieces.emplace_back(c == ',' ? "," : "");
      continue;
    }
    pieces.back() += c;
  }
  std::vector<std::string> clauses;
  for (const auto& raw : pieces) {
    const bool comma = !raw.empty() && raw.front() == ',';
    const std::string piece = comma ? raw.substr(1) : raw;
    if (comma && !clauses.empty() && !startsWithVerb(piece)) clauses.back() += "," + piece;
    else clauses.push_back(piece);
  }
  std::vector<std::string> out;
  for (const auto& clause : clauses) {
    std::size_t start = 0;
    for (std::size_t pos = 0; pos < clause.size(); ++pos) {
      const bool thenWord = findWord(clause, "then", pos) == pos;
      const bool andVerb = findWord(clause, "and", pos) == pos && startsWithVerb(clause.substr(pos + 3));
      if (!thenWord && !andVerb) continue;
      out.push_back(clause.substr(start, pos - start));
      start = pos + (thenWord ? 4 : 3);
    }
    out.push_back(clause.substr(start));
  }
  out.erase(std::remove_if(out.begin(), out.end(),
                           [](const std::string& s) { return s.find_first_not_of(" ,") == std::string::npos; }),
            out.end());
  return out;
}

// The intent of one clause, or the reason it has none. `previous` is what "it" refers to.
std::optional<Intent> readClause(const std::string& clause, const ClauseReader& reader, int previous,
                                 std::string& problem) {
  std::size_t verbPos = std::string::npos;
  const VerbWord* verb = nullptr;
  for (const auto& v : kVerbs) {
    const auto pos = findWord(clause, v.words);
    if (pos != std::string::npos && (verbPos == std::string::npos || pos < verbPos)) verbPos = pos, verb = &v;
  }
  if (!verb) return problem = "no action word in '" + clause + "'", std::nullopt;
  Intent intent;
  intent.kind = verb->kind;
  intent.clause = clause;
  const std::string rest = clause.substr(verbPos + std::string(verb->words).size());
  std::string prepWord;
  const std::size_t prepEnd = targetWordEnd(rest, prepWord);
  for (const auto& m : reader.mentions(rest, previous)) {
    const bool afterPrep = prepEnd != std::string::npos && m.pos + 1 >= prepEnd;
    if (!afterPrep && intent.object < 0) intent.object = m.object;
    if (afterPrep && intent.target < 0 && m.object != intent.object) intent.target = m.object;
  }
  Eigen::Vector3d point, offset;
  const bool hasPoint = parsePoint(rest, point);
  if (intent.kind == IntentKind::Rotate) {
    intent.degrees = parseDegrees(rest);
  } else if (intent.kind == IntentKind::MoveTo || (intent.object < 0 && hasPoint)) {
    if (!hasPoint) return problem = "no position [x, y, z] in '" + clause + "'", std::nullopt;
    intent.kind = IntentKind::MoveTo;
    intent.point = point;
  } else if ((intent.kind == IntentKind::PutOn || intent.kind == IntentKind::Pick) && hasPoint) {
    intent.kind = IntentKind::PlaceAt;
    intent.point = point;
  } else if (intent.kind == IntentKind::PutOn && parseOffset(rest, offset)) {
    intent.kind = IntentKind::MoveBy;
    intent.point = offset;
  } else if ((intent.kind == IntentKind::PutOn || intent.kind == IntentKind::Pick) && intent.target >= 0 &&
             isBesideWord(prepWord)) {
    intent.kind = IntentKind::PlaceNear;
  } else if (intent.kind == IntentKind::Pick && intent.target >= 0 && isDestinationWord(prepWord)) {
    intent.kind = IntentKind::PutOn;
  }
  if (intent.kind == IntentKind::PutOn && intent.object >= 0 && intent.target >= 0 &&
      meansHanging(reader.name(intent.object), reader.name(intent.target), clause))
    intent.kind = IntentKind::Hang;
  const bool needsObject = intent.kind != IntentKind::Release && intent.kind != IntentKind::MoveTo;
  const bool needsTarget =
      intent.kind == IntentKind::PutOn || intent.kind == IntentKind::Hang || intent.kind == IntentKind::PlaceNear;
  if (needsObject && intent.object < 0) return problem = "no known object named in '" + clause + "'", std::nullopt;
  if (needsTarget && intent.target < 0)
    return problem = "no known object to put it on in '" + clause + "'", std::nullopt;
  return intent;
}

}  // namespace

std::string supportedTaskPatterns() {
  return "pick X; put X on Y; place X at [x, y, z]; move X left/right/forward/back/up/down by D cm; "
         "put X next to Y; hang X on Y; take X off Y; rotate X by A degrees; release; hand me X; "
         "I want to listen to music (headphones to the hand); clauses joined with 'then', 'and' or ','";
}

bool meansHanging(const std::string& objectName, const std::string& targetName, const std::string& clause) {
  const std::string object = normalizeText(objectName), target = normalizeText(targetName);
  const std::string text = normalizeText(clause);
  if (findWord(text, "hook") != std::string::npos || findWord(text, "hang") != std::string::npos) return true;
  if (containsAny(target, {"hook", "hanger", "peg"})) return true;
  return containsAny(target, {"stand"}) && containsAny(object, {"headphone", "headset", "earphone"});
}

bool graspedAtTop(const std::string& objectName) {
  return containsAny(normalizeText(objectName),
                     {"headphone", "headset", "earphone", "stand", "bag", "basket", "bucket"});
}

std::string expandAbstractTask(const std::string& task, const std::vector<std::string>& objectNames) {
  if (task.size() > kMaxTaskChars || longestDigitRun(task) > kMaxDigits) return task;
  const std::string text = normalizeText(task);
  auto named = [&](std::initializer_list<const char*> words) {
    for (const auto& n : objectNames)
      for (const char* w : words)
        if (findWord(normalizeText(n), w) != std::string::npos) return n;
    return std::string();
  };
  const std::string hand = named({"hand", "palm"});
  if (hand.empty()) return task;
  const std::string listener = named({"headphone", "headset", "earphone", "earbud"});
  static const std::regex music(R"(\b(listen|listening|music|song|songs|podcast|audio)\b)");
  if (!listener.empty() && std::regex_search(text, music)) return "put the " + listener + " on the " + hand;
  static const std::regex toMe(R"(\b(?:hand|give|pass|bring)\s+(.+?)\s+to\s+me\b)");
  static const std::regex meThe(R"(\b(?:hand|give|pass|bring)\s+me\s+(.+)$)");
  std::smatch m;
  if (std::regex_search(text, m, toMe)) return "put " + m[1].str() + " on the " + hand;
  if (std::regex_search(text, m, meThe)) {
    // What is handed over, without the sentence's closing marks (trimmed here: a lazy match before
    // [\s.!?]*$ would try every split of a long run of them).
    std::string what = m[1].str();
    while (!what.empty() && std::strchr(" .!?", what.back())) what.pop_back();
    if (!what.empty()) return "put " + what + " on the " + hand;
  }
  return task;
}

ParsedTask parseTask(const std::string& task, const std::vector<std::string>& objectNames,
                     const std::vector<int>& labels) {
  ParsedTask parsed;
  if (task.size() > kMaxTaskChars) {
    parsed.problems.push_back("the task text is longer than " + std::to_string(kMaxTaskChars) + " characters");
    return parsed;
  }
  if (longestDigitRun(task) > kMaxDigits) {
    parsed.problems.push_back("the task text has a number of more than " + std::to_string(kMaxDigits) + " digits");
    return parsed;
  }
  const ClauseReader reader(objectNames, labels);
  int previous = -1;
  for (const std::string& clauseText : splitClauses(normalizeText(expandAbstractTask(task, objectNames)))) {
    std::string problem;
    auto intent = readClause(clauseText.substr(clauseText.find_first_not_of(" ,")), reader, previous, problem);
    if (!intent) {
      parsed.problems.push_back(problem);
      continue;
    }
    if (intent->object >= 0) previous = intent->object;
    parsed.intents.push_back(*intent);
  }
  if (parsed.intents.empty() && parsed.problems.empty()) parsed.problems.push_back("the task is empty");
  return parsed;
}

}  // namespace gw::task
