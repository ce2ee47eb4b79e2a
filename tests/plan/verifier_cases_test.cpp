// Golden cases of the verifier: each folder of tests/plan/cases holds scene.json, plan.json and
// expected.json ({task, settings, executability, task_success, findings: [{type, kind, step_id,
// message_contains, suggestion_contains}]}). The findings must match exactly, as a set.
#include "core/files.h"
#include "plan/verifier.h"
#include "support/test_main.h"

#include <QDir>
#include <QtTest>

#include <set>

namespace verifier_cases_test {

using namespace gw;
using namespace gw::plan;

namespace {

const QString kCases = QString(GW_SOURCE_DIR) + "/tests/plan/cases";

nlohmann::json readJson(const std::string& path) {
  auto text = readFile(path);
  if (!text) return nlohmann::json();
  return nlohmann::json::parse(*text, nullptr, false);
}

std::string stepOf(const nlohmann::json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_number_integer()) return std::to_string(j.get<long long>());
  return "";
}

bool matches(const nlohmann::json& want, const Finding& got) {
  if (want.value("type", "") != findingTypeName(got.type)) return false;
  if (want.value("kind", "") != got.kind) return false;
  if (stepOf(want.value("step_id", nlohmann::json())) != got.stepId) return false;
  if (want.contains("message_contains") &&
      got.message.find(want["message_contains"].get<std::string>()) == std::string::npos)
    return false;
  if (want.contains("suggestion_contains") &&
      got.suggestion.find(want["suggestion_contains"].get<std::string>()) == std::string::npos)
    return false;
  return true;
}

}  // namespace

class VerifierCasesTest : public QObject {
  Q_OBJECT

 private slots:
  void golden_case_gives_the_expected_findings_data() {
    QTest::addColumn<QString>("folder");
    const QDir dir(kCases);
    const auto names = dir.entryList(QDir::Dirs | QDir::NoDotAndDotDot, QDir::Name);
    QVERIFY2(names.size() >= 30, "the golden cases folder is missing or nearly empty");
    for (const QString& name : names)
      QTest::newRow(name.toUtf8().constData()) << dir.filePath(name);
  }

  void golden_case_gives_the_expected_findings() {
    QFETCH(QString, folder);
    const std::string base = folder.toStdString() + "/";
    const nlohmann::json expected = readJson(base + "expected.json");
    QVERIFY2(expected.is_object(), "expected.json is missing or not JSON");
    auto scene = loadScene(base + "scene.json");
    QVERIFY2(scene.ok(), scene.error().c_str());
    auto plan = loadPlan(base + "plan.json");
    QVERIFY2(plan.ok(), plan.error().c_str());
    auto settings = verifierSettingsFromJson(expected.value("settings", nlohmann::json()));
    QVERIFY2(settings.ok(), settings.error().c_str());

    const Verification v = verifyPlan(*plan, *scene, expected.value("task", ""), *settings);
    const std::string report = toJson(v).dump(2);

    std::vector<bool> used(v.findings.size(), false);
    for (const auto& want : expected["findings"]) {
      bool found = false;
      for (std::size_t i = 0; i < v.findings.size() && !found; ++i)
        if (!used[i] && matches(want, v.findings[i])) used[i] = found = true;
      QVERIFY2(found, ("expected " + want.dump() + " in\n" + report).c_str());
    }
    QVERIFY2(v.findings.size() == expected["findings"].size(),
             ("unexpected extra findings in\n" + report).c_str());
    QVERIFY2(std::fabs(v.executability - expected["executability"].get<double>()) < 1e-3,
             ("executability differs in\n" + report).c_str());
    QVERIFY2(v.taskSuccess == expected["task_success"].get<bool>(),
             ("task_success differs in\n" + report).c_str());
  }

  void every_finding_kind_has_a_golden_case() {
    std::set<std::string> covered;
    const QDir dir(kCases);
    for (const QString& name : dir.entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
      const auto expected = readJson(dir.filePath(name).toStdString() + "/expected.json");
      for (const auto& f : expected.value("findings", nlohmann::json::array()))
        covered.insert(f.value("kind", ""));
    }
    const char* kinds[] = {
        "syntax", "unknown_function", "argument_count", "argument_type", "unknown_parameter",
        "position_outside_safe_zone", "force_above_max", "force_above_fragile_limit",
        "force_unspecified_fragile", "force_not_positive", "speed_out_of_range",
        "angle_out_of_range", "approach_unknown", "approach_out_of_range",
        "release_without_grasp", "release_other_object", "grasp_while_holding",
        "grasp_far_from_object", "grasp_unknown_object", "grasp_position_unknown",
        "move_to_unknown_object", "empty_plan", "goal_not_reached", "after_irrecoverable",
        "obstacle_clearance", "path_collision", "target_inside_table", "held_object_into_table",
        "release_unsupported"};
    for (const char* k : kinds) QVERIFY2(covered.count(k), (std::string("no case for ") + k).c_str());
  }

  void clean_cases_report_no_finding_and_full_executability() {
    const QDir dir(kCases);
    int clean = 0;
    for (const QString& name : dir.entryList({"clean_*"}, QDir::Dirs)) {
      const std::string base = dir.filePath(name).toStdString() + "/";
      const auto expected = readJson(base + "expected.json");
      QVERIFY(expected["findings"].empty());
      QCOMPARE(expected["executability"].get<double>(), 1.0);
      ++clean;
    }
    QVERIFY(clean >= 3);
  }
};

GW_TEST_APPLESS_MAIN(VerifierCasesTest)

}  // namespace verifier_cases_test

#include "verifier_cases_test.moc"
