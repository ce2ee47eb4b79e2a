// Model answers in the shapes real models write are read, not refused: a flag written as true,
// "complete", "done" or "1"; a step_id as a number or a string; a coordinate, or a whole
// position, written as a string. Action texts stay strict: an action that is not a string is
// still a schema violation.
#include "models/answer.h"
#include "support/chat_fixtures.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace lenient_answer_test {

using nlohmann::json;

namespace {

json planWith(const json& flag, const json& stepId, const json& position, const json& action) {
  json plan = {{"scene_description", {{"objects", {{{"name", "mug"}, {"position", position}}}}}},
               {"task_steps", {{{"step_id", stepId}, {"action", action}}}},
               {"issues", json::array()}};
  if (!flag.is_null()) plan["flag"] = flag;
  return plan;
}

}  // namespace

class LenientAnswerTest : public QObject {
  Q_OBJECT

 private slots:
  // Where the schema wants a whole number, 3.0 (or "3") is taken as 3, but 2.5 stays 2.5 so that
  // validation refuses it: a fraction is never cut to a whole number behind the model's back.
  void only_whole_numbers_become_integers() {
    const json schema = json::parse(R"({"type": "object", "properties": {"n": {"type": "integer"},
                                        "x": {"type": "number"}}})");
    const json whole = gw::models::normalizeToSchema(json::parse(R"({"n": 3.0, "x": "2.5"})"), schema);
    QVERIFY(whole["n"].is_number_integer());
    QCOMPARE(whole["n"].get<long long>(), 3LL);
    QCOMPARE(whole["x"].get<double>(), 2.5);
    const json fraction = gw::models::normalizeToSchema(json::parse(R"({"n": 2.5})"), schema);
    QVERIFY(fraction["n"].is_number_float());
    QCOMPARE(fraction["n"].get<double>(), 2.5);
    const json text = gw::models::normalizeToSchema(json::parse(R"({"n": "2.5"})"), schema);
    QCOMPARE(text["n"].get<double>(), 2.5);
    const auto check = gw::models::interpretAnswer(R"({"n": 2.5})", schema, "the model");
    QVERIFY2(check.error.find("schema violation") == 0, check.error.c_str());
  }

  void answers_in_the_shapes_models_write_are_read_data();
  void answers_in_the_shapes_models_write_are_read();
  void action_texts_and_unknown_flag_words_stay_strict_data();
  void action_texts_and_unknown_flag_words_stay_strict();
};

void LenientAnswerTest::answers_in_the_shapes_models_write_are_read_data() {
  QTest::addColumn<QString>("flag");
  QTest::addColumn<QString>("stepId");
  QTest::addColumn<QString>("position");
  QTest::addColumn<int>("expectedFlag");
  const QString pos = "[0.45, 0.1, 0.3]";
  QTest::newRow("flag true") << "true" << "1" << pos << 1;
  QTest::newRow("flag false") << "false" << "1" << pos << 0;
  QTest::newRow("flag \"complete\"") << "\"complete\"" << "1" << pos << 1;
  QTest::newRow("flag \"Completed\"") << "\"Completed\"" << "1" << pos << 1;
  QTest::newRow("flag \"done\"") << "\"done\"" << "1" << pos << 1;
  QTest::newRow("flag \"incomplete\"") << "\"incomplete\"" << "1" << pos << 0;
  QTest::newRow("flag \"in progress\"") << "\"in progress\"" << "1" << pos << 0;
  QTest::newRow("flag \"1\"") << "\"1\"" << "1" << pos << 1;
  QTest::newRow("flag \"0\"") << "\"0\"" << "1" << pos << 0;
  QTest::newRow("flag 1.0") << "1.0" << "1" << pos << 1;
  QTest::newRow("step_id a string") << "1" << "\"2\"" << pos << 1;
  QTest::newRow("step_id a float") << "1" << "2.0" << pos << 1;
  QTest::newRow("a coordinate as a string") << "1" << "1" << "[\"0.45\", 0.1, \"0.3\"]" << 1;
  QTest::newRow("a position as one string") << "1" << "1" << "\"[0.45, 0.1, 0.3]\"" << 1;
  QTest::newRow("a position as a bare list") << "1" << "1" << "\"0.45, 0.1, 0.3\"" << 1;
  QTest::newRow("a position as {x, y, z}") << "1" << "1" << "{\"x\": 0.45, \"y\": \"0.1\", \"z\": 0.3}" << 1;
}

void LenientAnswerTest::answers_in_the_shapes_models_write_are_read() {
  QFETCH(QString, flag);
  QFETCH(QString, stepId);
  QFETCH(QString, position);
  QFETCH(int, expectedFlag);
  const json plan = planWith(json::parse(flag.toStdString()), json::parse(stepId.toStdString()),
                             json::parse(position.toStdString()), "move_to([0.45, 0.10, 0.30])");
  const auto check = gw::models::interpretAnswer(plan.dump(), gw::test::promptSchema("vlm_direct.schema.json"), "test");
  QVERIFY2(check.error.empty(), check.error.c_str());
  QCOMPARE(check.parsed["flag"].get<int>(), expectedFlag);
  QVERIFY(check.parsed["task_steps"][0]["step_id"].is_number_integer());
  const json& p = check.parsed["scene_description"]["objects"][0]["position"];
  QVERIFY2(p.is_array() && p.size() == 3, p.dump().c_str());
  QCOMPARE(p[0].get<double>(), 0.45);
  QCOMPARE(p[2].get<double>(), 0.3);
  QCOMPARE(check.parsed["task_steps"][0]["action"].get<std::string>(), std::string("move_to([0.45, 0.10, 0.30])"));
}

void LenientAnswerTest::action_texts_and_unknown_flag_words_stay_strict_data() {
  QTest::addColumn<QString>("flag");
  QTest::addColumn<QString>("action");
  QTest::addColumn<QString>("expected");
  QTest::newRow("an action as a number") << "1" << "5" << "action";
  QTest::newRow("an action as a list") << "1" << "[\"move_to\", 0.4]" << "action";
  QTest::newRow("a flag word that means neither") << "\"maybe\"" << "\"release()\"" << "flag";
  QTest::newRow("a flag of 2") << "2" << "\"release()\"" << "flag";
}

void LenientAnswerTest::action_texts_and_unknown_flag_words_stay_strict() {
  QFETCH(QString, flag);
  QFETCH(QString, action);
  QFETCH(QString, expected);
  const json plan = planWith(json::parse(flag.toStdString()), 1, json::array({0.4, 0.1, 0.3}),
                             json::parse(action.toStdString()));
  const auto check = gw::models::interpretAnswer(plan.dump(), gw::test::promptSchema("vlm_direct.schema.json"), "test");
  QVERIFY2(check.error.rfind("schema violation:", 0) == 0, check.error.c_str());
  QVERIFY2(QString::fromStdString(check.error).contains(expected), check.error.c_str());
  // An action that was a string is passed on exactly as written.
  if (action.startsWith('"')) QCOMPARE(check.parsed["task_steps"][0]["action"], json::parse(action.toStdString()));
}

GW_TEST_GUILESS_MAIN(LenientAnswerTest)

}  // namespace lenient_answer_test

#include "lenient_answer_test.moc"
