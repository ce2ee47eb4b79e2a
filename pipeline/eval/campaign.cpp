#include "eval/campaign.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/numbers.h"
#include "eval/metrics.h"
#include "eval/overlap_naming.h"
#include "eval/truth.h"
#include "loop/loop.h"
#include "loop/redact.h"
#include "loop/template_prompts.h"
#include "models/offline_planner.h"
#include "perception/perception.h"
#include "physics/truth_simulation.h"
#include "plan/scene.h"
#include "robot/arm_model.h"
#include "segmentation/segmentation.h"
#include "sensors/scene_description.h"
#include "worldgen/writer.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <filesystem>
#include <memory>

namespace fs = std::filesystem;
using nlohmann::json;

namespace gw::eval {

namespace {

struct Cell {
  int task = 0;
  std::uint64_t seed = 0;
  std::string dir;
  Truth truth;
  plan::Scene scene;
  std::string sceneFile, annotated, plainImage;
  json referenceCheck;  // the verifier on the clean reference plan: false alarms
  std::optional<worldgen::WorkCell> world;  // the exact shapes; none for an authored case
  std::map<std::string, json> truthVerdicts;  // the simulation's verdict per final plan (the systems often agree)
};

std::string cellId(int task, std::uint64_t seed) { return "task" + std::to_string(task) + "_seed" + std::to_string(seed); }

std::string caseId(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return "case_" + p.filename().string();
}

std::string perceivedFolder(const std::string& masks) { return masks == "oracle" ? "perceived_oracle" : "perceived"; }

// The built-in segmenter on the rendered frame, its masks named by best overlap with the
// generator's labels (overlap_naming.h); with masks "oracle", the generator's exact masks.
Status perceiveCell(const std::string& dir, const std::string& masks) {
  auto description = sensors::loadSceneDescription(dir + "/scene.json");
  if (!description) return Error{description.error()};
  auto source = sensors::makeFrameSource(*description);
  auto frame = source->frame(0);
  if (!frame) return Error{frame.error()};
  std::vector<segmentation::ObjectInfo> truthObjects;
  for (const auto& o : description->objects) truthObjects.push_back({o.label, o.name, o.fragile});
  std::unique_ptr<segmentation::Segmenter> segmenter;
  if (masks == "oracle") {
    segmentation::ObjectNaming naming;
    naming.known = truthObjects;
    segmenter = std::make_unique<segmentation::MaskFileSegmenter>(description->masksPath, naming);
  } else {
    segmenter = std::make_unique<OverlapNamedSegmenter>(std::make_unique<segmentation::TabletopSegmenter>(),
                                                        description->masksPath, truthObjects);
  }
  auto result = perception::runPerception(std::move(*frame), {}, *segmenter, perception::PerceptionOptions{});
  if (!result) return Error{dir + ": perception failed: " + result.error()};
  return perception::writePerceptionOutputs(*result, dir + "/" + perceivedFolder(masks));
}

// A generated cell (caseDir empty) is made in DIR/cells on first use; an authored case is read
// where it is.
Result<Cell> prepareCell(int task, std::uint64_t seed, const std::string& caseDir, const CampaignOptions& o,
                         const plan::VerifierSettings& vs) {
  Cell c;
  c.task = task;
  c.seed = seed;
  c.dir = caseDir.empty() ? o.out + "/cells/" + cellId(task, seed) : caseDir;
  const std::string perceived = caseDir.empty() ? perceivedFolder(o.masks) : std::string("perceived");
  c.sceneFile = c.dir + "/" + perceived + "/scene.json";
  if (!caseDir.empty() && (!fs::exists(c.sceneFile) || !fs::exists(c.dir + "/truth.json")))
    return makeError(caseDir + ": not an evaluation case (perceived/scene.json and truth.json expected)");
  if (caseDir.empty()) c.world = worldgen::makeWorkCell(task, seed);
  if (!fs::exists(c.sceneFile) || !fs::exists(c.dir + "/truth.json")) {
    worldgen::WorldgenOptions w;
    w.task = task;
    w.seed = seed;
    w.kinectNoise = o.kinectNoise;
    if (!fs::exists(c.dir + "/truth.json"))
      if (auto st = worldgen::writeWorkCell(w, c.dir); !st) return Error{st.error()};
    if (auto st = perceiveCell(c.dir, o.masks); !st) return Error{st.error()};
  }
  auto truth = loadTruth(c.dir + "/truth.json");
  if (!truth) return Error{truth.error()};
  c.truth = std::move(truth).value();
  auto scene = plan::loadScene(c.sceneFile);
  if (!scene) return Error{scene.error()};
  c.scene = std::move(scene).value();
  c.annotated = c.dir + "/" + perceived + "/annotated.png";
  c.plainImage = c.dir + "/rgb.png";
  auto reference = plan::planFromJson(c.truth.referencePlan, "the reference plan");
  if (!reference) return Error{c.dir + "/truth.json: " + reference.error()};
  const auto v = plan::verifyPlan(*reference, c.scene, c.truth.taskText, vs);
  json kinds = json::array();
  for (const auto& f : v.findings) kinds.push_back(f.kind);
  c.referenceCheck = {{"findings", kinds}, {"task_success", v.taskSuccess}};
  return c;
}

Result<models::ChatImage> imageFile(const std::string& path) {
  auto bytes = readFile(path, 64ull << 20);
  if (!bytes) return Error{bytes.error()};
  models::ChatImage image;
  image.mimeType = bytes->rfind("\x89PNG", 0) == 0 ? "image/png" : "image/jpeg";
  image.bytes = std::move(bytes).value();
  return image;
}

InformationLevel levelOf(const std::string& system) {
  if (system == "no-2d") return InformationLevel::Image;
  if (system.rfind("text-", 0) == 0) return InformationLevel::Text;
  return InformationLevel::Markers;
}

// The scene as a system without 2D prompt synthesis sees it: every object named, none located.
// Only the prompts read it: every object moves to `unmarked`, as perceive writes an object it
// could not place.
plan::Scene withoutMarkers(const plan::Scene& scene) {
  plan::Scene s = scene;
  for (const auto& o : s.objects) s.unmarked.push_back({o.name, o.label});
  s.objects.clear();
  return s;
}

std::uint64_t trialSeed(const Cell& c, const std::string& system) {
  std::uint64_t h = c.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(c.task);
  for (char ch : system) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001B3ull;
  return h;
}

std::map<std::string, Eigen::Vector3d> predictedPositions(const json& finalPlan) {
  std::map<std::string, Eigen::Vector3d> out;
  const json objects = finalPlan.is_object() ? finalPlan.value("scene_description", json::object()).value("objects", json::array())
                                             : json::array();
  if (!objects.is_array()) return out;
  for (const auto& o : objects) {
    if (!o.is_object() || !o.contains("name") || !o["name"].is_string()) continue;
    const json p = o.value("position", json());
    if (p.is_array() && p.size() == 3 && p[0].is_number() && p[1].is_number() && p[2].is_number())
      out[o["name"].get<std::string>()] = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
  }
  return out;
}

// The truth simulation's verdict on the final plan (physics/truth_simulation.h), once per plan
// and cell.
json truthVerdict(Cell& cell, const plan::Plan& final, const plan::VerifierSettings& vs) {
  const std::string key = plan::planToJson(final).dump();
  const auto known = cell.truthVerdicts.find(key);
  if (known != cell.truthVerdicts.end()) return known->second;
  physics::TruthSettings settings;
  settings.reachable = vs.reachable;
  json verdict = physics::simulatePlan(*cell.world, final, settings).toJson();
  cell.truthVerdicts.emplace(key, verdict);
  return verdict;
}

Result<json> runTrial(Cell& cell, const std::string& system, const CampaignOptions& o,
                      const plan::VerifierSettings& vs, const std::string& id) {
  loop::LoopSettings settings;
  settings.verifier = vs;
  settings.maxIterations = system == "no-slm" ? 1 : 5;
  settings.fallback = system != "no-slm";
  settings.strategy = system == "text-vlm-cot" ? "cot" : "direct";
  loop::LoopInput input;
  input.task = cell.truth.taskText;
  input.scene = &cell.scene;
  input.sceneRef = cell.sceneFile;
  const bool annotated = system == "grounded" || system == "no-slm";
  if (system != "text-llm") {
    input.imageRef = annotated ? cell.annotated : cell.plainImage;
    auto image = imageFile(input.imageRef);
    if (!image) return Error{image.error()};
    input.images.push_back(std::move(image).value());
  }
  std::unique_ptr<models::ModelBackend> backend;
  PersonaPlanner* persona = nullptr;
  if (o.backend == "offline") {
    backend = std::make_unique<models::OfflinePlanner>();
  } else if (o.backend == "persona") {
    auto p = std::make_unique<PersonaPlanner>(o.persona.value_or(PersonaSpec{}), cell.truth, levelOf(system), trialSeed(cell, system));
    persona = p.get();
    backend = std::move(p);
  } else {
    auto made = models::makeBackend(o.http);
    if (!made) return Error{made.error()};
    backend = std::move(made).value();
  }
  auto builder = loop::templateVlmPrompt(o.promptsDir, vs);
  if (!builder) return Error{builder.error()};
  loop::VlmRequestBuilder prompt = *builder;
  // Without 2D prompt synthesis the model gets no coordinate of an object from anywhere: not in
  // the prompt, and not in the feedback, corrections and suggestions of later rounds (loop/redact.h).
  auto hidden = std::make_shared<plan::Scene>(withoutMarkers(cell.scene));
  auto hiddenInput = std::make_shared<loop::LoopInput>(input);
  hiddenInput->scene = hidden.get();
  const bool blind = system == "no-2d";
  if (blind)
    prompt = [inner = *builder, hidden, hiddenInput, points = loop::hiddenPoints(cell.scene)](const loop::VlmTurn& turn) {
      loop::VlmTurn t = turn;
      t.input = hiddenInput.get();
      loop::redactTurn(t, points);
      return inner(t);
    };
  loop::LoopCollaborators with;
  with.vlm = backend.get();
  with.vlmPrompt = prompt;
  std::unique_ptr<models::ModelBackend> supervisor;
  if (o.supervisor) {
    auto made = models::makeBackend(*o.supervisor);
    if (!made) return Error{"the supervisor model: " + made.error()};
    supervisor = std::move(made).value();
    auto renderer = loop::templateSupervisorRenderer(o.promptsDir, vs);
    if (!renderer) return Error{renderer.error()};
    with.slm = supervisor.get();
    with.supervisorPrompt = loop::boundTo(*renderer, blind ? *hidden : cell.scene);
  }
  const auto started = std::chrono::steady_clock::now();
  auto outcome = loop::runSupervisionLoop(input, settings, with);
  if (!outcome) return Error{id + ": " + outcome.error()};
  const double wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();

  // Scores of the final plan (the accepted one, or the best round the operator would get).
  json trial = {{"id", id}, {"task", cell.task}, {"seed", cell.seed}, {"system", system}, {"backend", o.backend},
                {"model", backend->model()}, {"persona", persona ? json(o.persona.value_or(PersonaSpec{}).name) : json()},
                {"simulation", persona != nullptr}, {"information", informationLevelName(levelOf(system))},
                {"task_text", cell.truth.taskText}, {"outcome", outcome->outcome}, {"reason", outcome->reason},
                {"iterations", outcome->iterations.size()}, {"masks", cell.world ? o.masks : std::string("authored")},
                {"supervisor", supervisor ? json(supervisor->model()) : json()}};
  double latency = 0;
  long tokens = 0;
  for (const auto& it : outcome->iterations) {
    latency += it.reply.latencyMs;
    tokens += it.reply.usage.promptTokens + it.reply.usage.completionTokens;
  }
  trial["latency_ms"] = latency;
  trial["wall_ms"] = wallMs;
  trial["tokens"] = tokens;
  const auto reference = plan::planFromJson(cell.truth.referencePlan, "the reference plan");
  const auto referenceTokens = stepTokens(*reference, cell.truth.places);
  double exec = 0, rouge = 0;
  bool accepted = false;
  std::vector<std::string> tokensOut;
  plan::Plan finalPlan;
  if (outcome->finalIteration >= 0) {
    const auto& final = outcome->iterations[static_cast<std::size_t>(outcome->finalIteration)];
    exec = executability(final.verification);
    accepted = trialSucceeded(final.verification);
    finalPlan = final.plan;
    tokensOut = stepTokens(final.plan, cell.truth.places);
    rouge = rougeL(tokensOut, referenceTokens);
  } else {
    rouge = rougeL({}, referenceTokens);
  }
  // Success is what the plan does in the true cell (a SIMULATION on the exact shapes), not what
  // the verifier says of it on the perceived scene; an authored case has no exact shapes, so
  // there the verifier's word is all there is, and the trial says so.
  bool success = accepted;
  if (cell.world) {
    const json verdict = truthVerdict(cell, finalPlan, vs);
    success = verdict.value("success", false);
    trial["truth"] = verdict;
    trial["success_source"] = "simulation";
  } else {
    trial["success_source"] = "verifier (an authored case has no exact shapes)";
  }
  trial["miou"] = meanIou(cell.truth.taskObjects(), predictedPositions(outcome->finalPlan));
  trial["rouge_l"] = rouge;
  trial["executability"] = exec;
  trial["success"] = success;
  trial["verifier_accepted"] = accepted;
  trial["agreement"] = success == accepted;
  trial["tokens_plan"] = tokensOut;
  trial["reference_findings"] = cell.referenceCheck["findings"];
  if (persona) {
    json injected = json::array();
    const auto& first = outcome->iterations.empty() ? nullptr : &outcome->iterations.front();
    for (const auto& e : persona->injected()) {
      bool detected = false;
      if (first)
        for (const auto& f : first->verification.findings) detected = detected || plan::findingTypeName(f.type) == e.type;
      injected.push_back({{"type", e.type}, {"kind", e.kind}, {"detected", detected}, {"fixed", e.fixed}});
    }
    trial["injected"] = injected;
    trial["coordinate_fixes"] = persona->coordinateFixes();
    trial["first_findings"] = first ? first->verification.findings.size() : 0;
  }
  // One session folder per trial, as `groundwork plan` writes it.
  json session = loop::sessionJson(*outcome);
  session["task"] = input.task;
  session["scene"] = fs::absolute(input.sceneRef).string();
  session["image"] = input.imageRef.empty() ? "" : fs::absolute(input.imageRef).string();
  session["settings"] = settings.toJson();
  session["evaluation"] = {{"system", system}, {"backend", o.backend}, {"simulation", persona != nullptr},
                           {"truth", fs::absolute(cell.dir + "/truth.json").string()}};
  const std::string sessionDir = o.out + "/sessions/" + id;
  if (auto st = ensureDirectory(sessionDir); !st) return Error{st.error()};
  if (auto st = writeFile(sessionDir + "/session.json", dumpLenient(session, 2) + "\n"); !st) return Error{st.error()};
  trial["session"] = sessionDir + "/session.json";
  return trial;
}

std::string duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  return std::to_string(s / 60) + "m" + (s % 60 < 10 ? "0" : "") + std::to_string(s % 60) + "s";
}

}  // namespace

