#include "eval/persona.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/numbers.h"
#include "models/answer.h"
#include "plan/action.h"

#include <chrono>
#include <cmath>
#include <regex>

namespace gw::eval {

namespace {

const std::map<std::string, std::vector<std::string>> kKinds = {
    {"parameter", {"force_over_limit", "outside_safe_zone"}},
    {"logic", {"grasp_release_swapped", "step_missing", "unknown_function"}},
    {"constraint", {"target_in_table", "path_through_obstacle"}},
};

const char* kLevels[] = {"markers", "text", "image"};

std::string number(double v) { return formatFixed(std::fabs(v) < 0.0005 ? 0.0 : v, 3); }
std::string pointText(const Eigen::Vector3d& p) { return "[" + number(p.x()) + ", " + number(p.y()) + ", " + number(p.z()) + "]"; }
std::string moveText(const Eigen::Vector3d& p, const char* function = "move_to") {
  return std::string(function) + "(" + pointText(p) + ")";
}

std::optional<Eigen::Vector3d> targetOf(const std::string& action) {
  const auto parsed = plan::parseAction(action);
  if (!parsed.ok() || parsed.action->kind != plan::ActionKind::MoveTo) return std::nullopt;
  return parsed.action->position;
}

Result<std::map<std::string, double>> probabilities(const nlohmann::json& j, const std::string& where,
                                                    std::map<std::string, double> into,
                                                    const std::vector<std::string>& keys, double hi) {
  if (!j.is_object()) return makeError(where + ": expected an object");
  for (const auto& [key, value] : j.items()) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) return makeError(where + ": unknown key '" + key + "'");
    if (!value.is_number() || !(value.get<double>() >= 0 && value.get<double>() <= hi))
      return makeError(where + "." + key + ": expected a number in [0, " + formatGeneral(hi) + "]");
    into[key] = value.get<double>();
  }
  return into;
}

}  // namespace

const char* informationLevelName(InformationLevel level) {
  switch (level) {
    case InformationLevel::Markers: return "markers";
    case InformationLevel::Text: return "text";
    case InformationLevel::Image: return "image";
  }
  return "?";
}

nlohmann::json PersonaSpec::toJson() const {
  return {{"name", name}, {"simulation", true}, {"errors", errors}, {"coordinate_noise_m", noise},
          {"fix_probability", fixProbability}, {"fix_coordinates_probability", fixCoordinates}};
}

Result<PersonaSpec> personaFromJson(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) return makeError(origin + ": a persona is a JSON object");
  PersonaSpec s;
  const std::vector<std::string> types = {"parameter", "logic", "constraint"};
  const std::vector<std::string> levels(std::begin(kLevels), std::end(kLevels));
  for (const auto& [key, value] : j.items()) {
    if (key == "errors" && value.is_object()) {
      double sum = 0;
      for (const auto& [type, p] : value.items()) sum += p.is_number() ? p.get<double>() : 0.0;
      if (sum > 1 + 1e-9) return makeError(origin + " errors: the probabilities add up to more than 1 (one error per plan at most)");
    }
    if (key == "name") {
      if (!value.is_string() || value.get<std::string>().empty() || value.get<std::string>().size() > 80)
        return makeError(origin + " name: expected a short text");
      s.name = value.get<std::string>();
    } else if (key == "simulation" || key == "description") {
      continue;
    } else if (key == "errors") {
      auto e = probabilities(value, origin + " errors", s.errors, types, 1);
      if (!e) return Error{e.error()};
      s.errors = *e;
    } else if (key == "coordinate_noise_m") {
      auto e = probabilities(value, origin + " coordinate_noise_m", s.noise, levels, 1);
      if (!e) return Error{e.error()};
      s.noise = *e;
    } else if (key == "fix_probability") {
      if (!value.is_number() || !(value.get<double>() >= 0 && value.get<double>() <= 1))
        return makeError(origin + " fix_probability: expected a number in [0, 1]");
      s.fixProbability = value.get<double>();
    } else if (key == "fix_coordinates_probability") {
      auto e = probabilities(value, origin + " fix_coordinates_probability", s.fixCoordinates, levels, 1);
      if (!e) return Error{e.error()};
      s.fixCoordinates = *e;
    } else {
      return makeError(origin + ": unknown key '" + key + "'");
    }
  }
  return s;
}

