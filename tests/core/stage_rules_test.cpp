// The stage rules of cmake/stages.cmake (pipeline/CMakeLists.txt), each broken on purpose in a
// tiny project that includes the same file as the pipeline does: three stages (base; mid uses
// base; top uses mid and base). The good project configures (each stage after what it uses) and
// builds; an include of a stage not in USES stops the build step and the configure step with the
// file and line; a cycle, an unknown stage in USES and a stage named in LINKS stop the configure
// step. After the plants are taken out the project configures again, so each failure is the
// plant's and not a broken fixture's.
#include <QDir>
#include <QFile>
#include <QProcess>
#include <QtTest/QtTest>

#include <map>
#include "support/scratch.h"
#include "support/test_main.h"

namespace stage_rules_test {

namespace {

struct Ran {
  int code = -1;
  QString output;  // stdout and stderr together
};

Ran run(const QStringList& args, int timeoutMs = 180000) {
  QProcess p;
  p.setProcessChannelMode(QProcess::MergedChannels);
  p.start(QStringLiteral(GW_CMAKE_COMMAND), args);
  if (!p.waitForFinished(timeoutMs)) p.kill();
  p.waitForFinished(5000);
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, QString::fromLocal8Bit(p.readAll())};
}

bool writeText(const QString& path, const QString& text) {
  QDir().mkpath(QFileInfo(path).absolutePath());
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) return false;
  return f.write(text.toUtf8()) == text.toUtf8().size();
}

QString stageCMake(const QString& name, const QString& uses, const QString& links = {}) {
  QString call = "gw_add_stage(" + name + "\n";
  if (!uses.isEmpty()) call += "  USES " + uses + "\n";
  call += "  SOURCES " + name + ".cpp";
  if (!links.isEmpty()) call += "\n  LINKS " + links;
  return call + ")\n";
}

}  // namespace

class StageRulesTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    QDir(root_).removeRecursively();
    QVERIFY(QDir().mkpath(src_));
    QVERIFY(writeText(src_ + "/CMakeLists.txt",
                      "cmake_minimum_required(VERSION 3.22)\n"
                      "project(StageRulesFixture LANGUAGES CXX)\n"
                      "include(" GW_SOURCE_DIR "/cmake/stages.cmake)\n"
                      "set(GW_STAGES_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/stages)\n"
                      "gw_stage_folders(${GW_STAGES_ROOT} _folders)\n"
                      "foreach(_f IN LISTS _folders)\n"
                      "  add_subdirectory(stages/${_f})\n"
                      "endforeach()\n"
                      "gw_check_stages(_order)\n"
                      "message(STATUS \"stage order: ${_order}\")\n"));
  }

  void the_good_project_configures_in_use_order_and_builds() {
    QVERIFY(writeGood());
    const Ran c = configure();
    QVERIFY2(c.code == 0, qPrintable(c.output));
    QVERIFY2(c.output.contains("stage order: base;mid;top"), qPrintable(c.output));
    const Ran b = build();
    QVERIFY2(b.code == 0, qPrintable(b.output));
  }

  void an_include_of_a_stage_not_used_stops_the_build_and_the_configure_step() {
    QVERIFY(writeGood());
    Ran c = configure();
    QVERIFY2(c.code == 0, qPrintable(c.output));
    // Planted after the configure step: only the build step can see it.
    QVERIFY(writeText(src_ + "/stages/base/base.cpp",
                      "#include \"base/base.h\"\n\n#include \"top/top.h\"\nint baseValue() { return 1; }\n"));
    const QString where = src_ + "/stages/base/base.cpp:3: #include \"top/top.h\": stage base does not use top";
    const Ran b = build();
    QVERIFY2(b.code != 0, qPrintable(b.output));
    QVERIFY2(b.output.contains(where), qPrintable(b.output));
    c = configure();
    QVERIFY2(c.code != 0, qPrintable(c.output));
    QVERIFY2(c.output.contains(where), qPrintable(c.output));
    // A quoted include of a folder that is no stage (a third-party header) is not the rule's.
    QVERIFY(writeGood());
    QVERIFY(writeText(src_ + "/stages/mid/extra.h", "#pragma once\n#include \"nlohmann/json.hpp\"\n"));
    c = configure();
    QVERIFY2(c.code == 0, qPrintable(c.output));
    QFile::remove(src_ + "/stages/mid/extra.h");
  }

  void a_cycle_of_uses_stops_the_configure_step() {
    QVERIFY(writeGood());
    QVERIFY(writeText(src_ + "/stages/base/CMakeLists.txt", stageCMake("base", "top")));
    const Ran c = configure();
    QVERIFY2(c.code != 0, qPrintable(c.output));
    QVERIFY2(c.output.contains("The stages' USES form a cycle: base -> top -> mid -> base"), qPrintable(c.output));
  }

  void an_unknown_stage_in_uses_stops_the_configure_step() {
    QVERIFY(writeGood());
    QVERIFY(writeText(src_ + "/stages/mid/CMakeLists.txt", stageCMake("mid", "base nosuch")));
    const Ran c = configure();
    QVERIFY2(c.code != 0, qPrintable(c.output));
    QVERIFY2(c.output.contains("stage mid uses nosuch, which is no stage"), qPrintable(c.output));
  }

  void a_stage_named_in_links_stops_the_configure_step() {
    QVERIFY(writeGood());
    QVERIFY(writeText(src_ + "/stages/top/CMakeLists.txt", stageCMake("top", "mid", "gw_base")));
    const Ran c = configure();
    QVERIFY2(c.code != 0, qPrintable(c.output));
    QVERIFY2(c.output.contains("stage top names gw_base in LINKS"), qPrintable(c.output));
  }

  void without_the_plants_the_project_configures_again() {
    QVERIFY(writeGood());
    const Ran c = configure();
    QVERIFY2(c.code == 0, qPrintable(c.output));
  }

 private:
  bool writeGood() {
    const std::map<QString, QString> files = {
        {"base/CMakeLists.txt", stageCMake("base", {})},
        {"base/base.h", "#pragma once\nint baseValue();\n"},
        {"base/base.cpp", "#include \"base/base.h\"\n\nint baseValue() { return 1; }\n"},
        {"mid/CMakeLists.txt", stageCMake("mid", "base")},
        {"mid/mid.h", "#pragma once\nint midValue();\n"},
        {"mid/mid.cpp", "#include \"mid/mid.h\"\n#include \"base/base.h\"\nint midValue() { return baseValue() + 1; }\n"},
        {"top/CMakeLists.txt", stageCMake("top", "mid base")},
        {"top/top.h", "#pragma once\nint topValue();\n"},
        {"top/top.cpp",
         "#include \"top/top.h\"\n#include \"mid/mid.h\"\n#include \"base/base.h\"\n"
         "int topValue() { return midValue() + baseValue(); }\n"},
    };
    for (const auto& [path, text] : files)
      if (!writeText(src_ + "/stages/" + path, text)) return false;
    return true;
  }

  Ran configure() { return run({"-S", src_, "-B", build_, "-G", GW_CMAKE_GENERATOR}); }
  Ran build() { return run({"--build", build_}); }

  const QString root_ = QString::fromUtf8(gw::test::scratchDir());
  const QString src_ = root_ + "/src";
  const QString build_ = root_ + "/build";
};

GW_TEST_GUILESS_MAIN(StageRulesTest)

}  // namespace stage_rules_test

#include "stage_rules_test.moc"