const std::vector<std::string>& knownSystems() {
  static const std::vector<std::string> systems = {"grounded", "no-2d", "no-slm", "text-llm", "text-vlm", "text-vlm-cot"};
  return systems;
}

std::string paperRowOf(const std::string& system) {
  if (system == "grounded") return "Ours";
  if (system == "no-2d") return "Ours (-2D Prompt)";
  if (system == "no-slm") return "Ours (-SLM)";
  if (system == "text-llm") return "Text-guided LLM";
  if (system == "text-vlm") return "Text-guided VLM";
  if (system == "text-vlm-cot") return "Text-guided VLM (COT)";
  return "";
}

Result<json> runCampaign(const CampaignOptions& o) {
  for (int t : o.tasks)
    if (t < 1 || t > 4) return makeError("eval: tasks are 1, 2, 3 and 4, not " + std::to_string(t));
  for (const auto& s : o.systems)
    if (paperRowOf(s).empty()) return makeError("eval: unknown system '" + s + "'");
  if (o.trials < 1) return makeError("eval: at least one trial per task");
  if (o.shards < 1 || o.shard < 1 || o.shard > o.shards) return makeError("eval: the shard must be K/N with 1 <= K <= N");
  if (o.jobs < 0 || o.jobs > 256) return makeError("eval: the number of jobs must be between 0 (one per core) and 256");
  if (o.masks != "segmenter" && o.masks != "oracle") return makeError("eval: masks are 'segmenter' or 'oracle', not '" + o.masks + "'");
  if (auto st = ensureDirectory(o.out + "/trials"); !st) return Error{st.error()};
  struct Job {
    int task;
    std::uint64_t seed;
    std::string caseDir, id;  // caseDir: an authored case; id: the cell's name in trial ids
  };
  std::vector<Job> jobs;
  long index = 0;
  for (int task : o.tasks)
    for (int t = 0; t < o.trials; ++t, ++index)
      if (index % o.shards == o.shard - 1) {
        const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(t);
        jobs.push_back({task, seed, "", cellId(task, seed)});
      }
  for (std::size_t k = 0; k < o.cases.size(); ++k, ++index)
    if (index % o.shards == o.shard - 1)
      jobs.push_back({0, k, o.cases[k], caseId(o.cases[k])});
  if (jobs.empty() && o.tasks.empty() && o.cases.empty()) return makeError("eval: no tasks and no cases to run");
  const std::size_t total = jobs.size() * o.systems.size();
  std::atomic<std::size_t> nextJob{0};
  std::size_t done = 0, ran = 0;
  std::mutex lock;  // guards done, ran, failure and the progress callback
  std::string failure;
  const auto started = std::chrono::steady_clock::now();
  // One work cell at a time per worker: generate, perceive, then every system's trial on it.
  auto worker = [&]() {
    plan::VerifierSettings vs;  // each worker its own arm model: the IK solver keeps state
    vs.reachable = robot::reachabilityCheck(std::make_shared<robot::ArmModel>(robot::ArmModel::panda()));
    for (std::size_t j = nextJob++; j < jobs.size(); j = nextJob++) {
      {
        std::lock_guard<std::mutex> guard(lock);
        if (!failure.empty()) return;
      }
      std::optional<Cell> cell;
      for (const auto& system : o.systems) {
        const std::string id = jobs[j].id + "_" + system;
        const std::string file = o.out + "/trials/" + id + ".json";
        bool resumed = false;
        if (fs::exists(file)) {
          // A file that does not parse was cut off mid-write and runs again; one that parses
          // but is no trial record stops the campaign with its name.
          auto text = readFile(file);
          const json kept = text ? parseJsonOrDiscarded(*text, file) : json(nullptr);
          // A record written before success meant the truth simulation's verdict (no
          // success_source) runs again too, so one table never mixes the two meanings.
          resumed = text && !kept.is_discarded();
          if (resumed)
            if (auto st = checkTrialRecord(kept, file); !st) {
              std::lock_guard<std::mutex> guard(lock);
              failure = st.error() + " (remove it to run the trial again)";
              return;
            }
          if (resumed && !kept.contains("success_source")) resumed = false;
        }
        Result<json> trial = json();
        if (!resumed) {
          if (!cell) {
            auto prepared = prepareCell(jobs[j].task, jobs[j].seed, jobs[j].caseDir, o, vs);
            if (!prepared) {
              std::lock_guard<std::mutex> guard(lock);
              failure = prepared.error();
              return;
            }
            cell = std::move(prepared).value();
          }
          trial = runTrial(*cell, system, o, vs, id);
          if (trial) {
            if (auto st = writeFile(file, trial->dump(1) + "\n"); !st) trial = Error{st.error()};
          }
        }
        std::lock_guard<std::mutex> guard(lock);
        ++done;
        if (!trial) {
          failure = trial.error();
          return;
        }
        if (resumed) continue;
        ++ran;
        if (o.progress) {
          const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
          const double eta = elapsed / static_cast<double>(ran) * static_cast<double>(total - done);
          o.progress("[" + std::to_string(done) + "/" + std::to_string(total) + "] " + id + ": " +
                     (*trial)["outcome"].get<std::string>() + (trial->value("success", false) ? ", success (truth simulation)" : ", failed (truth simulation)") +
                     "; elapsed " + duration(elapsed) + ", ETA " + duration(eta));
        }
      }
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers = std::min<std::size_t>(jobs.size(), o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : cores);
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (!failure.empty()) return makeError(failure);
  return summariseCampaign(o.out, o.paperTable);
}

}  // namespace gw::eval
