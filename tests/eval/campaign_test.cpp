// A small end-to-end campaign: generated cells perceived and planned by the offline planner for
// the paper's four tasks, the ablation rows, resume, shards and their merge, a persona (a
// simulated planner) whose injected errors the verifier catches, and the openai backend against a
// local OpenAI-compatible server.
#include "core/numbers.h"
#include "eval/campaign.h"
#include "loop/redact.h"
#include "plan/scene.h"
#include "support/scratch.h"
#include "support/scripted_server.h"
#include "support/test_main.h"
#include "worldgen/cell.h"

#include <QtTest/QtTest>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace campaign_test {

namespace fs = std::filesystem;
using namespace gw;
using nlohmann::json;

namespace {

std::string scratch(const std::string& name) {
  const fs::path dir = fs::path(gw::test::scratchDir()) / name;
  fs::remove_all(dir);
  return dir.string();
}

std::string paperTable() { return std::string(GW_DATA_DIR) + "/../paper/table.json"; }

std::size_t trialFiles(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "trials")) n += e.path().extension() == ".json";
  return n;
}

}  // namespace

class CampaignTest : public QObject {
  Q_OBJECT

 private slots:
  void the_offline_planner_completes_all_four_tasks_and_the_ablation_without_2d_fails() {
    eval::CampaignOptions o;
    o.tasks = {1, 2, 3, 4};
    o.trials = 2;
    o.systems = {"grounded", "no-2d", "no-slm"};
    o.masks = "oracle";  // the segmenter's own mistakes are another test's subject
    o.out = scratch("offline");
    o.paperTable = paperTable();
    std::vector<std::string> lines;
    o.progress = [&](const std::string& l) { lines.push_back(l); };
    auto results = eval::runCampaign(o);
    QVERIFY2(results.ok(), results.error().c_str());
    QCOMPARE((*results)["trials"].size(), std::size_t(24));
    QCOMPARE(lines.size(), std::size_t(24));
    QVERIFY(lines.back().find("ETA") != std::string::npos);
    for (int task = 1; task <= 4; ++task) {
      const std::string key = "task" + std::to_string(task);
      const json& grounded = (*results)["table"]["grounded"][key];
      // Task 4: the offline planner knows only axis-aligned extents, so it cannot lay the
      // headphone's ear cups along the hand; one laid across the palm tips off it onto the table
      // in the simulation, and the verifier, seeing the far cup over the table, refuses the plan
      // too (checked below: on Task 4 the two always agree).
      if (task != 4) QVERIFY2(grounded["tsr"].get<double>() == 1.0, (*results)["table"].dump().c_str());
      QCOMPARE(grounded["executability"].get<double>(), 1.0);
      QVERIFY(grounded["rouge_l"].get<double>() > 0.9);  // the reference turns the headphone to the hook; the planner does not
      QVERIFY(grounded["miou"].get<double>() > 0.3);
      QCOMPARE((*results)["table"]["no-2d"][key]["tsr"].get<double>(), 0.0);
      QCOMPARE((*results)["table"]["no-slm"][key]["tsr"].get<double>(), grounded["tsr"].get<double>());
    }
    for (const auto& t : (*results)["trials"]) {
      QVERIFY(t["model"].get<std::string>().find("not a model") != std::string::npos);
      // Success is the truth simulation's; the verifier's verdict and the agreement stand beside it.
      QCOMPARE(t["success_source"].get<std::string>(), std::string("simulation"));
      QVERIFY(t["truth"]["simulation"].get<std::string>().find("SIMULATION") != std::string::npos);
      QCOMPARE(t["agreement"].get<bool>(), t["success"].get<bool>() == t["verifier_accepted"].get<bool>());
      QCOMPARE(t["masks"].get<std::string>(), std::string("oracle"));
      QVERIFY(fs::exists(t["session"].get<std::string>()));
      QVERIFY(t["reference_findings"].empty());
      if (t["task"].get<int>() == 4 && t["system"].get<std::string>() == "grounded")
        QVERIFY2(t["agreement"].get<bool>(), t.dump().c_str());
    }
    // The ablation without 2D prompt synthesis ends at once: the planner names what it cannot read.
    const json& blind = (*results)["trials"][1];
    QCOMPARE(blind["system"].get<std::string>(), std::string("no-2d"));
    QCOMPARE(blind["iterations"].get<int>(), 1);
    const json& soundness = (*results)["verifier"]["soundness"];
    QCOMPARE(soundness["trials"].get<int>(), 24);
    QVERIFY(soundness.contains("accepted_but_failed") && soundness.contains("refused_but_would_succeed"));
    std::ifstream table(o.out + "/table.md");
    const std::string md((std::istreambuf_iterator<char>(table)), std::istreambuf_iterator<char>());
    QVERIFY(md.find("| grounded (measured, offline) |") != std::string::npos);
    QVERIFY(md.find("TSR is task success in the true cell: a SIMULATION") != std::string::npos);
    QVERIFY(md.find("Verifier against the truth simulation") != std::string::npos);
    if (fs::exists(paperTable())) QVERIFY(md.find("Ours (reported by the paper)") != std::string::npos);
    QVERIFY(fs::exists(o.out + "/results.json"));
    QVERIFY(fs::file_size(o.out + "/table.png") > 1000);

    // A rerun into the same folder runs nothing again.
    const auto before = fs::last_write_time(fs::path(o.out) / "trials" / "task1_seed1_grounded.json");
    lines.clear();
    auto again = eval::runCampaign(o);
    QVERIFY(again.ok());
    QVERIFY(lines.empty());
    QCOMPARE(fs::last_write_time(fs::path(o.out) / "trials" / "task1_seed1_grounded.json"), before);
    QCOMPARE((*again)["table"], (*results)["table"]);
  }