Result<PersonaSpec> loadPersona(const std::string& path) {
  auto text = readFile(path, 1 << 20);
  if (!text) return Error{text.error()};
  const auto j = parseJsonOrDiscarded(*text, path);
  if (j.is_discarded()) return makeError(path + ": not valid JSON");
  return personaFromJson(j, path);
}

PersonaPlanner::PersonaPlanner(PersonaSpec spec, const Truth& truth, InformationLevel level, std::uint64_t seed)
    : spec_(std::move(spec)), truth_(truth), level_(level), seed_(seed), rng_(seed ^ 0x50455253ull) {
  offsets_.assign(truth_.objects.size(), Eigen::Vector3d::Zero());
  markerOffsets_.assign(truth_.objects.size(), Eigen::Vector3d::Zero());
  // At most one error per plan, so that one error never hides another (a collision stops the
  // simulated arm before a later wrong force would be seen).
  double draw = rng_.unit();
  for (const auto& [type, kinds] : kKinds) {
    const auto p = spec_.errors.find(type);
    const double probability = p == spec_.errors.end() ? 0.0 : p->second;
    if (draw < probability) {
      errors_.push_back({type, kinds[static_cast<std::size_t>(rng_.integer(0, static_cast<int>(kinds.size()) - 1))]});
      break;
    }
    draw -= probability;
  }
}

// Coordinates: what the persona was shown decides its error per object. With markers (or
// positions as text) it reads the marker, so it inherits the marker's error plus its own noise;
// with a plain image it guesses, off by `noise.image` per axis (half of it in height).
void PersonaPlanner::chooseOffsets(const nlohmann::json& context) {
  offsetsChosen_ = true;
  const double sigma = spec_.noise[informationLevelName(level_)];
  for (std::size_t i = 0; i < truth_.objects.size(); ++i) {
    const auto& t = truth_.objects[i];
    bool marked = false;
    if (context.is_object() && context.contains("objects") && context["objects"].is_array())
      for (const auto& o : context["objects"])
        if (o.is_object() && o.contains("name") && o["name"].is_string() && o["name"].get<std::string>() == t.truth.name &&
            o.contains("position") && o["position"].is_array() && o["position"].size() == 3 &&
            o["position"][0].is_number() && o["position"][1].is_number() && o["position"][2].is_number()) {
          markerOffsets_[i] = Eigen::Vector3d(o["position"][0].get<double>(), o["position"][1].get<double>(),
                                              o["position"][2].get<double>()) - t.truth.reference;
          marked = true;
        }
    const Eigen::Vector3d noise(rng_.normal(sigma), rng_.normal(sigma), rng_.normal(sigma / 2));
    offsets_[i] = (marked && level_ != InformationLevel::Image ? markerOffsets_[i] : Eigen::Vector3d::Zero()) + noise;
  }
}

