// Answer parsing: the JSON object is found in bare, fenced and prose-wrapped replies, hostile
// replies are bounded, the paper's spelling variants map onto the schema, and errors are classed.
#include "core/files.h"
#include "models/answer.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace answer_test {

using nlohmann::json;

namespace {

json schemaFile(const char* name) {
  auto text = gw::readFile(std::string(GW_SOURCE_DIR) + "/prompts/" + name);
  return json::parse(text.value());
}

}  // namespace

class AnswerTest : public QObject {
  Q_OBJECT

 private slots:
  void finds_the_json_object_data();
  void finds_the_json_object();
  void refuses_replies_without_a_usable_object_data();
  void refuses_replies_without_a_usable_object();
  void maps_supervisor_spelling_variants_onto_the_schema_data();
  void maps_supervisor_spelling_variants_onto_the_schema();
  void maps_plan_variants_but_keeps_action_text_as_written();
  void classes_an_unparsable_answer_and_a_schema_violation();
  void accepts_free_text_when_no_schema_is_asked();
  void excerpts_are_single_line_and_bounded();
};

void AnswerTest::finds_the_json_object_data() {
  QTest::addColumn<QString>("raw");
  QTest::newRow("bare") << R"({"a": 1})";
  QTest::newRow("surrounded by whitespace") << "\n\n  {\"a\": 1}  \n";
  QTest::newRow("json fence") << "Here is the plan:\n```json\n{\"a\": 1}\n```\nGood luck.";
  QTest::newRow("plain fence") << "```\n{\"a\": 1}\n```";
  QTest::newRow("prose around") << "Sure! The answer is {\"a\": 1} as requested.";
  QTest::newRow("braces in strings") << "Result: {\"a\": 1, \"note\": \"use } and { freely\"} done";
  QTest::newRow("think block first") << "<think>maybe {\"a\": 2}? no.</think>\n{\"a\": 1}";
  QTest::newRow("broken brace in prose first") << "I think {this} is it: {\"a\": 1}";
  QTest::newRow("fence not json, then json") << "```python\nprint(1)\n```\n{\"a\": 1}";
}

void AnswerTest::finds_the_json_object() {
  QFETCH(QString, raw);
  auto parsed = gw::models::extractJsonObject(raw.toStdString());
  QVERIFY2(parsed.ok(), parsed.error().c_str());
  QCOMPARE(parsed->value("a", 0), 1);
}

void AnswerTest::refuses_replies_without_a_usable_object_data() {
  QTest::addColumn<QString>("raw");
  QTest::addColumn<QString>("reason");
  QTest::newRow("empty") << "   " << "empty";
  QTest::newRow("prose only") << "I cannot see the image." << "no JSON object";
  QTest::newRow("invalid json") << "{\"a\": 1,, }" << "does not parse";
  QTest::newRow("single quotes") << "{'a': 1}" << "does not parse";
  QTest::newRow("array only") << "[1, 2, 3]" << "no JSON object";
  QTest::newRow("too deep") << QString("{\"a\":") + QString("[").repeated(200) + QString("]").repeated(200) + "}"
                            << "nested";
}

void AnswerTest::refuses_replies_without_a_usable_object() {
  QFETCH(QString, raw);
  QFETCH(QString, reason);
  auto parsed = gw::models::extractJsonObject(raw.toStdString());
  QVERIFY(!parsed.ok());
  QVERIFY2(parsed.error().find(reason.toStdString()) != std::string::npos, parsed.error().c_str());
}

void AnswerTest::maps_supervisor_spelling_variants_onto_the_schema_data() {
  QTest::addColumn<QString>("raw");
  QTest::addColumn<double>("confidence");
  QTest::newRow("canonical") << R"({"Feedback":"ok","Suggestions":[],"Confidence":0.9,"PromptForVLM":"p"})" << 0.9;
  QTest::newRow("Prompt for VLM") << R"({"Feedback":"ok","Suggestions":[],"Confidence":0.9,"Prompt for VLM":"p"})" << 0.9;
  QTest::newRow("Confidence as Value object")
      << R"({"Feedback":"ok","Suggestions":[],"Confidence":{"Value":0.75},"PromptForVLM":"p"})" << 0.75;
  QTest::newRow("lower case and string number")
      << R"({"feedback":"ok","suggestions":[{"ID":1,"Text":"t","Confidence":"0.5"}],"confidence":"0.6","prompt_for_vlm":"p"})" << 0.6;
  QTest::newRow("Value object with a reason")
      << R"({"Feedback":"ok","Suggestions":[],"Confidence":{"value":0.4,"reason":"r"},"PromptForVLM":"p"})" << 0.4;
  QTest::newRow("percent") << R"({"Feedback":"ok","Suggestions":[],"Confidence":"80%","vlm_prompt":"p"})" << 0.8;
}

