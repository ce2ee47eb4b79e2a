// results.json and table.md from a campaign's trial files, and the merge of shards.
#include "eval/campaign.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/numbers.h"
#include "physics/truth_simulation.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <map>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;

namespace gw::eval {

namespace {

struct Sums {
  double miou = 0, rouge = 0, exec = 0, success = 0;
  int n = 0;
};

Status fieldError(const std::string& origin, const std::string& field, const char* expected) {
  return makeError(origin + ": not a trial record: '" + field + "' must be " + expected);
}

Result<std::vector<json>> readTrials(const std::string& dir) {
  std::vector<json> trials;
  const fs::path folder = fs::path(dir) / "trials";
  if (!fs::is_directory(folder)) return makeError(dir + ": no trials/ folder (not an evaluation folder)");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    auto text = readFile(f.string());
    if (!text) return Error{text.error()};
    json j = parseJsonOrDiscarded(*text, f.string());
    if (j.is_discarded()) return makeError(f.string() + ": not a trial record: not valid JSON");
    if (auto st = checkTrialRecord(j, f.string()); !st) return Error{st.error()};
    trials.push_back(std::move(j));
  }
  return trials;
}

std::string cell(double v) { return formatFixed(v, 3); }

std::string paperCell(const json& row, const std::string& task, const char* metric) {
  if (!row.is_object() || !row.contains(task) || !row[task].is_object()) return "";
  const json v = row[task].value(metric, json());
  return v.is_number() ? formatFixed(v.get<double>(), 3) : "--";
}

std::string tableMarkdown(const json& results, const json& paper, bool simulated, const std::string& backend,
                          const std::string& model) {
  static const char* metrics[] = {"miou", "rouge_l", "executability", "tsr"};
  std::string md = "# Groundwork evaluation\n\n";
  if (simulated)
    md += "**SIMULATION: these rows come from a persona (a simulated planner that injects errors into the "
          "reference plan), not from any model. They measure the verifier and the loop, not a VLM.**\n\n";
  md += "Backend: " + backend + (model.empty() ? std::string() : " (" + model + ")") +
        ". Rows marked \"reported by the paper\" are Tang et al.'s published numbers on their robot, for "
        "comparison; they are not Groundwork's measurements.\n\n";
  std::set<int> tasks;
  for (const auto& [system, byTask] : results["table"].items())
    for (const auto& [task, v] : byTask.items()) tasks.insert(std::stoi(task.substr(4)));
  md += "| System |";
  std::string rule = "|---|";
  for (int t : tasks) {
    const std::string T = t == 0 ? std::string("Authored") : "T" + std::to_string(t);  // task 0: authored cases
    md += " " + T + " mIoU | " + T + " ROUGE-L | " + T + " Exec. | " + T + " TSR |";
    rule += "---|---|---|---|";
  }
  md += "\n" + rule + "\n";
  for (const auto& [system, byTask] : results["table"].items()) {
    const std::string label = system + (simulated ? " (SIMULATION: persona)" : " (measured, " + backend + ")");
    md += "| " + label + " |";
    for (int t : tasks) {
      const std::string key = "task" + std::to_string(t);
      for (const char* m : metrics) md += " " + (byTask.contains(key) ? cell(byTask[key][m].get<double>()) : std::string()) + " |";
    }
    md += "\n";
    const std::string row = paperRowOf(system);
    if (paper.is_object() && paper.contains("rows") && paper["rows"].contains(row)) {
      md += "| " + row + " (reported by the paper) |";
      for (int t : tasks)
        for (const char* m : metrics) md += " " + paperCell(paper["rows"][row], "task" + std::to_string(t), m) + " |";
      md += "\n";
    }
  }
  if (tasks.count(0))
    md += "\nAuthored: the cases authored in the workbench (`eval --cases`), scored against the perception and "
          "the reference plan the operator accepted, not against an exact ground truth.\n";
  md += "\nTrials per cell: see results.json (`n`). mIoU: 1 cm voxels, localisation error under 0.2 of the object's size "
        "(pipeline/eval/metrics.h). The offline backend is the built-in rule-based planner, not a model.\n";
  md += "\nTSR is task success in the true cell: a SIMULATION of the final plan with Bullet physics on the generator's exact "
        "shapes (pipeline/physics), the gripper moved along the plan, grasps decided by what lies between the fingers, the "
        "released object left to settle for 2 s; a trial succeeds when nothing collides on the way and the goal holds where "
        "things come to rest. It is independent of the verifier, whose verdict each trial records as `verifier_accepted`.\n";
  const std::string masks = results.value("masks", "");
  if (masks == "segmenter")
    md += "\nPerception: the built-in tabletop segmenter on the rendered frame, as a user's cell would be perceived. The "
          "objects' names come from the best mask overlap with the generator's labels: the one use of the truth before "
          "scoring.\n";
  else if (masks == "oracle")
    md += "\nPerception: the generator's exact masks (`--masks oracle`), not a segmenter.\n";
  else if (masks == "mixed")
    md += "\nPerception: the trials mix the built-in segmenter and the generator's exact masks (see each trial's `masks`).\n";
  if (results.contains("verifier") && results["verifier"].contains("soundness")) {
    const json& sound = results["verifier"]["soundness"];
    md += "\n## Verifier against the truth simulation\n\n| System | Trials | Verifier accepted | Accepted but failed | "
          "Refused but would succeed | Agreement |\n|---|---|---|---|---|---|\n";
    for (const auto& [system, r] : sound["by_system"].items())
      md += "| " + system + " | " + std::to_string(r["trials"].get<int>()) + " | " + std::to_string(r["accepted"].get<int>()) +
            " | " + cell(r["accepted_but_failed"].get<double>()) + " | " + cell(r["refused_but_would_succeed"].get<double>()) +
            " | " + cell(r["agreement"].get<double>()) + " |\n";
    md += "\nAccepted but failed: the share of the plans the verifier accepted that fail in the true cell; refused but "
          "would succeed: the share of the plans it did not accept that would succeed there.\n";
  }
  if (results.contains("verifier") && results["verifier"].contains("recall")) {
    const json& v = results["verifier"];
    md += "\n## Verifier and loop against injected errors (SIMULATION)\n\n| Error type | Injected | Recall |\n|---|---|---|\n";
    for (const auto& [type, r] : v["recall"].items())
      md += "| " + type + " | " + std::to_string(v["injected"][type].get<int>()) + " | " + cell(r.get<double>()) + " |\n";
    md += "\nFalse alarms on clean reference plans: " + cell(v["false_alarm_rate"].get<double>()) + " (" +
          std::to_string(v["reference_plans"].get<int>()) + " plans). Corrected when told: " +
          cell(v["correction_rate"].get<double>()) + ". Mean iterations to accept: " +
          cell(v["mean_iterations_to_accept"].get<double>()) + ".\n";
  }
  return md;
}

// The table as a picture coloured like the paper's figure: red below 40 %, yellow to 80 %,
// green from 80 %; the paper's rows in grey italics-free text beneath each of ours.
Status tablePng(const json& results, const json& paper, bool simulated, const std::string& path) {
  static const char* metrics[] = {"miou", "rouge_l", "executability", "tsr"};
  static const char* heads[] = {"mIoU", "ROUGE", "Exec", "TSR"};
  std::vector<std::pair<std::string, const json*>> rows;
  std::deque<json> paperRows;  // rows point into it: a deque never moves its elements
  for (const auto& [system, byTask] : results["table"].items()) {
    rows.emplace_back(system + (simulated ? " (SIMULATION)" : ""), &byTask);
    const std::string row = paperRowOf(system);
    if (paper.is_object() && paper.contains("rows") && paper["rows"].contains(row)) {
      paperRows.push_back(paper["rows"][row]);
      rows.emplace_back(row + " (paper)", &paperRows.back());
    }
  }
  const int labelW = 330, cellW = 70, cellH = 28, tasks = 4;
  cv::Mat img(cellH * (static_cast<int>(rows.size()) + 2), labelW + cellW * 4 * tasks, CV_8UC3, cv::Scalar(255, 255, 255));
  auto text = [&](const std::string& t, int x, int y, double scale = 0.45) {
    cv::putText(img, t, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  };
  for (int t = 0; t < tasks; ++t) {
    text("Task " + std::to_string(t + 1), labelW + t * 4 * cellW + 4, 18, 0.5);
    for (int m = 0; m < 4; ++m) text(heads[m], labelW + (t * 4 + m) * cellW + 6, cellH + 18);
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int y = cellH * (static_cast<int>(r) + 2);
    text(rows[r].first, 4, y + 18);
    for (int t = 0; t < tasks; ++t)
      for (int m = 0; m < 4; ++m) {
        const cv::Rect box(labelW + (t * 4 + m) * cellW, y, cellW - 2, cellH - 2);
        const json& byTask = *rows[r].second;
        const std::string key = "task" + std::to_string(t + 1);
        const json v = byTask.contains(key) ? byTask[key].value(metrics[m], json()) : json();
        if (!v.is_number()) {
          cv::rectangle(img, box, cv::Scalar(225, 225, 225), cv::FILLED);
          text("--", box.x + 24, y + 18);
          continue;
        }
        const double value = v.get<double>();
        const cv::Scalar colour = value < 0.4 ? cv::Scalar(120, 120, 235) : value < 0.8 ? cv::Scalar(110, 225, 245) : cv::Scalar(130, 215, 130);
        cv::rectangle(img, box, colour, cv::FILLED);
        text(formatFixed(value, 2), box.x + 14, y + 18);
      }
  }
  try {
    if (!gw::image::imwrite(path, img)) return makeError(path + ": could not write the table image");
  } catch (const cv::Exception& e) {
    return makeError(path + ": could not write the table image: " + e.what());
  }
  return {};
}

}  // namespace

Status checkTrialRecord(const json& t, const std::string& origin) {
  if (!t.is_object()) return makeError(origin + ": not a trial record: expected a JSON object");
  struct Field {
    const char* name;
    bool required;
    bool (*ok)(const json&);
    const char* expected;
  };
  static const Field fields[] = {
      {"system", true, [](const json& v) { return v.is_string() && !paperRowOf(v.get<std::string>()).empty(); },
       "one of the systems (grounded, no-2d, no-slm, text-llm, text-vlm, text-vlm-cot)"},
      {"task", true, [](const json& v) { return v.is_number_integer() && v.get<long long>() >= 0 && v.get<long long>() <= 4; },
       "a task number from 0 to 4"},
      {"seed", true, [](const json& v) { return v.is_number_unsigned(); }, "a whole number of at least 0"},
      {"success", true, [](const json& v) { return v.is_boolean(); }, "true or false"},
      {"verifier_accepted", false, [](const json& v) { return v.is_boolean(); }, "true or false"},
      {"simulation", false, [](const json& v) { return v.is_boolean(); }, "true or false"},
      {"id", false, [](const json& v) { return v.is_string(); }, "a string"},
      {"backend", false, [](const json& v) { return v.is_string(); }, "a string"},
      {"model", false, [](const json& v) { return v.is_string(); }, "a string"},
      {"masks", false, [](const json& v) { return v.is_string(); }, "a string"},
      {"outcome", false, [](const json& v) { return v.is_string(); }, "a string"},
      {"success_source", false, [](const json& v) { return v.is_string(); }, "a string"},
      {"iterations", false, [](const json& v) { return v.is_number_unsigned(); }, "a whole number of at least 0"},
      {"miou", false, [](const json& v) { return v.is_number(); }, "a number"},
      {"rouge_l", false, [](const json& v) { return v.is_number(); }, "a number"},
      {"executability", false, [](const json& v) { return v.is_number(); }, "a number"},
      {"reference_findings", false, [](const json& v) { return v.is_array(); }, "a list"},
      {"injected", false, [](const json& v) {
         for (const auto& e : v)
           if (!e.is_object() || !e.value("type", json()).is_string() || !e.value("detected", json(false)).is_boolean() ||
               !e.value("fixed", json(false)).is_boolean())
             return false;
         return v.is_array();
       }, "a list of {type, detected, fixed}"},
  };
  for (const auto& f : fields) {
    if (!t.contains(f.name)) {
      if (f.required) return makeError(origin + ": not a trial record: '" + f.name + "' is missing");
      continue;
    }
    if (!f.ok(t[f.name])) return fieldError(origin, f.name, f.expected);
  }
  return {};
}

Result<json> summariseCampaign(const std::string& dir, const std::string& paperTable) {
  auto trials = readTrials(dir);
  if (!trials) return Error{trials.error()};
  std::map<std::string, std::map<int, Sums>> sums;
  std::map<std::string, int> injected, detected;
  int fixedCount = 0, injectedCount = 0, accepted = 0, acceptIterations = 0;
  std::map<std::string, bool> cleanReference;  // per cell
  bool simulated = false;
  std::string backend, model;
  std::set<std::string> masks;
  struct Soundness {
    int trials = 0, accepted = 0, acceptedFailed = 0, refused = 0, refusedWouldSucceed = 0, agree = 0;
  };
  std::map<std::string, Soundness> sound;  // per system; "" for all
  for (const auto& t : *trials) {
    if (t.contains("masks")) masks.insert(t["masks"].get<std::string>());
    if (t.contains("verifier_accepted") && t.value("success_source", "") == "simulation") {
      const bool ok = t["success"].get<bool>(), acceptedByVerifier = t["verifier_accepted"].get<bool>();
      for (const std::string& key : {std::string(), t["system"].get<std::string>()}) {
        Soundness& v = sound[key];
        ++v.trials;
        v.agree += ok == acceptedByVerifier;
        if (acceptedByVerifier) ++v.accepted, v.acceptedFailed += !ok;
        else ++v.refused, v.refusedWouldSucceed += ok;
      }
    }
    Sums& s = sums[t["system"].get<std::string>()][t["task"].get<int>()];
    s.miou += t.value("miou", 0.0), s.rouge += t.value("rouge_l", 0.0), s.exec += t.value("executability", 0.0);
    s.success += t.value("success", false) ? 1 : 0;
    ++s.n;
    simulated = simulated || t.value("simulation", false);
    backend = t.value("backend", backend);
    model = t.value("model", model);
    const std::string cellKey = std::to_string(t["task"].get<int>()) + "/" + std::to_string(t["seed"].get<std::uint64_t>());
    cleanReference[cellKey] = t.value("reference_findings", json::array()).empty();
    if (t.value("outcome", "") == "accepted") ++accepted, acceptIterations += t.value("iterations", 0);
    for (const auto& e : t.value("injected", json::array())) {
      const std::string type = e.value("type", "");
      ++injected[type], ++injectedCount;
      if (e.value("detected", false)) ++detected[type];
      if (e.value("fixed", false)) ++fixedCount;
    }
  }
  json table = json::object();
  for (const auto& [system, byTask] : sums)
    for (const auto& [task, s] : byTask)
      table[system]["task" + std::to_string(task)] = {{"miou", s.miou / s.n}, {"rouge_l", s.rouge / s.n},
                                                      {"executability", s.exec / s.n}, {"tsr", s.success / s.n}, {"n", s.n}};
  json results = {{"trials", *trials}, {"table", table}, {"simulation", simulated}};
  int falseAlarms = 0;
  for (const auto& [key, clean] : cleanReference) falseAlarms += clean ? 0 : 1;
  if (injectedCount > 0) {
    json recall = json::object(), counts = json::object();
    for (const auto& [type, n] : injected) recall[type] = static_cast<double>(detected[type]) / n, counts[type] = n;
    results["verifier"] = {
        {"recall", recall},
        {"injected", counts},
        {"false_alarm_rate", cleanReference.empty() ? 0.0 : static_cast<double>(falseAlarms) / static_cast<double>(cleanReference.size())},
        {"reference_plans", cleanReference.size()},
        {"correction_rate", static_cast<double>(fixedCount) / injectedCount},
        {"mean_iterations_to_accept", accepted ? static_cast<double>(acceptIterations) / accepted : 0.0},
        {"note", "SIMULATION: personas inject errors into reference plans; these figures measure the verifier and the loop"}};
  }
  results["reference_plans_with_findings"] = falseAlarms;
  masks.erase("authored");
  results["masks"] = masks.empty() ? "" : masks.size() == 1 ? *masks.begin() : "mixed";
  if (!sound.empty()) {
    auto rates = [](const Soundness& v) {
      return json{{"trials", v.trials}, {"accepted", v.accepted}, {"refused", v.refused},
                  {"accepted_but_failed", v.accepted ? static_cast<double>(v.acceptedFailed) / v.accepted : 0.0},
                  {"refused_but_would_succeed", v.refused ? static_cast<double>(v.refusedWouldSucceed) / v.refused : 0.0},
                  {"accepted_but_failed_count", v.acceptedFailed}, {"refused_but_would_succeed_count", v.refusedWouldSucceed},
                  {"agreement", v.trials ? static_cast<double>(v.agree) / v.trials : 0.0}};
    };
    json soundness = rates(sound[""]);
    json bySystem = json::object();
    for (const auto& [system, v] : sound)
      if (!system.empty()) bySystem[system] = rates(v);
    soundness["by_system"] = bySystem;
    soundness["note"] = std::string("against the truth simulation (") + physics::kSimulationLabel + ")";
    results["verifier"]["soundness"] = soundness;
  }
  json paper;
  if (!paperTable.empty() && fs::exists(paperTable)) {
    auto text = readFile(paperTable);
    if (text) paper = parseJsonOrDiscarded(*text, paperTable);
    if (paper.is_discarded()) return makeError(paperTable + ": not valid JSON");
  }
  if (auto st = writeFile(dir + "/results.json", dumpLenient(results, 1) + "\n"); !st) return Error{st.error()};
  if (auto st = writeFile(dir + "/table.md", tableMarkdown(results, paper, simulated, backend, model)); !st) return Error{st.error()};
  if (auto st = tablePng(results, paper, simulated, dir + "/table.png"); !st) return Error{st.error()};
  return results;
}

Result<json> mergeCampaigns(const std::vector<std::string>& dirs, const std::string& out, const std::string& paperTable) {
  if (dirs.empty()) return makeError("eval merge: name the folders to merge");
  if (auto st = ensureDirectory(out + "/trials"); !st) return Error{st.error()};
  for (const auto& dir : dirs) {
    const fs::path folder = fs::path(dir) / "trials";
    if (!fs::is_directory(folder)) return makeError(dir + ": no trials/ folder (not an evaluation folder)");
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (entry.path().extension() != ".json") continue;
      const fs::path target = fs::path(out) / "trials" / entry.path().filename();
      if (fs::equivalent(entry.path().parent_path(), target.parent_path())) continue;
      std::error_code ec;
      fs::copy_file(entry.path(), target, fs::copy_options::overwrite_existing, ec);
      if (ec) return makeError(target.string() + ": could not copy the trial: " + ec.message());
      // The trial's session folder comes along, so the merged folder stands on its own.
      const fs::path session = fs::path(dir) / "sessions" / entry.path().stem();
      if (fs::is_directory(session)) {
        const fs::path to = fs::path(out) / "sessions" / entry.path().stem();
        fs::create_directories(to, ec);
        if (!ec) fs::copy(session, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
        if (ec) return makeError(to.string() + ": could not copy the trial's session: " + ec.message());
      }
    }
  }
  return summariseCampaign(out, paperTable);
}

}  // namespace gw::eval
