// The JSON Schema validator: each keyword accepts what it should, refuses what it should, and says
// where the problem is.
#include "models/json_schema.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace json_schema_test {

using nlohmann::json;

class JsonSchemaTest : public QObject {
  Q_OBJECT

 private slots:
  void keyword_accepts_or_refuses_data();
  void keyword_accepts_or_refuses();
  void problems_name_the_path_of_the_bad_value();
  void refs_resolve_through_defs_and_cycles_stay_bounded();
  void one_of_refuses_a_value_matching_two_forms();
  void none_of_any_of_reports_the_closest_form();
  void server_copy_drops_extension_keys();
  void a_schema_that_is_not_an_object_is_refused();
  void problems_stop_at_the_limit();
};

void JsonSchemaTest::keyword_accepts_or_refuses_data() {
  QTest::addColumn<QString>("schema");
  QTest::addColumn<QString>("value");
  QTest::addColumn<bool>("valid");
  auto row = [](const char* name, const char* schema, const char* value, bool valid) {
    QTest::newRow(name) << QString(schema) << QString(value) << valid;
  };
  row("type string ok", R"({"type":"string"})", R"("a")", true);
  row("type string refuses number", R"({"type":"string"})", "1", false);
  row("integer accepts 3.0", R"({"type":"integer"})", "3.0", true);
  row("integer refuses 3.5", R"({"type":"integer"})", "3.5", false);
  row("number accepts integer", R"({"type":"number"})", "3", true);
  row("type list", R"({"type":["integer","string"]})", R"("x")", true);
  row("type list refuses", R"({"type":["integer","string"]})", "null", false);
  row("nullable accepts null", R"({"type":"string","nullable":true})", "null", true);
  row("type null", R"({"type":"null"})", "null", true);
  row("enum ok", R"({"enum":["a","b"]})", R"("b")", true);
  row("enum refuses", R"({"enum":["a","b"]})", R"("c")", false);
  row("const", R"({"const":3})", "4", false);
  row("required missing", R"({"type":"object","required":["a"]})", "{}", false);
  row("additional false", R"({"type":"object","properties":{"a":{}},"additionalProperties":false})", R"({"a":1,"b":2})", false);
  row("additional schema", R"({"type":"object","additionalProperties":{"type":"integer"}})", R"({"a":1,"b":"x"})", false);
  row("additional default allows", R"({"type":"object","properties":{"a":{}}})", R"({"b":2})", true);
  row("min items", R"({"type":"array","minItems":1})", "[]", false);
  row("max items", R"({"type":"array","maxItems":1})", "[1,2]", false);
  row("items", R"({"type":"array","items":{"type":"number"}})", R"([1,"2"])", false);
  row("min length counts characters", R"({"type":"string","minLength":2})", R"("é")", false);
  row("max length counts characters", R"({"type":"string","maxLength":2})", R"("éé")", true);
  row("minimum", R"({"minimum":0})", "-1", false);
  row("maximum", R"({"maximum":2})", "2", true);
  row("exclusive maximum", R"({"exclusiveMaximum":2})", "2", false);
  row("all of", R"({"allOf":[{"type":"object","required":["a"]},{"required":["b"]}]})", R"({"a":1})", false);
  row("any of", R"({"anyOf":[{"type":"string"},{"type":"integer"}]})", "5", true);
  row("one of", R"({"oneOf":[{"type":"string"},{"type":"integer"}]})", "5.5", false);
  row("not", R"({"not":{"type":"string"}})", R"("s")", false);
  row("false schema", "false", "1", false);
  row("true schema", "true", "1", true);
  row("annotations ignored", R"({"description":"d","format":"uri","x-foo":1,"default":2})", "1", true);
}

void JsonSchemaTest::keyword_accepts_or_refuses() {
  QFETCH(QString, schema);
  QFETCH(QString, value);
  QFETCH(bool, valid);
  auto s = gw::models::JsonSchema::fromJson(json::parse(schema.toStdString()), "test");
  QVERIFY2(s.ok(), s.error().c_str());
  const auto problems = s->validate(json::parse(value.toStdString()));
  QVERIFY2(problems.empty() == valid, problems.empty() ? "accepted" : problems.front().c_str());
}