void AnswerTest::maps_supervisor_spelling_variants_onto_the_schema() {
  QFETCH(QString, raw);
  QFETCH(double, confidence);
  const auto check = gw::models::interpretAnswer(raw.toStdString(), schemaFile("supervisor.schema.json"), "the SLM");
  QVERIFY2(check.error.empty(), check.error.c_str());
  QCOMPARE(check.parsed["PromptForVLM"].get<std::string>(), std::string("p"));
  QCOMPARE(check.parsed["Confidence"].get<double>(), confidence);
}

void AnswerTest::maps_plan_variants_but_keeps_action_text_as_written() {
  const std::string raw = R"RAW(```json
{"sceneDescription": {"objects": [{"name": "mug", "position": {"x": 0.4, "y": 0.1, "z": 0.05}}]},
 "steps": [{"id": 1, "action": "moveTo(0.4, 0.1, 0.15)"}, {"step_id": "2", "action": "grasp('mug')"}],
 "issues": [], "complete": true}
```)RAW";
  const auto check = gw::models::interpretAnswer(raw, schemaFile("vlm_iterative.schema.json"), "the VLM");
  QVERIFY2(check.error.empty(), check.error.c_str());
  QCOMPARE(check.parsed["task_steps"][0]["action"].get<std::string>(), std::string("moveTo(0.4, 0.1, 0.15)"));
  QCOMPARE(check.parsed["task_steps"][1]["step_id"].get<int>(), 2);
  QCOMPARE(check.parsed["scene_description"]["objects"][0]["position"], json::parse("[0.4, 0.1, 0.05]"));
  QCOMPARE(check.parsed["flag"].get<int>(), 1);
}

void AnswerTest::classes_an_unparsable_answer_and_a_schema_violation() {
  const json schema = schemaFile("vlm_direct.schema.json");
  const auto prose = gw::models::interpretAnswer("I would move the mug.", schema, "the model 'x'");
  QVERIFY(prose.parsed.is_null());
  QVERIFY2(prose.error.rfind("unparsable answer: the model 'x'", 0) == 0, prose.error.c_str());
  QVERIFY(prose.error.find("I would move the mug.") != std::string::npos);
  const auto wrong = gw::models::interpretAnswer(R"({"scene_description":{"objects":[]},"task_steps":[{"step_id":1,"action":7}]})",
                                         schema, "the model 'x'");
  QVERIFY(!wrong.parsed.is_null());
  QVERIFY2(wrong.error.rfind("schema violation:", 0) == 0, wrong.error.c_str());
  QVERIFY2(wrong.error.find("/task_steps/0/action") != std::string::npos, wrong.error.c_str());
}

void AnswerTest::accepts_free_text_when_no_schema_is_asked() {
  const auto check = gw::models::interpretAnswer("just words", nullptr, "m");
  QVERIFY(check.error.empty());
  QVERIFY(check.parsed.is_null());
  const auto withJson = gw::models::interpretAnswer("x {\"k\": true} y", nullptr, "m");
  QVERIFY(withJson.parsed["k"].get<bool>());
}

void AnswerTest::excerpts_are_single_line_and_bounded() {
  const std::string e = gw::models::excerpt("line one\nline\ttwo\x01 and a long tail " + std::string(500, 'x'), 40);
  QVERIFY(e.find('\n') == std::string::npos);
  QVERIFY(e.find('\x01') == std::string::npos);
  QVERIFY(e.size() <= 43);
  QVERIFY(e.size() >= 3 && e.compare(e.size() - 3, 3, "...") == 0);
  QVERIFY(gw::models::excerpt("\xC3\xA9\xC3\xA9\xC3\xA9", 3).find("\xC3...") == std::string::npos);
}

GW_TEST_GUILESS_MAIN(AnswerTest)

}  // namespace answer_test

#include "answer_test.moc"
