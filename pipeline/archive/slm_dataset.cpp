#include "archive/slm_dataset.h"
#include "core/json_limits.h"

#include "archive/augment.h"
#include "loop/ranking.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

namespace gw::archive {

namespace {

std::vector<std::string> typesOf(const nlohmann::json& findings) {
  std::set<std::string> types;
  if (findings.is_array())
    for (const auto& f : findings)
      if (f.is_object() && f.contains("type") && f["type"].is_string()) types.insert(f["type"].get<std::string>());
  if (types.empty()) return {"none"};
  return {types.begin(), types.end()};
}

class Writer {
 public:
  Writer(const std::string& path, DatasetStats& stats) : path_(path), stats_(stats), out_(path + ".part") {}
  bool ok() const { return static_cast<bool>(out_); }
  void add(const models::ChatRequest& input, const nlohmann::json& answer, const std::vector<std::string>& types,
           const std::string& source, const std::string& recipe, std::int64_t session, int iteration) {
    nlohmann::json line = {{"instruction", input.system}, {"input", input.user},
                           {"output", dumpLenient(answer)},     {"error_types", types},
                           {"source", source},            {"recipe", recipe},
                           {"session", session},          {"iteration", iteration}};
    out_ << line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    for (const auto& t : types) ++stats_.errorTypes[t];
  }
  Status close() {
    out_.close();
    if (!out_) return makeError(path_ + ": write failed");
    std::error_code ec;
    std::filesystem::rename(path_ + ".part", path_, ec);
    if (ec) return makeError(path_ + ": cannot replace (" + ec.message() + ")");
    return {};
  }

 private:
  std::string path_;
  DatasetStats& stats_;
  std::ofstream out_;
};

Result<plan::Scene> sessionScene(const SessionRow& s) {
  if (s.scene.is_null()) return makeError("session " + std::to_string(s.id) + " has no scene");
  auto scene = plan::sceneFromJson(s.scene, s.sceneRef, true);
  if (scene) return scene;
  return plan::sceneFromJson(s.scene, s.sceneRef, false);  // its cloud may have moved since
}

Status archivedPairs(Archive& archive, const SessionRow& s, const plan::Scene& scene,
                     const SupervisorInputRenderer& render, Writer& out, DatasetStats& stats) {
  auto rows = archive.iterations(s.id);
  if (!rows) return Error{rows.error()};
  std::vector<std::string> history;
  for (const auto& row : *rows) {
    if (row.rawReply.empty() || !row.supervisor.is_object()) continue;
    auto input = render({row.index, s.task, row.plan, row.rawReply, history}, scene);
    if (!input) return Error{input.error()};
    out.add(*input, templateAnswer(row.supervisor), typesOf(row.findings), "archive", "", s.id, row.index);
    ++stats.fromArchive;
    const auto& c = row.supervisor.value("correction", nlohmann::json());
    if (c.is_object() && c.contains("text") && c["text"].is_string()) history.push_back(c["text"].get<std::string>());
  }
  return {};
}

// The answer the supervisor should give: the verifier's findings and one correction to ask for.
nlohmann::json verifiedAnswer(const plan::Plan& plan, const plan::Verification& v,
                              const plan::Scene& scene) {
  loop::SupervisorAnswer a = loop::answerFromVerification(v);
  const auto steps = loop::stepConfidences(plan, v, a, scene);
  const auto ranked = loop::rankSuggestions(a, steps, {}, 0.8);
  if (!ranked.empty()) a.promptForVlm = "Change one thing: " + ranked.front().text + ". Change nothing else.";
  return a.templateJson();
}

Status augmentedPairs(const SessionRow& s, const plan::Scene& scene, const DatasetOptions& o,
                      const SupervisorInputRenderer& render, std::mt19937& rng, Writer& out,
                      DatasetStats& stats) {
  const auto& recipes = allRecipes();
  for (int k = 0; k < o.augment; ++k) {
    const Recipe recipe = recipes[static_cast<std::size_t>(k) % recipes.size()];
    const auto broken = applyRecipe(s.finalPlan, recipe, o.verifier, rng);
    if (!broken) {
      ++stats.notApplicable;
      continue;
    }
    auto planned = plan::planFromJson(*broken, "augmented plan");
    if (!planned) continue;
    const plan::Verification v = plan::verifyPlan(*planned, scene, s.task, o.verifier);
    if (v.clean()) {
      ++stats.harmless;
      continue;
    }
    auto input = render({1, s.task, *broken, broken->dump(), {}}, scene);
    if (!input) return Error{input.error()};
    out.add(*input, verifiedAnswer(*planned, v, scene), typesOf(plan::toJson(v.findings)),
            "augmented", recipeName(recipe), s.id, 0);
    ++stats.augmented;
  }
  return {};
}

}  // namespace

namespace {

// Fields of a stored row read without trusting their types: a row edited by hand into another
// type reads as the fallback.
std::string textOr(const nlohmann::json& j, const char* key, const std::string& fallback) {
  const auto it = j.is_object() ? j.find(key) : j.end();
  return j.is_object() && it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

double numberOr(const nlohmann::json& j, const char* key, double fallback) {
  const auto it = j.is_object() ? j.find(key) : j.end();
  return j.is_object() && it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

}  // namespace

nlohmann::json templateAnswer(const nlohmann::json& stored) {
  nlohmann::json list = nlohmann::json::array();
  int id = 0;
  const auto suggestions = stored.is_object() ? stored.find("suggestions") : stored.end();
  if (stored.is_object() && suggestions != stored.end() && suggestions->is_array())
    for (const auto& s : *suggestions)
      if (s.is_object())
        list.push_back({{"id", ++id}, {"text", textOr(s, "text", "")}, {"confidence", numberOr(s, "confidence", 0.5)}});
  return {{"Feedback", textOr(stored, "feedback", "")},
          {"Suggestions", list},
          {"Confidence", numberOr(stored, "confidence", 0.0)},
          {"PromptForVLM", textOr(stored, "prompt_for_vlm", "")}};
}

nlohmann::json DatasetStats::toJson() const {
  return {{"sessions", sessions}, {"from_archive", fromArchive}, {"augmented", augmented},
          {"harmless_left_out", harmless}, {"recipes_not_applicable", notApplicable},
          {"error_types", errorTypes}};
}

Result<DatasetStats> exportSlmDataset(Archive& archive, const std::string& outPath,
                                      const DatasetOptions& options,
                                      const SupervisorInputRenderer& render) {
  if (!render) return makeError("no supervisor template to render the training inputs");
  if (options.augment < 0 || options.augment > 1000)
    return makeError("--augment must be between 0 and 1000");
  auto sessions = archive.sessions();
  if (!sessions) return Error{sessions.error()};
  DatasetStats stats;
  Writer out(outPath, stats);
  if (!out.ok()) return makeError(outPath + ": cannot open for writing");
  std::mt19937 rng(options.seed);
  for (const auto& s : *sessions) {
    auto scene = sessionScene(s);
    if (!scene) continue;
    ++stats.sessions;
    if (auto st = archivedPairs(archive, s, *scene, render, out, stats); !st) return Error{st.error()};
    if (s.outcome == "accepted" && s.finalPlan.is_object())
      if (auto st = augmentedPairs(s, *scene, options, render, rng, out, stats); !st)
        return Error{st.error()};
  }
  if (auto st = out.close(); !st) return Error{st.error()};
  return stats;
}

}  // namespace gw::archive
