// The supervision loop with scripted model backends on the tabletop scene of the verifier cases:
// convergence, N_max and the fallback, needs_operator, no repeated or contradicting correction,
// the iterative strategy's region of interest, failures, events and the feedback cache.
#include "loop/loop.h"
#include "loop/support/scripted.h"
#include "support/test_main.h"

#include <QtTest>

#include <set>

namespace loop_test {

using namespace gw;
using namespace gw::loop;
using gw::test::ScriptedBackend;
using gw::test::vlmAnswer;

namespace {

const std::string kTask = "Hang the headphones on the stand";

const std::vector<std::string> kGood = {
    "move_to([0.45, 0.20, 0.20])", "move_to([0.45, 0.20, 0.07])", "grasp('headphone', force=4)",
    "move_to([0.45, 0.20, 0.45])", "move_to([0.70, 0.50, 0.45])", "move_to([0.70, 0.50, 0.29])",
    "release()",                   "move_to([0.70, 0.50, 0.45])"};

std::vector<std::string> with(std::size_t step, const std::string& action) {
  auto plan = kGood;
  plan[step - 1] = action;
  return plan;
}

const auto kForce8 = with(3, "grasp('headphone', force=8)");         // fragile limit, step 3
const auto kOutside = with(5, "move_to([1.30, 0.50, 0.45])");        // safe zone, step 5
const auto kLiftTo = with(4, "liftTo(0.45)");                        // unknown function, step 4
const auto kSpeed = with(5, "move_to([0.70, 0.50, 0.45], speed=3)");  // speed, step 5
std::vector<std::string> releaseFirst() {
  auto plan = kGood;
  plan.insert(plan.begin(), "release()");
  return plan;
}

class LoopFixture {
 public:
  LoopFixture() {
    auto s = plan::loadScene(std::string(GW_SOURCE_DIR) +
                             "/tests/plan/cases/clean_hang_headphone/scene.json");
    if (s) scene = std::move(s).value();
    input.task = kTask;
    input.scene = &scene;
    collaborators.vlmPrompt = test::echoVlmPrompt(&turns);
    collaborators.supervisorPrompt = test::echoSupervisorPrompt(&supervisorTurns);
    collaborators.listener = [this](const LoopEvent& e) { events.push_back(e); };
    collaborators.recorder = &recorder;
  }
  Result<LoopOutcome> run(models::ModelBackend& vlm, models::ModelBackend* slm = nullptr) {
    collaborators.vlm = &vlm;
    collaborators.slm = slm;
    return runSupervisionLoop(input, settings, collaborators);
  }
  std::vector<std::string> eventNames() const {
    std::vector<std::string> out;
    for (const auto& e : events) out.push_back(eventTypeName(e.type));
    return out;
  }

  plan::Scene scene;
  LoopInput input;
  LoopSettings settings;
  LoopCollaborators collaborators;
  std::vector<VlmTurn> turns;
  std::vector<SupervisorTurn> supervisorTurns;
  std::vector<LoopEvent> events;
  test::MemoryRecorder recorder;
};

}  // namespace

class LoopTest : public QObject {
  Q_OBJECT

 private slots:
  void converges_in_two_iterations_after_one_correction() {
    LoopFixture f;
    QVERIFY(!f.scene.objects.empty());
    ScriptedBackend vlm({vlmAnswer(kForce8), vlmAnswer(kGood)});
    ScriptedBackend slm({test::slmAnswer(0.3, {"reduce the grip force of step 3 to 4 N"}),
                         test::slmAnswer(0.93)},
                        "scripted-slm");
    auto out = f.run(vlm, &slm);
    QVERIFY2(out.ok(), out.error().c_str());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(out->iterations.size(), std::size_t(2));
    const Iteration& first = out->iterations[0];
    QCOMPARE(first.verification.findings.size(), std::size_t(1));
    QCOMPARE(first.verification.findings[0].kind, std::string("force_above_fragile_limit"));
    QVERIFY(first.correction);
    QCOMPARE(first.correction->source, std::string("verifier"));  // the most severe first
    QVERIFY2(vlm.requests[1].user.find("at most 5 N") != std::string::npos, vlm.requests[1].user.c_str());
    QVERIFY(vlm.requests[1].user.find("Change nothing else") != std::string::npos);
    QCOMPARE(f.supervisorTurns.size(), std::size_t(2));
    QCOMPARE(f.supervisorTurns[1].feedbackHistory.size(), std::size_t(1));
    const Iteration& second = out->iterations[1];
    QVERIFY(second.accepted);
    QVERIFY(std::fabs(second.supervisor.confidence - 0.93) < 1e-9);
    QCOMPARE(out->finalPlan["task_steps"][2]["action"].get<std::string>(), kGood[2]);
    QCOMPARE(f.recorder.begun, 1);
    QCOMPARE(f.recorder.recorded, (std::vector<int>{1, 2}));
    QCOMPARE(f.recorder.outcome, std::string("accepted"));
    const nlohmann::json session = sessionJson(*out);
    QCOMPARE(session["outcome"].get<std::string>(), std::string("accepted"));
    QCOMPARE(session["iterations"].size(), std::size_t(2));
    for (const char* key : {"index", "prompt", "vlm", "findings", "supervisor"})
      QVERIFY2(session["iterations"][0].contains(key), key);
    for (const char* key : {"confidence", "suggestions", "prompt_for_vlm"})
      QVERIFY2(session["iterations"][0]["supervisor"].contains(key), key);
  }

