// Personas: SIMULATED planners, not models. A persona starts from the work cell's reference plan,
// moves its coordinates by the error of what it was given (markers: small; positions as text: a
// little more; a plain image only: decimetres) and injects the paper's error kinds with the
// probabilities of its JSON file; told of an error, it fixes it with its fix probability. They
// measure the verifier and the loop (detection recall per injected error type, false alarms,
// correction rate, iterations to accept); every output that comes from a persona says so.
#pragma once

#include "core/result.h"
#include "eval/truth.h"
#include "models/backend.h"
#include "worldgen/random.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace gw::eval {

// What the planner was given to locate objects.
enum class InformationLevel { Markers, Text, Image };
const char* informationLevelName(InformationLevel level);

// Persona JSON (every key optional; unknown keys are errors):
// {"name": "careless", "errors": {"parameter": p, "logic": p, "constraint": p} (the probability
//  that its first plan carries one error of that type; they add up to at most 1, the rest is a
//  plan without an injected error),
//  "coordinate_noise_m": {"markers": s, "text": s, "image": s},
//  "fix_probability": p, "fix_coordinates_probability": {"markers": p, "text": p, "image": p}}
struct PersonaSpec {
  std::string name = "default";
  std::map<std::string, double> errors{{"parameter", 0.3}, {"logic", 0.3}, {"constraint", 0.3}};
  std::map<std::string, double> noise{{"markers", 0.003}, {"text", 0.008}, {"image", 0.09}};
  double fixProbability = 0.9;
  std::map<std::string, double> fixCoordinates{{"markers", 0.9}, {"text", 0.8}, {"image", 0.05}};

  nlohmann::json toJson() const;
};

Result<PersonaSpec> personaFromJson(const nlohmann::json& j, const std::string& origin);
Result<PersonaSpec> loadPersona(const std::string& path);

// One injected error: its type (parameter, logic, constraint) and kind.
struct InjectedError {
  std::string type;
  std::string kind;  // force_over_limit, outside_safe_zone, grasp_release_swapped, step_missing,
                     // unknown_function, target_in_table, path_through_obstacle
  bool fixed = false;
};

inline constexpr const char* kPersonaModelPrefix = "persona (SIMULATION, not a model): ";

class PersonaPlanner : public models::ModelBackend {
 public:
  PersonaPlanner(PersonaSpec spec, const Truth& truth, InformationLevel level, std::uint64_t seed);
  std::string name() const override { return "persona"; }
  std::string model() const override { return kPersonaModelPrefix + spec_.name; }
  Result<models::ChatReply> chat(const models::ChatRequest& request, const models::CancelFlag* cancel = nullptr) override;

  const std::vector<InjectedError>& injected() const { return errors_; }
  int coordinateFixes() const { return coordinateFixes_; }

 private:
  struct Step {
    std::string action;
    int error = -1;   // index into errors_ of the error this step carries, -1 none
    int object = -1;  // index into truth objects whose position this move_to depends on
  };
  std::vector<Step> build() const;
  void readFeedback(const std::string& feedback);
  void chooseOffsets(const nlohmann::json& context);

  PersonaSpec spec_;
  const Truth& truth_;
  InformationLevel level_;
  std::uint64_t seed_;
  std::vector<InjectedError> errors_;
  std::vector<Eigen::Vector3d> offsets_;        // per truth object: the persona's coordinate error
  std::vector<Eigen::Vector3d> markerOffsets_;  // per truth object: the marker's own error
  worldgen::SeededRandom rng_;
  bool offsetsChosen_ = false;
  int coordinateFixes_ = 0;
  int calls_ = 0;
  std::vector<Step> last_;
};

}  // namespace gw::eval
