// `groundwork eval`: the paper's four tasks on generated work cells, per system (row) and backend,
// scored with mIoU, ROUGE-L, Executability and TSR -> DIR/results.json, DIR/table.md, one session
// folder per trial; `groundwork eval merge DIR... --out DIR` joins the shards of one campaign.
#include "commands/backend_options.h"
#include "core/json_limits.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/locations.h"
#include "core/numbers.h"
#include "eval/authored_case.h"
#include "eval/campaign.h"

#include <QCommandLineParser>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace gw::app {

namespace {

std::vector<std::string> commaList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string paperTable(const QCommandLineParser& p) {
  if (p.isSet("paper")) return opt(p, "paper");
  if (const char* env = std::getenv("GROUNDWORK_PAPER_TABLE")) return env;
  return paperTableFile();  // the installed copy, else ../shared beside the source tree
}

void progress(const std::string& line) {
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

int printSummary(const nlohmann::json& results, const std::string& out, std::optional<double> wallS = std::nullopt) {
  nlohmann::json summary = {{"results", out + "/results.json"}, {"table", out + "/table.md"},
                            {"trials", results["trials"].size()}, {"table_values", results["table"]},
                            {"simulation", results.value("simulation", false)},
                            {"tsr_source", "SIMULATION: Bullet physics of the final plan on the generator's exact shapes"}};
  if (results.contains("verifier")) summary["verifier"] = results["verifier"];
  if (wallS) summary["wall_s"] = *wallS;
  std::printf("%s\n", dumpLenient(summary, 2).c_str());
  return 0;
}

int runMerge(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({{"out", "The merged folder.", "DIR"}, {"paper", "The paper's table.json.", "FILE"}});
  p.addPositionalArgument("dirs", "Evaluation folders (shards) to merge.", "DIR...");
  // The folders are positional arguments, which parseOrExit refuses: parsed here.
  p.setApplicationDescription("Joins the trial files of evaluation shards and summarises them.");
  p.addHelpOption();
  if (!p.parse(argumentsOf(argc, argv))) return usage(p.errorText().toStdString());
  if (p.isSet("help")) {
    std::printf("%s", p.helpText().toLocal8Bit().constData());
    return 0;
  }
  if (!p.isSet("out")) return usage("--out is required");
  std::vector<std::string> dirs;
  for (const auto& d : p.positionalArguments()) dirs.push_back(d.toStdString());
  if (dirs.empty()) return usage("name at least one evaluation folder to merge");
  auto merged = eval::mergeCampaigns(dirs, opt(p, "out"), paperTable(p));
  if (!merged) return fail(merged.error());
  return printSummary(*merged, opt(p, "out"));
}

ModelOptions evalModelOptions() {
  ModelOptions m;
  m.role = "the planner";
  m.kinds = "offline (default), persona, openai, ollama or replay.";
  m.defaultKind = "offline";
  m.record = false;
  return m;
}

}  // namespace

int runEval(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "merge") return runMerge(argc - 1, argv + 1);
  QCommandLineParser p;
  p.addOptions({
      {"tasks", "The paper's tasks to run (default 1,2,3,4).", "LIST", "1,2,3,4"},
      {"trials", "Trials (work cells) per task (default 1).", "N", "1"},
      {"systems", "Rows: grounded, no-2d, no-slm, text-llm, text-vlm, text-vlm-cot (default grounded).", "LIST", "grounded"},
      {"persona", "Persona JSON for --backend persona (a SIMULATED planner).", "FILE"},
      {"seed", "Trial t of a task uses the work cell seeded S + t (default 1).", "S", "1"},
      {"shard", "Run only shard K of N (cells k with k mod N = K - 1).", "K/N", "1/1"},
      {"noise", "Depth noise of the generated cells: none (default) or kinect.", "none|kinect", "none"},
      {"prompts", "Folder whose templates override the built-in prompts/.", "DIR"},
      {"jobs", "Work cells generated and run at once (default 0: one per core).", "N", "0"},
      {"paper", "The paper's table.json (default: the installed copy, or ../shared/paper/table.json beside the source tree).", "FILE"},
      {"out", "Output folder (a rerun into it resumes).", "DIR"},
      {"cases", "Also run the evaluation cases authored in the workbench in DIR (File > Save as evaluation "
                "case); without --tasks, only those.", "DIR"},
      {"masks", "How the cells are perceived: segmenter (default: the built-in tabletop segmenter on the rendered "
                "frame, objects named by best mask overlap with the generator's labels) or oracle (the generator's "
                "exact masks).", "segmenter|oracle", "segmenter"},
  });
  addModelOptions(p, evalModelOptions());
  addModelOptions(p, supervisorModelOptions());
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Evaluates planners on the paper's four tasks with exact ground truth: "
                              "DIR/results.json, DIR/table.md, DIR/sessions/. 'eval merge DIR... --out DIR' joins shards."))
    return *code;
  if (!p.isSet("out")) return usage("--out is required");
  eval::CampaignOptions o;
  o.out = opt(p, "out");
  o.tasks.clear();
  for (const auto& t : commaList(opt(p, "tasks"))) {
    auto n = parseInteger(t);
    if (!n || *n < 1 || *n > 4) return usage("--tasks: a list of 1, 2, 3, 4, not '" + t + "'");
    o.tasks.push_back(static_cast<int>(*n));
  }
  for (const auto& dir : p.values("cases")) {
    auto found = eval::findAuthoredCases(dir.toStdString());
    if (!found) return fail(found.error());
    o.cases.insert(o.cases.end(), found->begin(), found->end());
  }
  if (!o.cases.empty() && !p.isSet("tasks")) o.tasks.clear();
  if (o.tasks.empty() && o.cases.empty()) return usage("--tasks: name at least one task");
  auto trials = parseInteger(opt(p, "trials"));
  if (!trials || *trials < 1 || *trials > 100000) return usage("--trials: a whole number in [1, 100000]");
  o.trials = static_cast<int>(*trials);
  o.systems = commaList(opt(p, "systems"));
  if (o.systems.empty()) return usage("--systems: name at least one system");
  for (const auto& s : o.systems)
    if (eval::paperRowOf(s).empty()) return usage("--systems: unknown system '" + s + "' (grounded, no-2d, no-slm, text-llm, text-vlm, text-vlm-cot)");
  o.backend = opt(p, "backend");
  if (o.backend == "persona") {
    if (p.isSet("persona")) {
      auto persona = eval::loadPersona(opt(p, "persona"));
      if (!persona) return fail(persona.error());
      o.persona = *persona;
    } else {
      o.persona = eval::PersonaSpec{};
    }
  } else if (p.isSet("persona")) {
    return usage("--persona needs --backend persona");
  } else if (o.backend != "offline") {
    if (o.backend != "openai" && o.backend != "ollama" && o.backend != "replay")
      return usage("--backend: offline, persona, openai, ollama or replay, not '" + o.backend + "'");
    auto http = modelConfig(p, evalModelOptions());
    if (!http) return usage(http.error());
    o.http = *http;
  }
  auto seed = parseInteger(opt(p, "seed"));
  if (!seed || *seed < 0) return usage("--seed: a whole number of at least 0");
  o.seed = static_cast<std::uint64_t>(*seed);
  const auto shard = opt(p, "shard");
  const auto slash = shard.find('/');
  auto k = parseInteger(shard.substr(0, slash)), n = slash == std::string::npos ? std::nullopt : parseInteger(shard.substr(slash + 1));
  if (!k || !n || *n < 1 || *k < 1 || *k > *n) return usage("--shard: K/N with 1 <= K <= N, not '" + shard + "'");
  o.shard = static_cast<int>(*k);
  o.shards = static_cast<int>(*n);
  const auto noise = opt(p, "noise");
  if (noise != "none" && noise != "kinect") return usage("--noise: none or kinect, not '" + noise + "'");
  o.kinectNoise = noise == "kinect";
  o.promptsDir = opt(p, "prompts");
  auto jobs = parseInteger(opt(p, "jobs"));
  if (!jobs || *jobs < 0 || *jobs > 256) return usage("--jobs: a whole number in [0, 256]");
  o.jobs = static_cast<int>(*jobs);
  o.masks = opt(p, "masks");
  if (o.masks != "segmenter" && o.masks != "oracle") return usage("--masks: segmenter or oracle, not '" + o.masks + "'");
  auto supervisor = supervisorConfig(p);
  if (!supervisor) return usage(supervisor.error());
  o.supervisor = *supervisor;
  o.paperTable = paperTable(p);
  o.progress = progress;
  const auto started = std::chrono::steady_clock::now();
  auto results = eval::runCampaign(o);
  if (!results) return fail(results.error());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::fprintf(stderr, "eval: %zu trials in %s s wall time (physics included)\n", (*results)["trials"].size(),
               formatFixed(wall, 1).c_str());
  return printSummary(*results, o.out, wall);
}

}  // namespace gw::app