  void two_shards_merge_into_the_whole_campaign() {
    eval::CampaignOptions o;
    o.tasks = {1, 4};
    o.trials = 2;
    o.systems = {"grounded"};
    o.seed = 40;
    o.jobs = 1;
    std::vector<std::string> dirs;
    for (int k = 1; k <= 2; ++k) {
      o.shard = k;
      o.shards = 2;
      o.out = scratch("shard" + std::to_string(k));
      QVERIFY(eval::runCampaign(o).ok());
      QCOMPARE(trialFiles(o.out), std::size_t(2));
      dirs.push_back(o.out);
    }
    auto merged = eval::mergeCampaigns(dirs, scratch("merged"), "");
    QVERIFY2(merged.ok(), merged.error().c_str());
    QCOMPARE((*merged)["trials"].size(), std::size_t(4));
    // The same campaign in one go, two cells at a time, gives the same table.
    o.shard = o.shards = 1;
    o.jobs = 2;
    o.out = scratch("whole");
    auto whole = eval::runCampaign(o);
    QVERIFY(whole.ok());
    QCOMPARE((*whole)["table"], (*merged)["table"]);
    QCOMPARE((*merged)["table"]["grounded"]["task1"]["n"].get<int>(), 2);
    QVERIFY(!eval::mergeCampaigns({scratch("not_there")}, scratch("merged2"), "").ok());
  }

  void the_verifier_catches_every_error_a_persona_injects_and_the_output_says_simulation() {
    eval::CampaignOptions o;
    o.tasks = {1, 2, 3, 4};
    o.trials = 4;
    o.systems = {"grounded", "no-slm"};
    o.backend = "persona";
    eval::PersonaSpec persona;
    persona.name = "always-wrong";
    persona.errors = {{"parameter", 1.0 / 3}, {"logic", 1.0 / 3}, {"constraint", 1.0 / 3}};  // one in every plan
    persona.fixProbability = 1.0;
    o.persona = persona;
    o.masks = "oracle";
    o.out = scratch("persona");
    auto results = eval::runCampaign(o);
    QVERIFY2(results.ok(), results.error().c_str());
    const json& v = (*results)["verifier"];
    for (const char* type : {"parameter", "logic", "constraint"}) QCOMPARE(v["recall"][type].get<double>(), 1.0);
    QCOMPARE(v["false_alarm_rate"].get<double>(), 0.0);
    QVERIFY((*results)["simulation"].get<bool>());
    for (int task = 1; task <= 4; ++task) {
      const std::string key = "task" + std::to_string(task);
      QVERIFY((*results)["table"]["grounded"][key]["tsr"].get<double>() > 0.0);
    }
    // One shot keeps every error: the verifier accepts none of those plans (the truth may still
    // let a plan with, say, a too-firm grip hang the headphone).
    for (const auto& t : (*results)["trials"])
      if (t["system"] == "no-slm") QVERIFY2(!t["verifier_accepted"].get<bool>(), t.dump().c_str());
    std::ifstream table(o.out + "/table.md");
    const std::string md((std::istreambuf_iterator<char>(table)), std::istreambuf_iterator<char>());
    QVERIFY(md.find("SIMULATION") != std::string::npos);
    for (const auto& t : (*results)["trials"]) QVERIFY(t["model"].get<std::string>().find("SIMULATION") != std::string::npos);
  }

