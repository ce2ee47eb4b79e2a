// The archive behind the real loop (scripted models, the real prompt templates): every round in
// its session, the feedback cache across sessions, and the supervisor dataset export with the
// augmentation recipe, each example labelled by the verifier.
#include "archive/augment.h"
#include "archive/feedback_cache.h"
#include "archive/recorder.h"
#include "archive/slm_dataset.h"
#include "core/files.h"
#include "core/sha256.h"
#include "loop/support/scripted.h"
#include "loop/template_prompts.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>

#include <filesystem>
#include <fstream>

namespace dataset_test {

using namespace gw;
using gw::test::ScriptedBackend;
using gw::test::vlmAnswer;

namespace {

const std::string kTmp = gw::test::scratchDir();
const std::string kTask = "Hang the headphones on the stand";
const std::vector<std::string> kGood = {
    "move_to([0.45, 0.20, 0.20])", "move_to([0.45, 0.20, 0.07])", "grasp('headphone', force=4)",
    "move_to([0.45, 0.20, 0.45])", "move_to([0.70, 0.50, 0.45])", "move_to([0.70, 0.50, 0.29])",
    "release()",                   "move_to([0.70, 0.50, 0.45])"};

std::vector<std::string> force8() {
  auto plan = kGood;
  plan[2] = "grasp('headphone', force=8)";
  return plan;
}

std::vector<nlohmann::json> readLines(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line, nullptr, false));
  return out;
}

}  // namespace

class DatasetTest : public QObject {
  Q_OBJECT

  std::string path_;
  plan::Scene scene_;
  std::string image_;

  Result<loop::LoopOutcome> runSession(ScriptedBackend& vlm, archive::Archive& store,
                                       std::vector<loop::VlmTurn>* turns = nullptr) {
    archive::ArchiveRecorder recorder(store, {{"vlm", "scripted"}});
    loop::LoopInput input;
    input.task = kTask;
    input.scene = &scene_;
    input.sceneRef = scene_.path;
    input.images = {models::ChatImage{"image/png", image_}};
    input.imageRef = "TUM_color.png";
    loop::LoopSettings settings;
    auto prompt = loop::templateVlmPrompt("", settings.verifier);
    if (!prompt) return Error{prompt.error()};
    loop::LoopCollaborators with;
    with.vlm = &vlm;
    auto inner = *prompt;
    with.vlmPrompt = [inner, turns](const loop::VlmTurn& t) {
      if (turns) turns->push_back(t);
      return inner(t);
    };
    with.recorder = &recorder;
    with.feedback = &recorder;
    return loop::runSupervisionLoop(input, settings, with);
  }

 private slots:
  void initTestCase() {
    QVERIFY(ensureDirectory(kTmp).ok());
    path_ = kTmp + "/dataset.sqlite";
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
    auto scene = plan::loadScene(std::string(GW_SOURCE_DIR) + "/tests/plan/cases/clean_hang_headphone/scene.json");
    QVERIFY2(scene.ok(), scene.error().c_str());
    scene_ = std::move(scene).value();
    auto image = readFile(std::string(GW_DATA_DIR) + "/tum/TUM_color.png");
    QVERIFY2(image.ok(), image.error().c_str());
    image_ = *image;
  }

  void every_round_of_a_loop_run_is_archived_in_its_session() {
    auto store = archive::Archive::open(path_);
    QVERIFY2(store.ok(), store.error().c_str());
    ScriptedBackend vlm({vlmAnswer(force8()), vlmAnswer(kGood)});
    auto out = runSession(vlm, **store);
    QVERIFY2(out.ok(), out.error().c_str());
    QCOMPARE(out->outcome, std::string("accepted"));
    auto sessions = (*store)->sessions();
    QCOMPARE(sessions->size(), std::size_t(1));
    const archive::SessionRow& s = sessions->front();
    QCOMPARE(s.outcome, std::string("accepted"));
    QCOMPARE(s.task, kTask);
    QCOMPARE(s.settings["vlm"].get<std::string>(), std::string("scripted"));
    QCOMPARE(s.settings["max_iterations"].get<int>(), 5);
    QVERIFY(s.scene.contains("objects"));
    auto rows = (*store)->iterations(s.id);
    QCOMPARE(rows->size(), std::size_t(2));
    const archive::IterationRow& first = rows->front();
    QCOMPARE(first.prompt, vlm.requests[0].user);  // the filled template, as sent
    QVERIFY(first.prompt.find("headphone at [0.450, 0.200, 0.070]") != std::string::npos);
    QCOMPARE(first.imageSha256, gw::sha256Hex(image_));
    QCOMPARE(first.findings.size(), std::size_t(1));
    QCOMPARE(first.findings[0]["kind"].get<std::string>(), std::string("force_above_fragile_limit"));
    QCOMPARE(first.supervisor["correction"]["kind"].get<std::string>(), std::string("force_above_fragile_limit"));
    QCOMPARE(first.rawReply, vlmAnswer(force8()));
    QCOMPARE(s.finalPlan["task_steps"][2]["action"].get<std::string>(), kGood[2]);
    auto cached = (*store)->lookupCorrections(kTask, archive::sceneSignature(scene_));
    QCOMPARE(cached->size(), std::size_t(1));
    QCOMPARE(cached->front().findingKind, std::string("force_above_fragile_limit"));
  }

