// The prompt template language: values, lists, conditions and comments render as documented,
// section-only lines vanish, and every mistake is reported with its file and line.
#include "prompts/text_template.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace text_template_test {

using nlohmann::json;

class TextTemplateTest : public QObject {
  Q_OBJECT

 private slots:
  void renders_data();
  void renders();
  void reports_mistakes_with_file_and_line_data();
  void reports_mistakes_with_file_and_line();
  void lists_the_names_it_uses();
  void refuses_oversized_templates_and_output();
};

void TextTemplateTest::renders_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("context");
  QTest::addColumn<QString>("expected");
  auto row = [](const char* name, const char* text, const char* context, const char* expected) {
    QTest::newRow(name) << QString(text) << QString(context) << QString::fromUtf8(expected);
  };
  row("value", "Task: {{task}}.", R"({"task":"pick up the mug"})", "Task: pick up the mug.");
  row("dotted value", "{{c.max}} N", R"({"c":{"max":10}})", "10 N");
  row("number and list", "{{n}} {{p}}", R"({"n":0.5,"p":[1,2]})", "0.5 [1,2]");
  row("unicode kept", "{{t}}", R"({"t":"tasse à café"})", "tasse à café");
  row("list section", "{{#m}}[{{name}}]{{/m}}", R"({"m":[{"name":"a"},{"name":"b"}]})", "[a][b]");
  row("current element", "{{#xs}}{{.}};{{/xs}}", R"({"xs":["a","b"]})", "a;b;");
  row("outer name inside a section", "{{#m}}{{name}}/{{task}} {{/m}}", R"({"task":"t","m":[{"name":"a"}]})", "a/t ");
  row("truthy section", "{{#f}}yes{{/f}}", R"({"f":true})", "yes");
  row("falsy values skip", "{{#a}}1{{/a}}{{#b}}2{{/b}}{{#c}}3{{/c}}{{#d}}4{{/d}}{{#e}}5{{/e}}",
      R"({"a":false,"b":null,"c":"","d":[]})", "");
  row("inverted", "{{^m}}none{{/m}}{{^x}}!{{/x}}", R"({"m":[],"x":1})", "none");
  row("object section", "{{#c}}{{max}}{{/c}}", R"({"c":{"max":3}})", "3");
  row("comment", "a{{! not shown }}b", "{}", "ab");
  row("standalone section lines vanish", "before\n{{#m}}\n- {{.}}\n{{/m}}\nafter", R"({"m":["x","y"]})",
      "before\n- x\n- y\nafter");
  row("indented standalone lines vanish", "a\n  {{#f}}  \nb\n  {{/f}}\nc", R"({"f":true})", "a\nb\nc");
  row("inline section keeps its line", "x {{#f}}y{{/f}} z\n", R"({"f":true})", "x y z\n");
  row("nested", "{{#a}}{{#b}}{{v}}{{/b}}{{/a}}", R"({"a":{"b":[{"v":1},{"v":2}]}})", "12");
}

void TextTemplateTest::renders() {
  QFETCH(QString, text);
  QFETCH(QString, context);
  QFETCH(QString, expected);
  auto t = gw::prompts::TextTemplate::parse(text.toStdString(), "test.prompt");
  QVERIFY2(t.ok(), t.error().c_str());
  auto out = t->render(json::parse(context.toStdString()));
  QVERIFY2(out.ok(), out.error().c_str());
  QCOMPARE(QString::fromStdString(*out), expected);
}

void TextTemplateTest::reports_mistakes_with_file_and_line_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("error");
  QTest::newRow("unknown name") << "line one\nline {{taks}}" << "direct.prompt line 11: no value for {{taks}}";
  QTest::newRow("unknown dotted name") << "{{constraints.max}}" << "line 10: no value for {{constraints.max}}";
  QTest::newRow("unclosed section") << "a\n{{#markers}}\nb" << "line 11: {{#markers}} is never closed";
  QTest::newRow("wrong close") << "{{#a}}{{/b}}" << "{{/b}} where {{/a}} was expected";
  QTest::newRow("close without open") << "x\n\n{{/a}}" << "line 12: {{/a}} closes nothing";
  QTest::newRow("unterminated tag") << "{{task" << "'{{' without a closing '}}'";
  QTest::newRow("empty tag") << "{{ }}" << "a tag without a name";
}

void TextTemplateTest::reports_mistakes_with_file_and_line() {
  QFETCH(QString, text);
  QFETCH(QString, error);
  auto t = gw::prompts::TextTemplate::parse(text.toStdString(), "prompts/direct.prompt", 10);
  std::string message;
  if (!t) {
    message = t.error();
  } else {
    auto out = t->render(json::parse(R"({"task":"t","constraints":{},"a":1})"));
    QVERIFY(!out.ok());
    message = out.error();
  }
  QVERIFY2(message.find(error.toStdString()) != std::string::npos, message.c_str());
}

void TextTemplateTest::lists_the_names_it_uses() {
  auto t = gw::prompts::TextTemplate::parse("{{task}} {{#markers}}{{name}}{{/markers}} {{task}}", "t");
  QCOMPARE(t->names(), (std::vector<std::string>{"task", "markers", "name"}));
}

void TextTemplateTest::refuses_oversized_templates_and_output() {
  QVERIFY(!gw::prompts::TextTemplate::parse(std::string(2u << 20, 'x'), "big").ok());
  auto t = gw::prompts::TextTemplate::parse("{{#xs}}{{big}}{{/xs}}", "t");
  json context = {{"big", std::string(1u << 20, 'y')}, {"xs", json::array()}};
  for (int i = 0; i < 10; ++i) context["xs"].push_back(i);
  auto out = t->render(context);
  QVERIFY(!out.ok());
  QVERIFY(out.error().find("larger than") != std::string::npos);
  std::string deep;
  for (int i = 0; i < 40; ++i) deep += "{{#a}}";
  QVERIFY(gw::prompts::TextTemplate::parse(deep, "t").error().find("nested deeper") != std::string::npos);
}

GW_TEST_GUILESS_MAIN(TextTemplateTest)

}  // namespace text_template_test

#include "text_template_test.moc"