  void every_step_of_the_loop_is_reported_in_order() {
    LoopFixture f;
    ScriptedBackend vlm({vlmAnswer(kForce8), vlmAnswer(kGood)});
    QVERIFY(f.run(vlm).ok());
    const std::vector<std::string> round = {"iteration_started", "vlm_answered", "findings",
                                            "supervisor_answered"};
    std::vector<std::string> want = {"started"};
    want.insert(want.end(), round.begin(), round.end());
    want.insert(want.end(), round.begin(), round.end());
    want.push_back("accepted");
    QCOMPARE(f.eventNames(), want);
    QCOMPARE(f.events[1].iteration, 1);
    QCOMPARE(f.events[5].iteration, 2);
    QVERIFY(f.events[2].data.contains("raw"));
    QCOMPARE(f.events[3].data["findings"].size(), std::size_t(1));
  }

  void hits_n_max_falls_back_and_ends_needing_the_operator() {
    LoopFixture f;
    ScriptedBackend vlm({vlmAnswer(kForce8), vlmAnswer(kOutside), vlmAnswer(kLiftTo),
                         vlmAnswer(kSpeed), vlmAnswer(releaseFirst()), vlmAnswer(kForce8)});
    auto out = f.run(vlm);
    QVERIFY2(out.ok(), out.error().c_str());
    QCOMPARE(out->outcome, std::string("needs_operator"));
    QCOMPARE(out->iterations.size(), std::size_t(6));
    for (const auto& it : out->iterations) QVERIFY(!it.accepted);
    QCOMPARE(out->iterations.back().kind, std::string("fallback"));
    QCOMPARE(f.turns.back().kind, std::string("fallback"));
    QVERIFY(!f.turns.back().revertTo.is_null());
    // The fallback starts from the best round and asks for its least confident step only.
    const int best = out->finalIteration;
    QVERIFY(best >= 2 && best <= 4);  // one of the rounds whose only error has severity 3
    const std::string& fallbackPrompt = vlm.requests.back().user;
    QVERIFY2(fallbackPrompt.find("Start again from the best plan") != std::string::npos,
             fallbackPrompt.c_str());
    QVERIFY(fallbackPrompt.find("Correct only step") != std::string::npos);
    QVERIFY(!out->finalPlan.is_null());
    QVERIFY(out->reason.find("fallback") != std::string::npos);
    const auto names = f.eventNames();
    QCOMPARE(names.back(), std::string("needs_operator"));
    QCOMPARE(std::count(names.begin(), names.end(), "fallback_started"), 1L);
  }

  void the_fallback_can_still_reach_an_accepted_plan() {
    LoopFixture f;
    f.settings.maxIterations = 2;
    ScriptedBackend vlm({vlmAnswer(kForce8), vlmAnswer(kOutside), vlmAnswer(kGood)});
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(out->iterations.size(), std::size_t(3));
    QCOMPARE(out->iterations.back().kind, std::string("fallback"));
    QVERIFY(out->reason.find("fallback") != std::string::npos);
  }

