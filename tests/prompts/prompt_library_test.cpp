// The prompt library: the shipped templates and schemas load from prompts/, an operator's
// override folder replaces single files without a rebuild, and bad template files or names are
// refused with the file and line.
#include "core/files.h"
#include "models/json_schema.h"
#include "prompts/prompt_library.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <filesystem>

namespace prompt_library_test {

namespace fs = std::filesystem;

namespace {

std::string freshFolder(const std::string& name) {
  const std::string dir = std::string(gw::test::scratchDir()) + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

gw::prompts::PromptLibrary builtin() { return gw::prompts::PromptLibrary({std::string(GW_SOURCE_DIR) + "/prompts"}); }

}  // namespace

class PromptLibraryTest : public QObject {
  Q_OBJECT

 private slots:
  void shipped_templates_load_with_their_schemas_data();
  void shipped_templates_load_with_their_schemas();
  void the_builtin_folder_is_found_without_configuration();
  void an_override_folder_replaces_one_template_and_keeps_the_rest();
  void the_environment_names_an_override_folder();
  void a_missing_override_folder_is_an_error();
  void a_missing_template_names_the_folders_searched();
  void bad_template_files_are_refused_with_the_line_data();
  void bad_template_files_are_refused_with_the_line();
  void names_that_leave_the_folder_are_refused();
};

void PromptLibraryTest::shipped_templates_load_with_their_schemas_data() {
  QTest::addColumn<QString>("name");
  QTest::addColumn<QString>("schema");
  QTest::newRow("direct") << "direct" << "vlm_direct.schema.json";
  QTest::newRow("iterative") << "iterative" << "vlm_iterative.schema.json";
  QTest::newRow("cot") << "cot" << "vlm_cot.schema.json";
  QTest::newRow("supervisor") << "supervisor" << "supervisor.schema.json";
}

void PromptLibraryTest::shipped_templates_load_with_their_schemas() {
  QFETCH(QString, name);
  QFETCH(QString, schema);
  const auto library = builtin();
  auto t = library.loadTemplate(name.toStdString());
  QVERIFY2(t.ok(), t.error().c_str());
  QCOMPARE(QString::fromStdString(t->schemaFile), schema);
  QVERIFY(!t->system.names().empty() || name == "direct" || name == "iterative" || name == "cot" ||
          name == "supervisor");
  QVERIFY(!t->user.names().empty());
  auto s = library.loadSchema(t->schemaFile);
  QVERIFY2(s.ok(), s.error().c_str());
  QCOMPARE((*s)["type"].get<std::string>(), std::string("object"));
  QVERIFY(gw::models::JsonSchema::fromJson(*s, t->schemaFile).ok());
}

void PromptLibraryTest::the_builtin_folder_is_found_without_configuration() {
  qunsetenv("GROUNDWORK_PROMPTS_DIR");
  auto library = gw::prompts::PromptLibrary::standard();
  QVERIFY2(library.ok(), library.error().c_str());
  QVERIFY(fs::exists(library->folders().back() + "/direct.prompt"));
  QVERIFY(library->loadTemplate("direct").ok());
}

void PromptLibraryTest::an_override_folder_replaces_one_template_and_keeps_the_rest() {
  const std::string dir = freshFolder("override");
  QVERIFY(gw::writeFile(dir + "/direct.prompt", "@@ schema vlm_direct.schema.json\n@@ user\nOPERATOR: {{task}}\n").ok());
  auto library = gw::prompts::PromptLibrary::standard(dir);
  QVERIFY2(library.ok(), library.error().c_str());
  auto direct = library->loadTemplate("direct");
  QVERIFY2(direct.ok(), direct.error().c_str());
  QCOMPARE(direct->path, dir + "/direct.prompt");
  QCOMPARE(*direct->user.render({{"task", "t"}}), std::string("OPERATOR: t"));
  auto iterative = library->loadTemplate("iterative");
  QVERIFY(iterative.ok());
  QVERIFY(iterative->path.find(dir) == std::string::npos);
  QVERIFY(library->loadSchema("vlm_direct.schema.json").ok());  // found in the built-in folder
}

void PromptLibraryTest::the_environment_names_an_override_folder() {
  const std::string dir = freshFolder("environment");
  QVERIFY(gw::writeFile(dir + "/supervisor.prompt", "@@ user\nENV {{task}}\n").ok());
  qputenv("GROUNDWORK_PROMPTS_DIR", QByteArray::fromStdString(dir));
  auto library = gw::prompts::PromptLibrary::standard();
  qunsetenv("GROUNDWORK_PROMPTS_DIR");
  QVERIFY2(library.ok(), library.error().c_str());
  QCOMPARE(library->loadTemplate("supervisor")->path, dir + "/supervisor.prompt");
}

void PromptLibraryTest::a_missing_override_folder_is_an_error() {
  auto library = gw::prompts::PromptLibrary::standard(std::string(gw::test::scratchDir()) + "/no-such-folder");
  QVERIFY(!library.ok());
  QVERIFY(library.error().find("prompt folder does not exist") != std::string::npos);
}

void PromptLibraryTest::a_missing_template_names_the_folders_searched() {
  auto t = builtin().loadTemplate("zero_shot");
  QVERIFY(!t.ok());
  QVERIFY2(t.error().find("no prompt template zero_shot.prompt in " + std::string(GW_SOURCE_DIR) + "/prompts") !=
               std::string::npos,
           t.error().c_str());
}

void PromptLibraryTest::bad_template_files_are_refused_with_the_line_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("error");
  QTest::newRow("text before a section") << "hello\n@@ user\nx" << "bad.prompt line 1: text before";
  QTest::newRow("unknown directive") << "@@ user\nx\n@@ assistant\n" << "line 3: unknown directive";
  QTest::newRow("no user section") << "@@ system\nx\n" << "no '@@ user' section";
  QTest::newRow("two user sections") << "@@ user\na\n@@ user\nb\n" << "line 3: a second '@@ user'";
  QTest::newRow("template error carries the file line") << "{{! ok }}\n@@ user\nfine\n{{#open}}\n" << "bad.prompt line 4";
}

void PromptLibraryTest::bad_template_files_are_refused_with_the_line() {
  QFETCH(QString, text);
  QFETCH(QString, error);
  auto t = gw::prompts::parsePromptTemplate(text.toStdString(), "bad", "bad.prompt");
  QVERIFY(!t.ok());
  QVERIFY2(t.error().find(error.toStdString()) != std::string::npos, t.error().c_str());
}

void PromptLibraryTest::names_that_leave_the_folder_are_refused() {
  const auto library = builtin();
  QVERIFY(!library.loadTemplate("../CMakeLists").ok());
  QVERIFY(!library.loadSchema("../../etc/passwd").ok());
  QCOMPARE(library.locate(".hidden"), std::string());
}

GW_TEST_GUILESS_MAIN(PromptLibraryTest)

}  // namespace prompt_library_test

#include "prompt_library_test.moc"
