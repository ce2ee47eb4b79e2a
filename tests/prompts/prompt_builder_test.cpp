// The prompt builder: a hand-written scene.json (the shape `groundwork perceive` writes) fills
// the shipped templates with the task, every marker's 3D position, the constraints, history,
// feedback and region of interest; the request carries image and schema. The scene is the
// verifier's own (plan::Scene, whose parsing tests/plan/obstacles_test checks), so the prompt
// states what the plan is checked against.
#include "core/files.h"
#include "models/offline_planner.h"
#include "plan/scene.h"
#include "prompts/prompt_builder.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace prompt_builder_test {

using nlohmann::json;

namespace {

const std::string kScene = std::string(GW_SOURCE_DIR) + "/tests/models/data/tabletop_scene.json";

gw::prompts::PromptLibrary builtin() { return gw::prompts::PromptLibrary({std::string(GW_SOURCE_DIR) + "/prompts"}); }

const gw::plan::Scene& tabletop() {
  static const gw::plan::Scene scene = gw::plan::loadScene(kScene, false).value();
  return scene;
}

gw::prompts::VlmPromptInputs inputs(const std::string& strategy = "direct") {
  gw::prompts::VlmPromptInputs in;
  in.strategy = strategy;
  in.task = "put the mug on the plate";
  in.scene = &tabletop();
  in.images.push_back({"image/png", "\x89PNG fake bytes"});
  return in;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

class PromptBuilderTest : public QObject {
  Q_OBJECT

 private slots:
  void reads_the_scene_that_perceive_writes();
  void the_limits_stated_are_the_verifiers();
  void direct_prompt_states_task_markers_and_constraints();
  void feedback_appears_only_when_given();
  void iterative_prompt_shows_history_and_region_of_interest();
  void supervisor_prompt_shows_the_plan_and_earlier_feedback();
  void an_empty_scene_says_so();
  void an_object_without_a_marker_is_named_but_not_offered();
  void refuses_unknown_strategies_and_empty_tasks();
  void a_built_request_drives_the_offline_planner_end_to_end();
};

void PromptBuilderTest::reads_the_scene_that_perceive_writes() {
  auto scene = gw::plan::loadScene(kScene, false);
  QVERIFY2(scene.ok(), scene.error().c_str());
  QCOMPARE(scene->objects.size(), std::size_t(4));
  QCOMPARE(scene->width, 640);
  QCOMPARE(scene->objects[2].name, std::string("wine_glass"));
  QVERIFY(scene->objects[2].fragile);
  QVERIFY(!scene->objects[2].extent);
  QVERIFY(scene->objects[0].extent);
  QVERIFY(scene->objects[1].marker.isApprox(Eigen::Vector3d(0.55, 0.35, 0.01)));
  QCOMPARE(scene->objects[0].confidence, 0.91);
  QVERIFY(scene->tablePlane.has_value());
}

void PromptBuilderTest::the_limits_stated_are_the_verifiers() {
  auto in = inputs();
  in.limits.maxForceN = 12;
  in.limits.fragileForceN = 2.5;
  in.limits.obstacleClearance = 0.04;
  in.limits.safeZone = {{0.1, -0.5, 0}, {0.9, 0.5, 0.8}};
  auto request = gw::prompts::buildVlmRequest(builtin(), in);
  QVERIFY2(request.ok(), request.error().c_str());
  const std::string& u = request->user;
  QVERIFY2(has(u, "grip force at most 12 N, and at most 2.5 N on a fragile object"), u.c_str());
  QVERIFY(has(u, "keep at least 0.04 m from obstacles"));
  QVERIFY(has(u, "x in [0.1, 0.9], y in [-0.5, 0.5], z in [0, 0.8]"));
  QCOMPARE(request->context["constraints"]["safe_zone"]["max"], json({0.9, 0.5, 0.8}));
}

void PromptBuilderTest::direct_prompt_states_task_markers_and_constraints() {
  auto request = gw::prompts::buildVlmRequest(builtin(), inputs());
  QVERIFY2(request.ok(), request.error().c_str());
  const std::string& u = request->user;
  QVERIFY(has(request->system, "robot base frame"));
  QVERIFY(has(u, "Task: put the mug on the plate"));
  // The measured extent is stated: the offline planner plans with it, so every backend reads it.
  QVERIFY2(has(u, "- mug at [0.410, 0.120, 0.030], image pixel [212, 296], measurement confidence 0.91, measured extent "
                  "from [0.370, 0.080, 0.000] to [0.450, 0.160, 0.100]\n"), u.c_str());
  QVERIFY(has(u, "- wine_glass at [0.600, 0.000, 0.080], image pixel [300, 262], measurement confidence 0.66, FRAGILE\n"));
  QVERIFY(has(u, "- hook at [0.700, 0.600, 0.400]"));
  QVERIFY(has(u, "The table surface is at z = 0.000 m."));
  QVERIFY(has(u, "grip force at most 10 N, and at most 5 N on a fragile object"));
  QVERIFY(has(u, "keep at least 0.1 m from obstacles"));
  QVERIFY(has(u, "x in [0, 1], y in [0, 1], z in [0, 1]"));
  for (const char* action : {"move_to([x, y, z])", "grasp('name')", "release()", "rotate(angle)"}) QVERIFY(has(u, action));
  QVERIFY(!has(u, "{{"));
  QVERIFY(!has(u, "supervisor"));
  QCOMPARE(request->schemaName, std::string("vlm_direct"));
  QCOMPARE(request->responseSchema["title"].get<std::string>(), std::string("VLM plan (direct strategy)"));
  QCOMPARE(request->images.size(), std::size_t(1));
  QCOMPARE(request->context["kind"].get<std::string>(), std::string("vlm"));
  QCOMPARE(request->context["objects"][0]["position"], json({0.41, 0.12, 0.03}));
  QCOMPARE(request->maxTokens, 2048);
}

void PromptBuilderTest::feedback_appears_only_when_given() {
  auto in = inputs();
  in.feedback = "Step 3 grasps before reaching the mug; move down to z = 0.03 first.";
  auto request = gw::prompts::buildVlmRequest(builtin(), in);
  QVERIFY2(request.ok(), request.error().c_str());
  QVERIFY(has(request->user, "The supervisor checked your previous plan and says:\n" + in.feedback + "\n"));
}

void PromptBuilderTest::iterative_prompt_shows_history_and_region_of_interest() {
  auto in = inputs("iterative");
  in.iteration = 3;
  in.history = {{1, R"({"task_steps":[]})", "The plan is empty.", 0.2}, {2, R"({"task_steps":[1]})", "", -1}};
  in.feedback = "Add the release step.";
  gw::prompts::RegionOfInterest roi;
  roi.centerPx = {400, 310};
  roi.radiusPx = 25;
  roi.measured = true;
  roi.pointBase = {0.551, -0.149, 0.012};
  roi.confidence = 0.8;
  in.roi = roi;
  auto request = gw::prompts::buildVlmRequest(builtin(), in);
  QVERIFY2(request.ok(), request.error().c_str());
  const std::string& u = request->user;
  QVERIFY(has(u, "Round 3. Task: put the mug on the plate"));
  QVERIFY(has(u, "Round 1, your plan:\n{\"task_steps\":[]}\nThe supervisor's feedback (its confidence 0.20):\nThe plan is empty.\n"));
  QVERIFY2(has(u, "Round 2, your plan:\n{\"task_steps\":[1]}\n\nNow revise"), u.c_str());
  QVERIFY(has(u, "You asked about the region around pixel [400, 310] (radius 25 px)."));
  QVERIFY(has(u, "The most confident measured point there is [0.551, -0.149, 0.012] (confidence 0.80)."));
  QVERIFY(has(u, "\"region_of_interest\""));
  QCOMPARE(request->schemaName, std::string("vlm_iterative"));
  in.roi->measured = false;
  QVERIFY(has(gw::prompts::buildVlmRequest(builtin(), in)->user, "No reliable 3D point was measured there"));
}

void PromptBuilderTest::supervisor_prompt_shows_the_plan_and_earlier_feedback() {
  gw::prompts::SupervisorPromptInputs in;
  in.task = "put the mug on the plate";
  in.scene = &tabletop();
  in.vlmOutput = {{"task_steps", {{{"step_id", 1}, {"action", "release()"}}}}};
  in.feedbackHistory = {"Approach from above.", "Lift before moving."};
  in.iteration = 2;
  auto request = gw::prompts::buildSupervisorRequest(builtin(), in);
  QVERIFY2(request.ok(), request.error().c_str());
  const std::string& u = request->user;
  QVERIFY(has(request->system, "logical errors"));
  QVERIFY(has(u, "\"action\": \"release()\""));
  QVERIFY(has(u, "Your feedback in earlier rounds:\n1. Approach from above.\n2. Lift before moving.\n"));
  QVERIFY(has(u, "- wine_glass at [0.600, 0.000, 0.080], FRAGILE"));
  QVERIFY(has(u, "\"PromptForVLM\""));
  QCOMPARE(request->schemaName, std::string("supervisor"));
  QCOMPARE(request->context["kind"].get<std::string>(), std::string("supervisor"));
  QCOMPARE(request->maxTokens, 1024);
  in.feedbackHistory.clear();
  QVERIFY(!has(gw::prompts::buildSupervisorRequest(builtin(), in)->user, "earlier rounds"));
  in.vlmOutput = nullptr;
  QVERIFY(has(gw::prompts::buildSupervisorRequest(builtin(), in).error(), "no VLM output"));
}

void PromptBuilderTest::an_empty_scene_says_so() {
  auto in = inputs();
  gw::plan::Scene empty = tabletop();
  empty.objects.clear();
  empty.tablePlane.reset();
  in.scene = &empty;
  auto request = gw::prompts::buildVlmRequest(builtin(), in);
  QVERIFY2(request.ok(), request.error().c_str());
  QVERIFY(has(request->user, "- none: no object has a measured position"));
  QVERIFY(!has(request->user, "table surface"));
}

void PromptBuilderTest::an_object_without_a_marker_is_named_but_not_offered() {
  json raw = json::parse(gw::readFile(kScene).value());
  raw["objects"][3]["marker_base"] = nullptr;  // what perceive writes for a mask without depth
  raw["objects"][3]["marker_px"] = nullptr;
  auto in = inputs();
  auto scene = gw::plan::sceneFromJson(raw, "scene.json", false);
  QVERIFY2(scene.ok(), scene.error().c_str());
  QCOMPARE(scene->unmarked.size(), std::size_t(1));
  in.scene = &*scene;
  auto request = gw::prompts::buildVlmRequest(builtin(), in);
  QVERIFY2(request.ok(), request.error().c_str());
  QVERIFY(has(request->user, "- hook is in the image but has no measured position: do not plan a motion to it"));
  QVERIFY(!has(request->user, "- hook at"));
  QCOMPARE(request->context["objects"].size(), std::size_t(3));
  in.task = "hang the mug on the hook";
  auto reply = gw::models::OfflinePlanner().chat(*gw::prompts::buildVlmRequest(builtin(), in));
  QVERIFY(reply.ok());
  QCOMPARE(reply->parsed["flag"].get<int>(), 0);
}

void PromptBuilderTest::refuses_unknown_strategies_and_empty_tasks() {
  auto in = inputs("zero_shot");
  QVERIFY(has(gw::prompts::buildVlmRequest(builtin(), in).error(), "unknown strategy 'zero_shot'"));
  in = inputs();
  in.task = "  \n";
  QVERIFY(has(gw::prompts::buildVlmRequest(builtin(), in).error(), "task text is empty"));
}

void PromptBuilderTest::a_built_request_drives_the_offline_planner_end_to_end() {
  for (const auto& strategy : gw::prompts::vlmStrategies()) {
    auto request = gw::prompts::buildVlmRequest(builtin(), inputs(strategy));
    QVERIFY(request.ok());
    // The chain-of-thought template asks for the reasoning first, in its own field.
    QCOMPARE(has(request->user, "Think step by step") && has(request->user, "\"reasoning\""), strategy == "cot");
    gw::models::OfflinePlanner planner;
    auto reply = planner.chat(*request);
    QVERIFY2(reply.ok(), reply.error().c_str());
    QVERIFY2(reply->answerValid(), reply->answerError.c_str());
    QCOMPARE(reply->parsed["flag"].get<int>(), 1);
    QCOMPARE(reply->parsed["task_steps"][2]["action"].get<std::string>(), std::string("grasp('mug')"));
    QCOMPARE(reply->parsed["task_steps"][5]["action"].get<std::string>(), std::string("move_to([0.550, 0.350, 0.060])"));
  }
}

GW_TEST_GUILESS_MAIN(PromptBuilderTest)

}  // namespace prompt_builder_test

#include "prompt_builder_test.moc"