  void never_repeats_a_correction_and_stops_early_when_none_is_left() {
    LoopFixture f;
    auto stubborn = kForce8;
    stubborn[4] = "move_to([0.70, 0.50, 0.45], speed=3)";  // two errors, never fixed
    ScriptedBackend vlm(std::vector<std::string>(6, vlmAnswer(stubborn)));
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("needs_operator"));
    std::set<std::string> asked;
    std::set<std::string> prompts;
    for (const auto& it : out->iterations) {
      if (!it.correction) continue;
      const std::string key = it.correction->kind + "@" + it.correction->stepId;
      QVERIFY2(asked.insert(key).second, ("asked twice: " + key).c_str());
      QVERIFY2(prompts.insert(it.supervisor.promptForVlm).second, "the same prompt twice");
    }
    QCOMPARE(asked, (std::set<std::string>{"force_above_fragile_limit@3", "speed_out_of_range@5"}));
    // Round 3 has nothing new to ask: the loop goes to the fallback instead of spinning.
    QCOMPARE(out->iterations.size(), std::size_t(4));
    QVERIFY(!out->iterations[2].correction);
    QCOMPARE(out->iterations[3].kind, std::string("fallback"));
    bool warned = false;
    for (const auto& w : out->warnings) warned |= w.find("asked before") != std::string::npos;
    QVERIFY(warned);
  }

  void a_suggestion_contradicting_an_earlier_correction_is_skipped() {
    LoopFixture f;
    ScriptedBackend vlm({vlmAnswer(kForce8), vlmAnswer(kGood), vlmAnswer(kGood)});
    ScriptedBackend slm({test::slmAnswer(0.2), test::slmAnswer(0.5, {"increase the grip force of step 3 to 8 N"}),
                         test::slmAnswer(0.9)});
    auto out = f.run(vlm, &slm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(out->iterations.size(), std::size_t(3));
    QVERIFY(out->iterations[1].correction);
    QCOMPARE(out->iterations[1].correction->dimension, std::string("review"));
    bool skipped = false;
    for (const auto& w : out->warnings) skipped |= w.find("contradicts") != std::string::npos;
    QVERIFY2(skipped, "the contradicting suggestion was not reported as skipped");
  }

  void a_low_supervisor_confidence_blocks_acceptance_of_a_clean_plan() {
    LoopFixture f;
    ScriptedBackend vlm({vlmAnswer(kGood), vlmAnswer(kGood)});
    ScriptedBackend slm({test::slmAnswer(0.6), test::slmAnswer(0.85)});
    auto out = f.run(vlm, &slm);
    QVERIFY(out.ok());
    QCOMPARE(out->iterations.size(), std::size_t(2));
    QVERIFY(!out->iterations[0].accepted);
    QVERIFY(out->iterations[1].accepted);
  }

  void the_iterative_strategy_stops_when_the_roi_settles_and_the_flag_is_complete() {
    LoopFixture f;
    f.settings.strategy = "iterative";
    ScriptedBackend vlm({vlmAnswer(kGood, {{"flag", 0}, {"roi", {100, 200}}}),
                         vlmAnswer(kGood, {{"flag", 1}, {"roi", {140, 200}}}),
                         vlmAnswer(kGood, {{"flag", 1}, {"roi", {142, 203}}})});
    auto out = f.run(vlm);
    QVERIFY2(out.ok(), out.error().c_str());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(out->iterations.size(), std::size_t(3));
    QVERIFY(!out->iterations[0].flagComplete);
    QVERIFY(!out->iterations[1].roiConverged);  // moved 40 px
    QVERIFY(out->iterations[2].roiConverged);   // moved 3.6 px < 5
    // Round 2's prompt carries the most confident measured point near the ROI of round 1.
    QVERIFY(f.turns[1].roi && f.turns[1].roi->measured);
    QCOMPARE(f.turns[1].roi->object, std::string("headphone"));
    QVERIFY((f.turns[1].roi->base - Eigen::Vector3d(0.45, 0.20, 0.07)).norm() < 1e-9);
    QVERIFY(vlm.requests[1].user.find("measured point [0.45, 0.20, 0.07] of headphone") != std::string::npos);
  }

  void a_missing_flag_is_incomplete_in_the_iterative_strategy() {
    LoopFixture f;
    f.settings.strategy = "iterative";
    f.settings.maxIterations = 1;
    f.settings.fallback = false;
    ScriptedBackend vlm({vlmAnswer(kGood)});
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("needs_operator"));
  }