  void a_later_session_is_offered_the_correction_that_fixed_the_first() {
    auto store = archive::Archive::open(path_);
    QVERIFY(store.ok());
    ScriptedBackend vlm({vlmAnswer(force8()), vlmAnswer(kGood)});
    std::vector<loop::VlmTurn> turns;
    auto out = runSession(vlm, **store, &turns);
    QVERIFY(out.ok());
    QCOMPARE(out->outcome, std::string("accepted"));
    QCOMPARE(turns.front().knownCorrections.size(), std::size_t(1));
    QVERIFY2(vlm.requests[0].user.find("Corrections that fixed this task before") != std::string::npos,
             vlm.requests[0].user.c_str());
    QCOMPARE(out->iterations[0].correction->source, std::string("cache"));
    auto cached = (*store)->lookupCorrections(kTask, archive::sceneSignature(scene_));
    QCOMPARE(cached->front().uses, 2);
  }

  void the_dataset_holds_archived_rounds_and_labelled_broken_variants() {
    auto store = archive::Archive::open(path_);
    QVERIFY(store.ok());
    archive::DatasetOptions options;
    options.augment = 12;
    options.seed = 7;
    auto render = loop::templateSupervisorRenderer("", options.verifier);
    QVERIFY2(render.ok(), render.error().c_str());
    const std::string out = kTmp + "/dataset.jsonl";
    auto stats = archive::exportSlmDataset(**store, out, options, *render);
    QVERIFY2(stats.ok(), stats.error().c_str());
    QCOMPARE(stats->sessions, 2);
    QCOMPARE(stats->fromArchive, 4);
    QVERIFY2(stats->augmented >= 16, stats->toJson().dump().c_str());
    const std::map<std::string, std::string> expectedType = {
        {"force_over_limit", "parameter"},     {"position_outside_workspace", "parameter"},
        {"step_removed", "logic"},             {"step_added", "logic"},
        {"grasp_release_swapped", "logic"},    {"object_location_removed", "parameter"}};
    std::set<std::string> recipesSeen;
    for (const auto& line : readLines(out)) {
      QVERIFY(line.is_object());
      for (const char* key : {"instruction", "input", "output", "error_types", "source"}) QVERIFY2(line.contains(key), key);
      QVERIFY(line["input"].get<std::string>().find("Task: " + kTask) != std::string::npos);
      const auto answer = nlohmann::json::parse(line["output"].get<std::string>());
      for (const char* key : {"Feedback", "Suggestions", "Confidence", "PromptForVLM"}) QVERIFY2(answer.contains(key), key);
      if (line["source"] != "augmented") continue;
      const std::string recipe = line["recipe"].get<std::string>();
      recipesSeen.insert(recipe);
      const auto types = line["error_types"].get<std::vector<std::string>>();
      QVERIFY2(std::find(types.begin(), types.end(), expectedType.at(recipe)) != types.end(),
               (recipe + " labelled " + line["error_types"].dump()).c_str());
      QVERIFY(!answer["Suggestions"].empty());
      QVERIFY(answer["Confidence"].get<double>() < 0.8);
    }
    QCOMPARE(recipesSeen.size(), std::size_t(archive::kRecipeCount));
    // The same seed writes the same file.
    auto again = archive::exportSlmDataset(**store, kTmp + "/again.jsonl", options, *render);
    QVERIFY(again.ok());
    QCOMPARE(*readFile(kTmp + "/again.jsonl"), *readFile(out));
  }

  void each_recipe_breaks_the_plan_the_way_it_says() {
    const nlohmann::json good = nlohmann::json::parse(vlmAnswer(kGood));
    std::mt19937 rng(3);
    plan::VerifierSettings limits;
    for (archive::Recipe r : archive::allRecipes()) {
      const auto broken = archive::applyRecipe(good, r, limits, rng);
      QVERIFY2(broken.has_value(), archive::recipeName(r));
      QVERIFY(*broken != good);
      auto planned = plan::planFromJson(*broken);
      QVERIFY(planned.ok());
      const auto v = plan::verifyPlan(*planned, scene_, kTask, limits);
      QVERIFY2(!v.clean(), archive::recipeName(r));
    }
    const nlohmann::json noGrasp = nlohmann::json::parse(vlmAnswer({"move_to([0.5, 0.5, 0.5])"}));
    QVERIFY(!archive::applyRecipe(noGrasp, archive::Recipe::ForceOverLimit, limits, rng));
    QVERIFY(!archive::applyRecipe(noGrasp, archive::Recipe::GraspReleaseSwapped, limits, rng));
    QVERIFY(!archive::applyRecipe(nlohmann::json::array(), archive::Recipe::StepAdded, limits, rng));
  }
};

GW_TEST_APPLESS_MAIN(DatasetTest)

}  // namespace dataset_test

#include "dataset_test.moc"
