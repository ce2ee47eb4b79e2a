// The loop's parts on their own: repeats and contradictions in the feedback history, reading
// free-text SLM suggestions and answers with their spelling variants, the ranking of candidate
// corrections and the mapping of a region of interest to a measured point.
#include "loop/feedback.h"
#include "loop/ranking.h"
#include "loop/roi.h"
#include "loop/supervisor.h"
#include "support/test_main.h"

#include <QtTest>

namespace feedback_test {

using namespace gw;
using namespace gw::loop;

namespace {

Correction bound(const std::string& step, const std::string& dim, const std::string& op, double v,
                 const std::string& text = "") {
  Correction c;
  c.stepId = step;
  c.dimension = dim;
  c.op = op;
  c.value = v;
  c.kind = "k";
  c.text = text.empty() ? dim + " " + op + " " + std::to_string(v) : text;
  return c;
}

Suggestion suggestion(const std::string& source, const std::string& step, int severity,
                      const std::string& kind = "k") {
  Suggestion s;
  s.source = source;
  s.stepId = step;
  s.severity = severity;
  s.kind = kind;
  s.text = source + " on " + step;
  return s;
}

}  // namespace

class FeedbackTest : public QObject {
  Q_OBJECT

 private slots:
  void contradictions_are_bounds_that_cannot_both_hold_data() {
    QTest::addColumn<QString>("earlierOp");
    QTest::addColumn<double>("earlier");
    QTest::addColumn<QString>("laterOp");
    QTest::addColumn<double>("later");
    QTest::addColumn<bool>("contradicts");
    QTest::newRow("raise after lowering") << "<=" << 5.0 << ">=" << 8.0 << true;
    QTest::newRow("tighter") << "<=" << 5.0 << "<=" << 4.0 << false;
    QTest::newRow("overlapping") << "<=" << 5.0 << ">=" << 3.0 << false;
    QTest::newRow("touching") << "<=" << 5.0 << ">=" << 5.0 << false;
    QTest::newRow("touching open") << "<=" << 5.0 << ">" << 5.0 << true;
    QTest::newRow("lower after raising") << ">=" << 0.07 << "<=" << 0.02 << true;
  }

  void contradictions_are_bounds_that_cannot_both_hold() {
    QFETCH(QString, earlierOp);
    QFETCH(double, earlier);
    QFETCH(QString, laterOp);
    QFETCH(double, later);
    QFETCH(bool, contradicts);
    FeedbackHistory h;
    h.add(bound("3", "force", earlierOp.toStdString(), earlier));
    QCOMPARE(h.contradicts(bound("3", "force", laterOp.toStdString(), later)).has_value(), contradicts);
    // Another step or another dimension never contradicts.
    QVERIFY(!h.contradicts(bound("4", "force", laterOp.toStdString(), later)));
    QVERIFY(!h.contradicts(bound("3", "speed", laterOp.toStdString(), later)));
  }

  void repeats_are_the_same_bound_or_the_same_words() {
    FeedbackHistory h;
    h.add(bound("3", "force", "<=", 5, "Use at most 5 N."));
    QVERIFY(h.repeats(bound("3", "force", "<=", 5, "something else")));
    QVERIFY(h.repeats(bound("9", "speed", ">=", 1, "use at most 5 n")));
    QVERIFY(!h.repeats(bound("3", "force", "<=", 4, "use at most 4 N")));
    QCOMPARE(h.lines(), std::vector<std::string>{"step 3: Use at most 5 N."});
  }

  void free_text_suggestions_are_read_as_corrections_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("step");
    QTest::addColumn<QString>("dimension");
    QTest::addColumn<QString>("op");
    QTest::addColumn<double>("value");  // -1: none
    QTest::newRow("reduce force") << "Reduce the grip force in step 2 to 4 N" << "2" << "force" << "<=" << 4.0;
    QTest::newRow("increase force") << "increase the gripping force of step #3 to 8N" << "3" << "force" << ">=" << 8.0;
    QTest::newRow("height") << "Step 5: raise the height to 0.30 m" << "5" << "position.z" << ">=" << 0.30;
    QTest::newRow("order") << "grasp must come before release" << "" << "order" << "" << -1.0;
    QTest::newRow("function") << "liftTo is undefined in step 3" << "3" << "function" << "" << -1.0;
    QTest::newRow("vague") << "be careful" << "" << "advice" << "" << -1.0;
  }

  void free_text_suggestions_are_read_as_corrections() {
    QFETCH(QString, text);
    QFETCH(QString, step);
    QFETCH(QString, dimension);
    QFETCH(QString, op);
    QFETCH(double, value);
    std::string stepId;
    const auto c = correctionFromText(text.toStdString(), &stepId);
    QCOMPARE(QString::fromStdString(stepId), step);
    QCOMPARE(QString::fromStdString(c["dimension"].get<std::string>()), dimension);
    QCOMPARE(QString::fromStdString(c.value("op", "")), op);
    QCOMPARE(c.contains("value") ? c["value"].get<double>() : -1.0, value);
  }

