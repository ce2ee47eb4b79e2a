// results.json and table.md from a campaign's trial files, and the merge of shards.
#include "eval/campaign.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/numbers.h"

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
    if (j.is_discarded() || !j.is_object() || !j.contains("system") || !j.contains("task"))
      return makeError(f.string() + ": not a trial record");
    trials.push_back(std::move(j));
  }
  return trials;
}

std::string cell(double v) { return formatFixed(v, 3); }

std::string paperCell(const json& row, const std::string& task, const char* metric) {
  if (!row.is_object() || !row.contains(task)) return "";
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
  if (results.contains("verifier")) {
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
    if (!cv::imwrite(path, img)) return makeError(path + ": could not write the table image");
  } catch (const cv::Exception& e) {
    return makeError(path + ": could not write the table image: " + e.what());
  }
  return {};
}

}  // namespace

Result<json> summariseCampaign(const std::string& dir, const std::string& paperTable) {
  auto trials = readTrials(dir);
  if (!trials) return Error{trials.error()};
  std::map<std::string, std::map<int, Sums>> sums;
  std::map<std::string, int> injected, detected;
  int fixedCount = 0, injectedCount = 0, accepted = 0, acceptIterations = 0;
  std::map<std::string, bool> cleanReference;  // per cell
  bool simulated = false;
  std::string backend, model;
  for (const auto& t : *trials) {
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
    }
  }
  return summariseCampaign(out, paperTable);
}

}  // namespace gw::eval
