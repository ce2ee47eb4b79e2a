// What the operator approves is what runs, in every locale: under de_DE.UTF-8 and fr_FR.UTF-8
// (decimal comma) the plan grammar reads the same values and writes the same canonical text, the
// verifier gives the same result, the approval hash is the same, the offline planner writes the
// same plan, the prompt the VLM gets and the marker labels on its image use '.', exactly as in
// the C locale. The code is tested here without any process-wide locale pinning (the groundwork
// executable also pins LC_NUMERIC to "C", which the command-line tests cover).
#include "core/files.h"
#include "core/numbers.h"
#include "markers/markers.h"
#include "models/offline_planner.h"
#include "plan/action.h"
#include "plan/plan.h"
#include "plan/verifier.h"
#include "prompts/prompt_builder.h"
#include "robot/approval.h"
#include "support/comma_locales.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace locale_test {

using nlohmann::json;
using namespace gw;

namespace {

const std::string kCase = std::string(GW_SOURCE_DIR) + "/tests/plan/cases/clean_put_mug_on_plate";
const std::string kPromptScene = std::string(GW_SOURCE_DIR) + "/tests/models/data/tabletop_scene.json";

const char* const kActions[] = {
    "move_to([0.45, 0.10, 0.30])", "grasp(force=2.5)", "grasp('mug', 1.75)", "rotate(-12.5)",
    "move_to(45.5cm, -0.125, 300mm)", "move_to([0.4, 0.2, 0.1], speed=0.05, approach=0.025)",
    "rotate(axis='x', angle=0.5rad)",
};

// Everything the locale could change, as one text: parsed values at full precision, canonical
// texts, the verifier's JSON, the approval hash, the offline plan, the prompt and a marker label.
std::string everything() {
  std::string out;
  for (const char* text : kActions) {
    const plan::ActionParse p = plan::parseAction(text);
    if (!p.ok()) return std::string("parse failed: ") + text;
    const plan::Action& a = *p.action;
    out += plan::formatAction(a) + " |";
    if (a.position) out += " p " + formatShortest(a.position->x()) + " " + formatShortest(a.position->y()) + " " +
                           formatShortest(a.position->z());
    if (a.forceN) out += " f " + formatShortest(*a.forceN);
    if (a.speed) out += " s " + formatShortest(*a.speed);
    if (a.approachDistance) out += " a " + formatShortest(*a.approachDistance);
    if (a.rotation) out += " r " + formatShortest(a.rotation->angleDeg) + " " + formatShortest(a.rotation->yawDeg);
    out += "\n";
  }
  auto planned = plan::loadPlan(kCase + "/plan.json");
  auto scene = plan::loadScene(kCase + "/scene.json");
  if (!planned || !scene) return "case failed to load";
  const auto expected = json::parse(readFile(kCase + "/expected.json").value());
  auto settings = plan::verifierSettingsFromJson(expected.value("settings", json()));
  const plan::Verification v = plan::verifyPlan(*planned, *scene, expected.value("task", ""), *settings);
  out += toJson(v).dump() + "\n";
  out += robot::planContentHash(*planned) + "\n";

  const json context = {
      {"kind", "vlm"}, {"strategy", "direct"}, {"task", "pick up the mug and place it 20 cm to the left"},
      {"objects", {{{"name", "mug"}, {"label", 1}, {"fragile", true}, {"position", {0.4125, 0.1175, 0.0325}}}}},
      {"constraints", {{"max_grip_force_n", 10}, {"fragile_grip_force_n", 2.5}, {"min_obstacle_distance_m", 0.1},
                       {"safe_zone", {{"min", {0, -1, 0}}, {"max", {1, 1, 1}}}}}}};
  auto offline = models::planOffline(context);
  if (!offline) return "offline planner failed: " + offline.error();
  out += (*offline)["task_steps"].dump() + "\n";

  prompts::VlmPromptInputs in;
  in.strategy = "direct";
  in.task = "put the mug on the plate";
  const plan::Scene promptScene = plan::loadScene(kPromptScene, false).value();
  in.scene = &promptScene;
  auto request = prompts::buildVlmRequest(prompts::PromptLibrary({std::string(GW_SOURCE_DIR) + "/prompts"}), in);
  if (!request) return "prompt failed: " + request.error();
  out += request->system + "\n" + request->user + "\n";

  markers::ObjectMarker marker;
  marker.object.name = "mug";
  markers::MarkerCandidate c;
  c.base = Eigen::Vector3d(0.5, 0.3, 0.0915);
  marker.candidates.push_back(c);
  marker.best = 0;
  out += markers::markerLabel(marker) + "\n";
  return out;
}

}  // namespace

class LocaleTest : public QObject {
  Q_OBJECT

 private slots:
  void the_c_locale_reads_the_fractions() {
    const std::string text = everything();
    QVERIFY2(text.find("move_to([0.450, 0.100, 0.300])") != std::string::npos ||
                 text.find(" p 0.45 0.1 0.3") != std::string::npos,
             text.c_str());
    QVERIFY2(text.find(" f 2.5") != std::string::npos, text.c_str());
    QVERIFY2(text.find("mug [0.50, 0.30, 0.09]") != std::string::npos, text.c_str());
  }

  void a_comma_locale_gives_the_same_values_texts_verdict_and_hash_data() {
    QTest::addColumn<QString>("locale");
    for (const char* name : test::kCommaLocales) QTest::newRow(name) << QString::fromLatin1(name);
  }
  void a_comma_locale_gives_the_same_values_texts_verdict_and_hash() {
    QFETCH(QString, locale);
    const std::string reference = everything();
    if (!test::useLocale(locale.toLatin1().constData())) return;
    const std::string there = everything();
    test::restoreCLocale();
    if (there != reference) {
      std::size_t at = 0;
      while (at < there.size() && at < reference.size() && there[at] == reference[at]) ++at;
      const std::size_t from = at > 80 ? at - 80 : 0;
      QFAIL(("differs at byte " + std::to_string(at) + ":\n  C:     " + reference.substr(from, 160) +
             "\n  " + locale.toStdString() + ": " + there.substr(from, 160)).c_str());
    }
  }
};

GW_TEST_APPLESS_MAIN(LocaleTest)

}  // namespace locale_test

#include "locale_test.moc"