  void the_openai_backend_runs_against_a_local_server() {
    // The server answers every call with the reference plan of the cell the campaign generates.
    const auto cell = worldgen::makeWorkCell(1, 7);
    const json completion = {{"id", "chatcmpl-1"}, {"object", "chat.completion"}, {"model", "local-test"},
                             {"choices", {{{"index", 0}, {"finish_reason", "stop"},
                                           {"message", {{"role", "assistant"}, {"content", cell.referencePlan.dump()}}}}}},
                             {"usage", {{"prompt_tokens", 100}, {"completion_tokens", 50}, {"total_tokens", 150}}}};
    test::ScriptedServer server;
    QVERIFY(server.listening());
    test::ScriptedReply reply;
    reply.headers = {{"Content-Type", "application/json"}};
    reply.body = completion.dump();
    server.setFallback(reply);
    eval::CampaignOptions o;
    o.tasks = {1};
    o.seed = 7;
    o.systems = {"grounded"};
    o.backend = "openai";
    o.http.kind = "openai";
    o.http.baseUrl = server.baseUrl() + "/v1";
    o.http.model = "local-test";
    o.http.apiKey = "test-key";
    o.http.timeoutS = 20;
    o.out = scratch("openai");
    auto results = eval::runCampaign(o);
    QVERIFY2(results.ok(), results.error().c_str());
    const json& trial = (*results)["trials"][0];
    QCOMPARE(trial["backend"].get<std::string>(), std::string("openai"));
    QVERIFY2(trial["success"].get<bool>(), trial.dump().c_str());
    QCOMPARE(trial["tokens"].get<int>(), 150);
    QVERIFY(server.requestCount() >= 1);
    const auto body = json::parse(server.requests().front().body);
    QVERIFY(body.dump().find("image_url") != std::string::npos);  // the annotated image went along

    // The same fixed plan on other cells releases the headphone where no hook is: the truth
    // simulation scores no success there, whatever the verifier made of it.
    o.seed = 8;
    o.trials = 3;
    o.out = scratch("openai_fixed");
    auto fixed = eval::runCampaign(o);
    QVERIFY2(fixed.ok(), fixed.error().c_str());
    for (const auto& t : (*fixed)["trials"]) {
      QVERIFY2(!t["success"].get<bool>(), t.dump().c_str());
      QVERIFY(t["truth"]["reason"].get<std::string>().find("goal not reached") != std::string::npos ||
              t["truth"].contains("collision"));
    }
  }

  void no_request_of_the_no_2d_row_carries_a_hidden_coordinate() {
    // A model that answers every call with a plan whose release misses the hook: the verifier's
    // feedback would point at the hook's coordinates; the no-2D row must get names instead.
    const auto cell = worldgen::makeWorkCell(1, 21);
    json wrong = cell.referencePlan;
    for (auto& step : wrong["task_steps"]) {
      std::string a = step["action"].get<std::string>();
      if (a.rfind("move_to(", 0) == 0 && step["step_id"].get<int>() > 4) step["action"] = "move_to([0.300, 0.300, 0.400])";
    }
    const json completion = {{"id", "chatcmpl-2"}, {"object", "chat.completion"}, {"model", "local-test"},
                             {"choices", {{{"index", 0}, {"finish_reason", "stop"},
                                           {"message", {{"role", "assistant"}, {"content", wrong.dump()}}}}}},
                             {"usage", {{"prompt_tokens", 10}, {"completion_tokens", 5}, {"total_tokens", 15}}}};
    test::ScriptedServer server;
    test::ScriptedReply reply;
    reply.headers = {{"Content-Type", "application/json"}};
    reply.body = completion.dump();
    server.setFallback(reply);
    eval::CampaignOptions o;
    o.tasks = {1};
    o.seed = 21;
    o.trials = 2;
    o.systems = {"no-2d", "grounded"};
    o.backend = "openai";
    o.http.kind = "openai";
    o.http.baseUrl = server.baseUrl() + "/v1";
    o.http.model = "local-test";
    o.http.apiKey = "test-key";
    o.http.timeoutS = 20;
    o.jobs = 1;
    o.out = scratch("blind");
    auto results = eval::runCampaign(o);
    QVERIFY2(results.ok(), results.error().c_str());
    // Every coordinate the perceived scenes would give away, as the prompts and findings print them.
    std::vector<std::string> secrets;
    for (std::uint64_t seed : {21u, 22u}) {
      const std::string sceneFile = o.out + "/cells/task1_seed" + std::to_string(seed) + "/perceived/scene.json";
      auto scene = plan::loadScene(sceneFile);
      QVERIFY2(scene.ok(), scene.error().c_str());
      for (const auto& p : loop::hiddenPoints(*scene))
        for (int d : {2, 3}) {
          auto f = [&](double v) { return formatFixed(std::fabs(v) < 0.5 * std::pow(10.0, -d) ? 0.0 : v, d); };
          secrets.push_back(f(p.point.x()) + ", " + f(p.point.y()));
        }
    }
    std::size_t blindRequests = 0, seeingLeaks = 0;
    for (const auto& r : server.requests()) {
      const std::string body = r.body;
      const bool blind = body.find("image pixel") == std::string::npos;
      bool leaks = false;
      for (const auto& secret : secrets) leaks = leaks || body.find(secret) != std::string::npos;
      if (blind) {
        ++blindRequests;
        QVERIFY2(!leaks, body.substr(0, 4000).c_str());
      } else {
        seeingLeaks += leaks;
      }
    }
    QVERIFY(blindRequests >= 4);  // feedback rounds happened
    QVERIFY(seeingLeaks > 0);     // the check can fail: the grounded row's requests do carry them
  }
};

GW_TEST_GUILESS_MAIN(CampaignTest)

}  // namespace campaign_test

#include "campaign_test.moc"