void JsonSchemaTest::problems_name_the_path_of_the_bad_value() {
  auto s = gw::models::JsonSchema::fromJson(json::parse(R"({"type":"object","properties":{"task_steps":{"type":"array",
      "items":{"type":"object","properties":{"action":{"type":"string"}}}}}})"), "plan");
  const auto problems = s->validate(json::parse(R"({"task_steps":[{"action":"a"},{"action":"b"},{"action":3}]})"));
  QCOMPARE(problems.size(), std::size_t(1));
  QCOMPARE(QString::fromStdString(problems[0]), QString("at /task_steps/2/action: expected string, got integer"));
}

void JsonSchemaTest::refs_resolve_through_defs_and_cycles_stay_bounded() {
  auto s = gw::models::JsonSchema::fromJson(json::parse(R"({"$ref":"#/$defs/Node","$defs":{"Node":{"type":"object",
      "properties":{"next":{"$ref":"#/$defs/Node"},"v":{"type":"integer"}}}}})"), "list");
  QVERIFY(s->accepts(json::parse(R"({"v":1,"next":{"v":2,"next":{"v":3}}})")));
  QVERIFY(!s->accepts(json::parse(R"({"v":1,"next":{"v":"two"}})")));
  auto loop = gw::models::JsonSchema::fromJson(json::parse(R"({"$ref":"#/$defs/A","$defs":{"A":{"$ref":"#/$defs/A"}}})"), "loop");
  const auto problems = loop->validate(1);
  QVERIFY(!problems.empty());
  QVERIFY(problems[0].find("nested deeper") != std::string::npos);
  auto dangling = gw::models::JsonSchema::fromJson(json::parse(R"({"$ref":"#/$defs/Missing"})"), "dangling");
  QVERIFY(dangling->validate(1).at(0).find("unresolved reference") != std::string::npos);
}

void JsonSchemaTest::one_of_refuses_a_value_matching_two_forms() {
  auto s = gw::models::JsonSchema::fromJson(json::parse(R"({"oneOf":[{"type":"number"},{"type":"integer"}]})"), "t");
  const auto problems = s->validate(3);
  QCOMPARE(problems.size(), std::size_t(1));
  QVERIFY(problems[0].find("exactly one") != std::string::npos);
}

void JsonSchemaTest::none_of_any_of_reports_the_closest_form() {
  auto s = gw::models::JsonSchema::fromJson(json::parse(R"({"properties":{"content":{"anyOf":[{"type":"string"},
      {"type":"array","items":{"type":"object","properties":{"type":{"enum":["text","image_url"]}}}}]}}})"), "t");
  const auto problems = s->validate(json::parse(R"({"content":[{"type":"img"}]})"));
  QCOMPARE(problems.size(), std::size_t(1));
  QVERIFY2(problems[0].find("at /content/0/type") != std::string::npos, problems[0].c_str());
}

void JsonSchemaTest::server_copy_drops_extension_keys() {
  const json schema = json::parse(R"({"$schema":"x","type":"object","x-aliases":["a"],
      "properties":{"a":{"type":"string","x-aliases":["b"]}}})");
  const json sent = gw::models::schemaForServer(schema);
  QVERIFY(!sent.contains("x-aliases"));
  QVERIFY(!sent.contains("$schema"));
  QVERIFY(!sent["properties"]["a"].contains("x-aliases"));
  QCOMPARE(sent["properties"]["a"]["type"].get<std::string>(), std::string("string"));
}

void JsonSchemaTest::a_schema_that_is_not_an_object_is_refused() {
  QVERIFY(!gw::models::JsonSchema::fromJson(json::array(), "list").ok());
  const auto missing = gw::models::JsonSchema::load(std::string(gw::test::scratchDir()) + "/no-such.schema.json");
  QVERIFY(!missing.ok());
  QVERIFY(missing.error().find("no such file") != std::string::npos);
}

void JsonSchemaTest::problems_stop_at_the_limit() {
  auto s = gw::models::JsonSchema::fromJson(json::parse(R"({"type":"array","items":{"type":"string"}})"), "t");
  json many = json::array();
  for (int i = 0; i < 1000; ++i) many.push_back(i);
  QCOMPARE(s->validate(many, 5).size(), std::size_t(5));
}

GW_TEST_GUILESS_MAIN(JsonSchemaTest)

}  // namespace json_schema_test

#include "json_schema_test.moc"