  void a_planner_that_cannot_read_the_task_ends_the_loop_at_once_saying_why() {
    LoopFixture f;
    ScriptedBackend vlm(std::vector<std::string>(
        6, vlmAnswer({}, {{"flag", 0}, {"issues", {"offline planner: no known object named in 'pick up the banana'"}}})));
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("needs_operator"));
    QCOMPARE(out->iterations.size(), std::size_t(1));
    QVERIFY2(out->reason.find("could not plan") != std::string::npos && out->reason.find("banana") != std::string::npos,
             out->reason.c_str());
  }

  void an_incomplete_answer_repeated_word_for_word_ends_the_rounds() {
    LoopFixture f;
    const auto partial = std::vector<std::string>(kGood.begin(), kGood.begin() + 4);
    ScriptedBackend vlm(std::vector<std::string>(6, vlmAnswer(partial, {{"flag", 0}, {"issues", {"no target for 'sofa'"}}})));
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("needs_operator"));
    QCOMPARE(out->iterations.size(), std::size_t(3));  // two rounds and the fallback, not five and one
    QCOMPARE(out->iterations.back().kind, std::string("fallback"));
  }

  void a_failing_vlm_ends_in_needs_operator_with_its_reason() {
    LoopFixture f;
    ScriptedBackend vlm({vlmAnswer(kForce8)});
    vlm.failOn = {2};
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("needs_operator"));
    QCOMPARE(out->iterations.size(), std::size_t(2));
    QVERIFY2(out->reason.find("connection refused") != std::string::npos, out->reason.c_str());
    QCOMPARE(out->finalIteration, 0);  // the operator gets the best plan there was
  }

  void an_answer_that_is_no_plan_becomes_a_finding_and_a_correction() {
    LoopFixture f;
    ScriptedBackend vlm({"I would grasp the headphones gently.", vlmAnswer(kGood)});
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(out->iterations[0].verification.findings[0].kind, std::string("unparsable_answer"));
    QCOMPARE(out->iterations[0].correction->dimension, std::string("format"));
  }

  void a_failing_supervisor_model_blocks_that_round_only() {
    LoopFixture f;
    ScriptedBackend vlm({vlmAnswer(kGood), vlmAnswer(kGood)});
    ScriptedBackend slm({"", test::slmAnswer(0.9)});
    slm.failOn = {1};
    auto out = f.run(vlm, &slm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(out->iterations.size(), std::size_t(2));
    QVERIFY(!out->iterations[0].supervisor.slmError.empty());
  }

  void cached_corrections_are_offered_first_and_fixes_are_remembered() {
    LoopFixture f;
    test::MemoryFeedback cache;
    Suggestion known;
    known.kind = "force_above_fragile_limit";
    known.text = "grip the headphone with 4 N";
    cache.known = {known};
    f.collaborators.feedback = &cache;
    auto twoErrors = kForce8;
    twoErrors[3] = "liftTo(0.45)";
    ScriptedBackend vlm({vlmAnswer(twoErrors), vlmAnswer(kLiftTo), vlmAnswer(kGood)});
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(f.turns[0].knownCorrections, std::vector<std::string>{known.text});
    QVERIFY(vlm.requests[0].user.find("Known fix: grip the headphone with 4 N") != std::string::npos);
    QCOMPARE(out->iterations[0].correction->source, std::string("cache"));
    QCOMPARE(cache.remembered.size(), std::size_t(2));
    QCOMPARE(cache.remembered[0].kind, std::string("force_above_fragile_limit"));
    QCOMPARE(cache.remembered[1].kind, std::string("unknown_function"));
  }

  void it_refuses_to_start_without_its_collaborators() {
    LoopFixture f;
    ScriptedBackend vlm({});
    f.collaborators.vlmPrompt = nullptr;
    QVERIFY(!f.run(vlm).ok());
    LoopFixture g;
    g.settings.tau = 1.5;
    QVERIFY(!g.run(vlm).ok());
    LoopFixture h;
    h.collaborators.supervisorPrompt = nullptr;
    QVERIFY(!h.run(vlm, &vlm).ok());
  }

  void a_cancel_ends_the_loop_before_the_next_call() {
    LoopFixture f;
    models::CancelFlag cancel{true};
    f.collaborators.cancel = &cancel;
    ScriptedBackend vlm({vlmAnswer(kGood)});
    auto out = f.run(vlm);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("needs_operator"));
    QVERIFY(vlm.requests.empty());
  }
};

GW_TEST_APPLESS_MAIN(LoopTest)

}  // namespace loop_test

#include "loop_test.moc"