std::vector<PersonaPlanner::Step> PersonaPlanner::build() const {
  std::vector<Step> steps;
  // truth.json is a file from outside: a step that is not {"action": "..."} is skipped.
  const nlohmann::json none = nlohmann::json::array();
  const nlohmann::json& listed = truth_.referencePlan.is_object() && truth_.referencePlan.contains("task_steps") &&
                                         truth_.referencePlan["task_steps"].is_array()
                                     ? truth_.referencePlan["task_steps"]
                                     : none;
  for (const auto& s : listed) {
    if (!s.is_object() || !s.contains("action") || !s["action"].is_string()) continue;
    Step step{s["action"].get<std::string>(), -1, -1};
    if (const auto p = targetOf(step.action)) {
      double best = 1e9;
      std::string place;
      for (const auto& named : truth_.places)
        if ((named.point - *p).norm() < best) best = (named.point - *p).norm(), place = named.name;
      if (place.rfind("above ", 0) == 0) place = place.substr(6);
      if (place == "hook") place = "stand";
      for (std::size_t i = 0; i < truth_.objects.size(); ++i)
        if (truth_.objects[i].truth.name == place) step.object = static_cast<int>(i);
      if (step.object >= 0) step.action = moveText(*p + offsets_[static_cast<std::size_t>(step.object)]);
    }
    steps.push_back(step);
  }
  auto first = [&](const std::string& prefix, std::size_t from = 0) {
    for (std::size_t i = from; i < steps.size(); ++i)
      if (steps[i].action.rfind(prefix, 0) == 0) return static_cast<int>(i);
    return -1;
  };
  for (std::size_t e = 0; e < errors_.size(); ++e) {
    if (errors_[e].fixed) continue;
    const std::string& kind = errors_[e].kind;
    const int tag = static_cast<int>(e);
    const int grasp = first("grasp");
    const int release = first("release");
    if (kind == "force_over_limit" && grasp >= 0) {
      const std::string& a = steps[static_cast<std::size_t>(grasp)].action;
      steps[static_cast<std::size_t>(grasp)].action = a.substr(0, a.size() - 1) + ", force=15)";
      steps[static_cast<std::size_t>(grasp)].error = tag;
    } else if (kind == "outside_safe_zone" && !steps.empty()) {
      if (auto p = targetOf(steps[0].action)) {
        steps[0].action = moveText({p->x(), p->y(), 1.15});
        steps[0].error = tag;
      }
    } else if (kind == "target_in_table" && steps.size() > 1) {
      if (auto p = targetOf(steps[1].action)) {
        steps[1].action = moveText({p->x(), p->y(), -0.03});
        steps[1].error = tag;
      }
    } else if (kind == "path_through_obstacle" && grasp >= 0) {
      // Through the post of the stand, or across the headphone's band at its bridge when the
      // stand is what is carried first: both ends far enough that the obstacle is not where the
      // path starts or ends, and through surface the camera saw, so that the path collides.
      const bool standCarried = steps[static_cast<std::size_t>(grasp)].action.find("stand") != std::string::npos;
      const TruthObject* obstacle = truth_.find(standCarried ? "headphone" : "stand");
      if (!obstacle) continue;
      const Eigen::Vector3d centre = obstacle->pose.translation();
      const Eigen::Vector3d across = standCarried ? Eigen::Vector3d(obstacle->pose.linear().col(0)) : Eigen::Vector3d::UnitX();
      const double height = 0.15;  // the band's bridge, or the middle of the post
      // As long as both ends stay in the safe zone (else the error would be a parameter one):
      // the longest half-length from 25 cm down to 12 cm, turning the line about the vertical
      // through the obstacle when it is near the zone's edge.
      auto inside = [](const Eigen::Vector3d& p) { return (p.array() >= 0.01).all() && (p.array() <= 0.99).all(); };
      const Eigen::Vector3d up(0, 0, height);
      double half = 0;
      Eigen::Vector3d dir = across;
      for (double h = 0.25; h >= 0.12 - 1e-9 && half == 0; h -= 0.01)
        for (int turn = 0; turn < 16 && half == 0; ++turn) {
          const Eigen::Vector3d d = Eigen::AngleAxisd(turn * M_PI / 16, Eigen::Vector3d::UnitZ()) * across;
          if (inside(centre - h * d + up) && inside(centre + h * d + up)) half = h, dir = d;
        }
      if (half == 0) continue;  // an obstacle in a corner of the zone: no detour without a second error
      const Eigen::Vector3d a = centre - half * dir + up;
      const Eigen::Vector3d b = centre + half * dir + up;
      const auto at = steps.begin() + std::min<std::ptrdiff_t>(grasp + 2, static_cast<std::ptrdiff_t>(steps.size()));
      steps.insert(at, {Step{moveText(a), tag, -1}, Step{moveText(b), tag, -1}});
    } else if (kind == "grasp_release_swapped" && grasp >= 0 && release >= 0) {
      std::swap(steps[static_cast<std::size_t>(grasp)].action, steps[static_cast<std::size_t>(release)].action);
      steps[static_cast<std::size_t>(std::min(grasp, release))].error = tag;
    } else if (kind == "step_missing" && grasp >= 0) {
      steps.erase(steps.begin() + grasp);
      if (static_cast<std::size_t>(grasp) < steps.size()) steps[static_cast<std::size_t>(grasp)].error = tag;
    } else if (kind == "unknown_function" && grasp >= 0 && static_cast<std::size_t>(grasp) + 1 < steps.size()) {
      if (auto p = targetOf(steps[static_cast<std::size_t>(grasp) + 1].action)) {
        steps[static_cast<std::size_t>(grasp) + 1].action = moveText(*p, "liftTo");
        steps[static_cast<std::size_t>(grasp) + 1].error = tag;
      }
    }
  }
  return steps;
}