  void slm_answers_are_read_with_their_spelling_variants_data() {
    QTest::addColumn<QString>("answer");
    QTest::addColumn<double>("confidence");  // -1: refused
    QTest::addColumn<int>("suggestions");
    QTest::newRow("template") << R"({"Feedback": "ok", "Suggestions": [], "Confidence": 0.9, "PromptForVLM": ""})" << 0.9 << 0;
    QTest::newRow("wrapped value") << R"({"Confidence": {"Value": 0.7}, "Prompt for VLM": "x"})" << 0.7 << 0;
    QTest::newRow("percent string") << R"({"confidence": "85%", "suggestions": ["lower the force of step 2"]})" << 0.85 << 1;
    QTest::newRow("suggestion objects") << R"({"Confidence": 0.5, "Suggestions": [{"id": 1, "suggestion": "step 1: move higher", "confidence": 0.8}, {"id": 2, "text": ""}]})" << 0.5 << 1;
    QTest::newRow("no confidence") << R"({"Feedback": "fine"})" << -1.0 << 0;
    QTest::newRow("text confidence") << R"({"Confidence": "high"})" << -1.0 << 0;
  }

  void slm_answers_are_read_with_their_spelling_variants() {
    QFETCH(QString, answer);
    QFETCH(double, confidence);
    QFETCH(int, suggestions);
    SupervisorAnswer a;
    a.verifierConfidence = 1.0;
    const Status st = readSlmAnswer(nlohmann::json::parse(answer.toStdString()), a);
    QCOMPARE(st.ok(), confidence >= 0);
    if (!st.ok()) return;
    QVERIFY(std::fabs(*a.slmConfidence - confidence) < 1e-9);
    QVERIFY(std::fabs(a.confidence - confidence) < 1e-9);
    QCOMPARE(int(a.suggestions.size()), suggestions);
  }

  void the_verifier_answer_scales_confidence_by_severity() {
    plan::Verification v;
    v.goal.known = true;
    QCOMPARE(answerFromVerification(v).confidence, 1.0);
    v.goal.known = false;
    QCOMPARE(answerFromVerification(v).confidence, 0.85);
    plan::Finding f;
    f.kind = "obstacle_clearance";
    f.severity = 4;
    f.confidence = 0.5;
    f.message = "step 2: too close";
    f.suggestion = "go over";
    v.findings.push_back(f);
    const SupervisorAnswer a = answerFromVerification(v);
    QVERIFY(std::fabs(a.confidence - 0.6) < 1e-9);
    QCOMPARE(a.suggestions.size(), std::size_t(1));
    QCOMPARE(a.suggestions[0].text, std::string("step 2: too close. Fix: go over"));
    const auto t = a.templateJson();
    for (const char* key : {"Feedback", "Suggestions", "Confidence", "PromptForVLM"}) QVERIFY(t.contains(key));
  }

  void candidates_rank_by_cache_then_severity_then_step_confidence() {
    SupervisorAnswer a;
    a.confidence = 0.5;
    a.suggestions = {suggestion("slm", "1", 2), suggestion("verifier", "4", 3),
                     suggestion("verifier", "2", 3), suggestion("verifier", "5", 5),
                     suggestion("verifier", "6", 3, "cached_kind")};
    const std::vector<StepConfidence> steps = {{"1", 0.9, ""}, {"2", 0.4, ""}, {"4", 0.2, ""},
                                               {"5", 0.0, ""}, {"6", 0.9, ""}};
    Suggestion cached;
    cached.kind = "cached_kind";
    cached.text = "the fix that worked";
    const auto ranked = rankSuggestions(a, steps, {cached}, 0.8);
    std::vector<std::string> order;
    for (const auto& s : ranked) order.push_back(s.stepId);
    QCOMPARE(order, (std::vector<std::string>{"6", "5", "4", "2", "1"}));
    QVERIFY(ranked[0].text.find("the fix that worked") == 0);
  }

  void a_clean_plan_with_low_confidence_asks_to_re_examine_its_weakest_step() {
    SupervisorAnswer a;
    a.confidence = 0.5;
    const auto ranked = rankSuggestions(a, {{"1", 0.9, ""}, {"2", 0.3, "marker"}}, {}, 0.8);
    QCOMPARE(ranked.size(), std::size_t(1));
    QCOMPARE(ranked[0].stepId, std::string("2"));
    QCOMPARE(ranked[0].kind, std::string("low_confidence"));
    a.confidence = 0.9;
    QVERIFY(rankSuggestions(a, {{"1", 0.9, ""}}, {}, 0.8).empty());
  }

  void the_roi_maps_to_the_most_confident_measured_point_near_it() {
    plan::Scene scene;
    plan::SceneObject mug;
    mug.name = "mug";
    mug.markerPx = {100, 100};
    mug.marker = {0.1, 0.2, 0.3};
    mug.confidence = 0.5;
    mug.candidates = {{{110, 100}, {0.11, 0.2, 0.3}, 0.8}, {{300, 300}, {0.5, 0.5, 0.5}, 0.99}};
    scene.objects = {mug};
    const RoiPoint near = mapRoi({105, 102}, scene, 40);
    QVERIFY(near.measured);
    QCOMPARE(near.confidence, 0.8);  // not the nearer marker: the more confident candidate
    QCOMPARE(near.object, std::string("mug"));
    QVERIFY((near.base - Eigen::Vector3d(0.11, 0.2, 0.3)).norm() < 1e-12);
    QVERIFY(!mapRoi({600, 10}, scene, 40).measured);
    QVERIFY(!mapRoi({std::nan(""), 10}, scene, 40).measured);
  }
};

GW_TEST_APPLESS_MAIN(FeedbackTest)

}  // namespace feedback_test

#include "feedback_test.moc"