// The loop names one correction per round ("Change one thing: step 3: ..."). The persona fixes
// the injected error on or next to that step (or the one the text is about) with its fix
// probability; a coordinate it was told about, with the fix probability of its information.
void PersonaPlanner::readFeedback(const std::string& feedback) {
  if (feedback.empty()) return;
  static const std::regex stepRef(R"(step (\d+))");
  std::smatch m;
  int named = -1;
  if (std::regex_search(feedback, m, stepRef)) named = static_cast<int>(parseInteger(m[1].str()).value_or(0)) - 1;
  const std::map<std::string, std::vector<const char*>> words = {
      {"force_over_limit", {"force", " N"}},           {"outside_safe_zone", {"safe zone"}},
      {"target_in_table", {"table"}},                  {"unknown_function", {"liftTo", "unknown", "function"}},
      {"path_through_obstacle", {"path", "obstacle"}}, {"grasp_release_swapped", {"release", "grasp"}},
      {"step_missing", {"grasp", "release"}}};
  int match = -1;
  for (std::size_t i = 0; i < last_.size() && match < 0; ++i)
    if (last_[i].error >= 0 && !errors_[static_cast<std::size_t>(last_[i].error)].fixed &&
        std::abs(static_cast<int>(i) - named) <= 1)
      match = last_[i].error;
  for (std::size_t e = 0; e < errors_.size() && match < 0; ++e)
    if (!errors_[e].fixed)
      for (const char* w : words.at(errors_[e].kind))
        if (feedback.find(w) != std::string::npos) match = static_cast<int>(e);
  if (match >= 0) {
    if (rng_.chance(spec_.fixProbability)) errors_[static_cast<std::size_t>(match)].fixed = true;
    return;
  }
  if (named >= 0 && static_cast<std::size_t>(named) < last_.size() && last_[static_cast<std::size_t>(named)].object >= 0 &&
      rng_.chance(spec_.fixCoordinates[informationLevelName(level_)])) {
    const auto object = static_cast<std::size_t>(last_[static_cast<std::size_t>(named)].object);
    offsets_[object] = markerOffsets_[object];  // it moves to the measured point it was told
    ++coordinateFixes_;
  }
}

Result<models::ChatReply> PersonaPlanner::chat(const models::ChatRequest& request, const models::CancelFlag* cancel) {
  const auto started = std::chrono::steady_clock::now();
  if (cancel && cancel->load()) return makeError("cancelled: the persona was cancelled");
  if (request.context.is_object() && request.context.value("kind", "") == "supervisor")
    return makeError("a persona only plans; it cannot supervise");
  ++calls_;
  if (!offsetsChosen_) chooseOffsets(request.context);
  else if (request.context.is_object() && request.context.contains("feedback") && request.context["feedback"].is_string())
    readFeedback(request.context["feedback"].get<std::string>());
  last_ = build();
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < last_.size(); ++i) steps.push_back({{"step_id", static_cast<int>(i) + 1}, {"action", last_[i].action}});
  nlohmann::json objects = nlohmann::json::array();
  for (std::size_t i = 0; i < truth_.objects.size(); ++i) {
    const Eigen::Vector3d p = truth_.objects[i].truth.reference + offsets_[i];
    objects.push_back({{"name", truth_.objects[i].truth.name},
                       {"position", {std::round(p.x() * 1000) / 1000, std::round(p.y() * 1000) / 1000, std::round(p.z() * 1000) / 1000}}});
  }
  const nlohmann::json answer = {{"scene_description", {{"objects", objects}}}, {"task_steps", steps},
                                 {"issues", nlohmann::json::array()}, {"flag", 1}};
  models::ChatReply reply;
  reply.backend = name();
  reply.model = model();
  reply.request = request.context;
  reply.raw = dumpLenient(answer, 2);
  auto check = models::interpretAnswer(reply.raw, request.responseSchema, "the persona");
  reply.parsed = std::move(check.parsed);
  reply.answerError = std::move(check.error);
  reply.latencyMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return reply;
}

}  // namespace gw::eval
