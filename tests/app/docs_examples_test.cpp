// The documentation as a user reads it: every `groundwork ...` line of the README's and docs/'s
// ```sh blocks runs as written and succeeds, the README stays a front page, and no document links
// outside the repository or to a file (or heading) that is not there.
//
// How a ```sh block is read: lines ending in '\' continue on the next line; a line `NAME=VALUE`
// is kept and set before every later command of its block (`D=../shared/data`); a command that
// calls `groundwork` runs through bash with `groundwork` on PATH meaning the built executable,
// from a copy of the repository root (a folder of links to the source tree's top-level entries,
// with ../shared/data beside it), so relative paths such as resources/ and ../shared/data work
// and outputs land in the copy's out/; HOME and the XDG folders point into the scratch folder
// (operator keys, the archive, the ledger of approvals), and no model server is set. A command
// that cannot run in a test (a window, a server, hours) has a comment line `# not run: REASON`
// right above it; the test lists those. Each document runs in its own copy, its lines in order,
// so a document may use what its earlier lines wrote; the documents run side by side.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QDirIterator>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QRegularExpression>
#include <QSet>
#include <QtTest>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

namespace docs_examples_test {

namespace {

namespace fs = std::filesystem;

const QString kSource = QStringLiteral(GW_SOURCE_DIR);
constexpr int kReadmeMaxLines = 250;
constexpr int kExampleTimeoutMs = 120000;

struct Example {
  QString file;  // relative to the repository root
  int line = 0;  // 1-based, where the command starts
  QString command;
  QStringList preamble;  // the block's NAME=VALUE lines before it
  QString notRun;        // the reason, for a line marked `# not run: REASON`
};

struct Extracted {
  std::vector<Example> examples;
  QStringList problems;  // "file:line: what is wrong"
  int otherCommands = 0;  // commands in sh blocks that do not call groundwork (scripts/...)
};

bool callsGroundwork(const QString& command) {
  static const QRegularExpression word(QStringLiteral(R"((^|[\s;&|(])groundwork(\s|$))"));
  return word.match(command).hasMatch();
}

Extracted extractExamples(const QString& file, const QString& text) {
  static const QRegularExpression assignment(QStringLiteral(R"(^[A-Za-z_][A-Za-z0-9_]*=\S*$)"));
  static const QRegularExpression marker(QStringLiteral(R"(^#\s*not run:\s*(.*)$)"));
  Extracted result;
  const QStringList lines = text.split(QLatin1Char('\n'));
  bool inSh = false, inOther = false;
  QStringList preamble;
  QString pendingReason;
  int pendingLine = 0;
  const auto dropPending = [&] {
    if (pendingLine)
      result.problems << QStringLiteral("%1:%2: a `# not run:` mark with no command after it").arg(file).arg(pendingLine);
    pendingLine = 0;
    pendingReason.clear();
  };
  for (int i = 0; i < lines.size(); ++i) {
    const QString trimmed = lines[i].trimmed();
    if (trimmed.startsWith(QLatin1String("```"))) {
      if (inSh || inOther) {
        if (inSh) dropPending();
        inSh = inOther = false;
      } else {
        inSh = trimmed == QLatin1String("```sh");
        inOther = !inSh;
        preamble.clear();
      }
      continue;
    }
    if (!inSh) continue;
    const int start = i;
    QString command = lines[i];
    while (command.endsWith(QLatin1Char('\\')) && i + 1 < lines.size()) {
      command.chop(1);
      command += QLatin1Char(' ') + lines[++i].trimmed();
    }
    command = command.trimmed();
    if (command.isEmpty()) continue;
    if (command.startsWith(QLatin1Char('#'))) {
      const auto m = marker.match(command);
      if (m.hasMatch()) {
        dropPending();
        pendingLine = start + 1;
        pendingReason = m.captured(1).trimmed();
        if (pendingReason.isEmpty())
          result.problems << QStringLiteral("%1:%2: `# not run:` needs a reason").arg(file).arg(start + 1);
      }
      continue;
    }
    if (assignment.match(command).hasMatch()) {
      preamble << command;
      continue;
    }
    if (!callsGroundwork(command)) {
      ++result.otherCommands;
      continue;
    }
    result.examples.push_back({file, start + 1, command, preamble, pendingReason});
    pendingLine = 0;
    pendingReason.clear();
  }
  if (inSh) result.problems << QStringLiteral("%1: a ```sh block is not closed").arg(file);
  return result;
}

QString readText(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll());
}

// The documents whose examples run: README.md, then docs/*.md by name.
QStringList exampleDocuments() {
  QStringList docs{QStringLiteral("README.md")};
  const QStringList inDocs = QDir(kSource + "/docs").entryList({QStringLiteral("*.md")}, QDir::Files, QDir::Name);
  for (const QString& d : inDocs) docs << "docs/" + d;
  return docs;
}

// Every Markdown file of the repository (not the build folders, the outputs or the fuzz corpora).
QStringList allDocuments() {
  QStringList docs;
  QDirIterator it(kSource, {QStringLiteral("*.md")}, QDir::Files, QDirIterator::Subdirectories);
  while (it.hasNext()) {
    const QString rel = QDir(kSource).relativeFilePath(it.next());
    const QString top = rel.section(QLatin1Char('/'), 0, 0);
    if (top.startsWith(QLatin1String("build")) || top == QLatin1String("out") || top.startsWith(QLatin1Char('.')) ||
        rel.contains(QLatin1String("node_modules/")) || rel.startsWith(QLatin1String("fuzz/seeds/")) ||
        rel.startsWith(QLatin1String("fuzz/regressions/")))
      continue;
    docs << rel;
  }
  docs.sort();
  return docs;
}

// GitHub's anchor of a heading: lower case, spaces to '-', punctuation other than '-' and '_' dropped.
QString slugOf(const QString& heading) {
  QString slug;
  for (const QChar c : heading.trimmed().toLower()) {
    if (c.isLetterOrNumber() || c == QLatin1Char('-') || c == QLatin1Char('_')) slug += c;
    else if (c == QLatin1Char(' ')) slug += QLatin1Char('-');
  }
  return slug;
}

// The lines of a document outside its code blocks (others blanked, so line numbers stay).
QStringList proseLines(const QString& text) {
  QStringList lines = text.split(QLatin1Char('\n'));
  bool inFence = false;
  for (QString& l : lines) {
    const bool fence = l.trimmed().startsWith(QLatin1String("```"));
    if (fence) inFence = !inFence;
    if (fence || inFence) l.clear();
  }
  return lines;
}

QSet<QString> anchorsOf(const QString& text) {
  static const QRegularExpression heading(QStringLiteral(R"(^#{1,6}\s+(.*?)\s*#*\s*$)"));
  QSet<QString> anchors;
  QMap<QString, int> seen;
  for (const QString& l : proseLines(text)) {
    const auto m = heading.match(l);
    if (!m.hasMatch()) continue;
    const QString slug = slugOf(m.captured(1));
    const int n = seen.value(slug, 0);
    seen[slug] = n + 1;
    anchors << (n == 0 ? slug : slug + "-" + QString::number(n));
  }
  return anchors;
}

// Problems with the links and paths of one document: "file:line: ...".
QStringList linkProblems(const QString& file, const QString& text) {
  static const QRegularExpression inlineCode(QStringLiteral("`[^`]*`"));
  // \x22 is a double quote: a quote inside a raw string loses moc (it then misreads the class).
  static const QRegularExpression link(QStringLiteral(R"(!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\x22[^\x22]*\x22)?\s*\))"));
  static const QRegularExpression reference(QStringLiteral(R"(^\s*\[[^\]]+\]:\s*(\S+))"));
  static const QRegularExpression shared(QStringLiteral(R"(\.\./shared/([A-Za-z0-9_.-]+))"));
  QStringList problems;
  const QString root = QDir::cleanPath(kSource);
  const QString dir = QFileInfo(root + "/" + file).absolutePath();
  const QStringList prose = proseLines(text);
  const QStringList all = text.split(QLatin1Char('\n'));
  for (int i = 0; i < all.size(); ++i) {
    // Paths into ../shared may name the sensor data and the paper's table, nothing else there.
    for (auto m = shared.globalMatch(all[i]); m.hasNext();) {
      const QString what = m.next().captured(1);
      if (what != QLatin1String("data") && what != QLatin1String("paper"))
        problems << QStringLiteral("%1:%2: ../shared/%3 is not in the repository (only ../shared/data and "
                                   "../shared/paper, the data examples read, may be named)")
                        .arg(file).arg(i + 1).arg(what);
    }
    const QString line = QString(prose[i]).remove(inlineCode);
    QStringList targets;
    for (auto m = link.globalMatch(line); m.hasNext();) targets << m.next().captured(1);
    if (const auto m = reference.match(line); m.hasMatch()) targets << m.captured(1);
    for (const QString& target : targets) {
      if (target.contains(QLatin1String("://")) || target.startsWith(QLatin1String("mailto:"))) continue;
      const QString pathPart = target.section(QLatin1Char('#'), 0, 0);
      const QString anchor = target.contains(QLatin1Char('#')) ? target.section(QLatin1Char('#'), 1) : QString();
      QString resolved = pathPart.isEmpty() ? root + "/" + file
                         : pathPart.startsWith(QLatin1Char('/')) ? root + pathPart
                                                                 : dir + "/" + pathPart;
      resolved = QDir::cleanPath(resolved);
      if (resolved != root && !resolved.startsWith(root + "/")) {
        problems << QStringLiteral("%1:%2: links outside the repository: %3").arg(file).arg(i + 1).arg(target);
        continue;
      }
      if (!QFileInfo::exists(resolved)) {
        problems << QStringLiteral("%1:%2: links to a missing file: %3").arg(file).arg(i + 1).arg(target);
        continue;
      }
      if (!anchor.isEmpty() && resolved.endsWith(QLatin1String(".md")) &&
          !anchorsOf(readText(resolved)).contains(anchor))
        problems << QStringLiteral("%1:%2: no heading #%3 in %4")
                        .arg(file).arg(i + 1).arg(anchor, QDir(root).relativeFilePath(resolved));
    }
  }
  return problems;
}

// A copy of the repository root to run examples in: links to the top-level entries of the
// source tree (not its build folders or outputs), ../shared/data (and the paper's table) beside
// it, `groundwork` on PATH, and a home of its own.
struct Sandbox {
  QString root;
  QProcessEnvironment env;
  QString error;
};

Sandbox makeSandbox(const QString& dir) {
  Sandbox box;
  std::error_code ec;
  fs::remove_all(dir.toStdString(), ec);  // removes links, never what they point to
  const QString root = dir + "/root", bin = dir + "/bin", home = dir + "/home", runtime = dir + "/runtime";
  for (const QString& d : {root, bin, home, runtime, dir + "/shared"})
    if (!QDir().mkpath(d)) return {{}, {}, d + ": cannot create"};
  QFile::setPermissions(runtime, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
  const QStringList entries = QDir(kSource).entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot);
  for (const QString& e : entries) {
    if (e.startsWith(QLatin1String("build")) || e == QLatin1String("out") || e == QLatin1String(".git")) continue;
    if (!QFile::link(kSource + "/" + e, root + "/" + e)) return {{}, {}, root + "/" + e + ": cannot link"};
  }
  const QString data = QFileInfo(QStringLiteral(GW_DATA_DIR)).absoluteFilePath();
  if (!QFile::link(data, dir + "/shared/data")) return {{}, {}, dir + "/shared/data: cannot link"};
  const QString paper = QFileInfo(data + "/../paper").absoluteFilePath();
  if (QFileInfo::exists(paper)) QFile::link(paper, dir + "/shared/paper");
  if (!QFile::link(QStringLiteral(GW_GROUNDWORK_BIN), bin + "/groundwork")) return {{}, {}, bin + ": cannot link"};

  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("PATH", bin + ":" + env.value("PATH", "/usr/bin:/bin"));
  env.insert("HOME", home);
  env.insert("XDG_CONFIG_HOME", home + "/.config");
  env.insert("XDG_DATA_HOME", home + "/.local/share");
  env.insert("XDG_CACHE_HOME", home + "/.cache");
  env.insert("XDG_RUNTIME_DIR", runtime);
  for (const char* v : {"OPENAI_API_KEY", "OPENAI_BASE_URL", "OLLAMA_HOST", "GROUNDWORK_PROMPTS_DIR"}) env.remove(v);
  box.root = root;
  box.env = env;
  return box;
}

struct Outcome {
  bool ran = false;  // false: marked not run, or not reached after an earlier failure
  bool ok = false;
  double seconds = 0;
  QString message;
};

std::mutex xvfbLock;  // `xvfb-run -a` picks a free display and two at once can pick the same one

Outcome runExample(const Example& e, const Sandbox& box) {
  Outcome o;
  o.ran = true;
  QString script = QStringLiteral("set -e\n");
  for (const QString& a : e.preamble) script += a + "\n";
  script += e.command + "\n";
  std::unique_lock<std::mutex> xvfb(xvfbLock, std::defer_lock);
  if (e.command.contains(QLatin1String("xvfb-run"))) xvfb.lock();
  QElapsedTimer clock;
  clock.start();
  QProcess p;
  p.setProcessEnvironment(box.env);
  p.setWorkingDirectory(box.root);
  p.start(QStringLiteral("bash"), {QStringLiteral("-c"), script});
  const bool finished = p.waitForFinished(kExampleTimeoutMs);
  if (!finished) {
    p.kill();
    p.waitForFinished(5000);
  }
  o.seconds = clock.elapsed() / 1000.0;
  const QString err = QString::fromLocal8Bit(p.readAllStandardError()).right(3000);
  const QString out = QString::fromLocal8Bit(p.readAllStandardOutput()).right(1000);
  o.ok = finished && p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0;
  if (!o.ok) {
    const QString how = !finished ? QStringLiteral("did not end within %1 s").arg(kExampleTimeoutMs / 1000)
                        : p.exitStatus() != QProcess::NormalExit ? QStringLiteral("crashed")
                                                                 : QStringLiteral("exited %1").arg(p.exitCode());
    o.message = QStringLiteral("%1:%2: `%3` %4 after %5 s\n--- stderr ---\n%6\n--- stdout ---\n%7")
                    .arg(e.file).arg(e.line).arg(e.command, how).arg(o.seconds, 0, 'f', 1).arg(err, out);
  }
  return o;
}

// Runs one document's examples in order in its own sandbox; stops at its first failure.
std::vector<Outcome> runDocument(const std::vector<Example>& examples, const QString& sandboxDir) {
  std::vector<Outcome> outcomes(examples.size());
  const Sandbox box = makeSandbox(sandboxDir);
  for (std::size_t i = 0; i < examples.size(); ++i) {
    if (!box.error.isEmpty()) {
      outcomes[i] = {true, false, 0, examples[i].file + ": sandbox: " + box.error};
      break;
    }
    if (!examples[i].notRun.isEmpty()) continue;
    outcomes[i] = runExample(examples[i], box);
    if (!outcomes[i].ok) break;
  }
  return outcomes;
}

}  // namespace

class DocsExamplesTest : public QObject {
  Q_OBJECT

 private slots:
  void the_readme_is_a_front_page_of_at_most_250_lines() {
    const QString text = readText(kSource + "/README.md");
    QVERIFY2(!text.isEmpty(), "README.md is missing or empty");
    const int lines = static_cast<int>(text.count(QLatin1Char('\n')));
    QVERIFY2(lines <= kReadmeMaxLines,
             qPrintable(QStringLiteral("README.md has %1 lines, more than %2: move reference to docs/")
                            .arg(lines).arg(kReadmeMaxLines)));
  }

  void no_document_links_outside_the_repository_or_to_a_missing_file() {
    const QStringList docs = allDocuments();
    QVERIFY(docs.contains(QStringLiteral("README.md")));
    QVERIFY(docs.contains(QStringLiteral("docs/cli.md")));
    QStringList problems;
    for (const QString& d : docs) problems << linkProblems(d, readText(kSource + "/" + d));
    QVERIFY2(problems.isEmpty(), qPrintable(problems.join('\n')));
  }

  // The checks above and the runner below can fail: fed a document with each kind of mistake,
  // they name the file, the line and the mistake.
  void the_checks_name_the_file_and_line_of_a_bad_document() {
    const QString doc = QStringLiteral(
        "# Title\n\nSee [it](../../outside.md), [gone](docs/nothing-here.md), [cli](docs/cli.md#no-such-heading)\n"
        "and `../shared/DESIGN.md`.\n\n```sh\nD=../shared/data\n# not run: needs a server\n"
        "groundwork ask --backend openai\n"
        "groundwork perceive --pcd $D/pcd/none.pcd \\\n    --out out/none\n# not run:\n```\n");
    const QStringList problems = linkProblems(QStringLiteral("README.md"), doc);
    QCOMPARE(problems.size(), 4);
    QVERIFY(problems[0].startsWith(QLatin1String("README.md:3: links outside")));
    QVERIFY(problems[1].contains(QLatin1String("missing file: docs/nothing-here.md")));
    QVERIFY(problems[2].contains(QLatin1String("no heading #no-such-heading in docs/cli.md")));
    QVERIFY(problems[3].startsWith(QLatin1String("README.md:4: ../shared/DESIGN.md")));

    const Extracted x = extractExamples(QStringLiteral("bad.md"), doc);
    QCOMPARE(int(x.examples.size()), 2);
    QCOMPARE(x.examples[0].notRun, QStringLiteral("needs a server"));
    QCOMPARE(x.examples[1].line, 10);
    QCOMPARE(x.examples[1].preamble, QStringList{QStringLiteral("D=../shared/data")});
    QCOMPARE(x.problems.size(), 2);  // the empty reason, and the mark with no command after it
    QVERIFY(x.problems[0].startsWith(QLatin1String("bad.md:12:")));

    const std::vector<Outcome> outcomes = runDocument(x.examples, gw::test::tmpPath("bad-document"));
    QVERIFY(!outcomes[0].ran);
    QVERIFY(outcomes[1].ran && !outcomes[1].ok);
    QVERIFY2(outcomes[1].message.startsWith(QLatin1String("bad.md:10: `groundwork perceive --pcd $D/pcd/none.pcd")),
             qPrintable(outcomes[1].message));
    QVERIFY2(outcomes[1].message.contains(QLatin1String("exited 1")), qPrintable(outcomes[1].message));
    QVERIFY2(outcomes[1].message.contains(QLatin1String("none.pcd")), qPrintable(outcomes[1].message));
  }

  void every_example_runs_as_written() {
    const QStringList docs = exampleDocuments();
    QVERIFY(docs.size() >= 6);  // the README and docs/ cli, formats, evaluation, architecture, benchmarks
    std::vector<std::vector<Example>> perDoc;
    QStringList problems;
    int total = 0, other = 0;
    for (const QString& d : docs) {
      Extracted x = extractExamples(d, readText(kSource + "/" + d));
      problems << x.problems;
      other += x.otherCommands;
      total += static_cast<int>(x.examples.size());
      perDoc.push_back(std::move(x.examples));
    }
    QVERIFY2(problems.isEmpty(), qPrintable(problems.join('\n')));
    QVERIFY2(total >= 60, qPrintable(QStringLiteral("only %1 examples found").arg(total)));

    QElapsedTimer clock;
    clock.start();
    std::vector<std::vector<Outcome>> outcomes(perDoc.size());
    // A few documents at a time: their examples are mostly one process each, and one thread.
    std::atomic<std::size_t> next{0};
    const int jobs = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 2, 4);
    std::vector<std::thread> workers;
    for (int j = 0; j < jobs; ++j)
      workers.emplace_back([&] {
        for (std::size_t i = next++; i < perDoc.size(); i = next++)
          outcomes[i] = runDocument(perDoc[i], gw::test::tmpPath(QStringLiteral("doc%1").arg(i)));
      });
    for (auto& w : workers) w.join();
    const double wall = clock.elapsed() / 1000.0;

    int ran = 0;
    double cpu = 0;
    QStringList notRun;
    std::vector<std::pair<double, QString>> slowest;
    for (std::size_t d = 0; d < perDoc.size(); ++d)
      for (std::size_t i = 0; i < perDoc[d].size(); ++i) {
        const Example& e = perDoc[d][i];
        const Outcome& o = outcomes[d][i];
        if (!e.notRun.isEmpty()) notRun << QStringLiteral("  %1:%2: %3").arg(e.file).arg(e.line).arg(e.notRun);
        if (!o.ran) continue;
        QVERIFY2(o.ok, qPrintable(o.message));
        ++ran;
        cpu += o.seconds;
        slowest.emplace_back(o.seconds, QStringLiteral("%1:%2").arg(e.file).arg(e.line));
      }
    std::sort(slowest.rbegin(), slowest.rend());
    QStringList top;
    for (std::size_t i = 0; i < std::min<std::size_t>(5, slowest.size()); ++i)
      top << QStringLiteral("%1 (%2 s)").arg(slowest[i].second).arg(slowest[i].first, 0, 'f', 1);
    qInfo("%d examples ran in %.1f s (%.1f s one after another), %d documents at a time; "
          "%d other commands (scripts/...) not run; slowest: %s",
          ran, wall, cpu, jobs, other, qPrintable(top.join(", ")));
    qInfo("%d marked not run:\n%s", int(notRun.size()), qPrintable(notRun.join('\n')));
    QVERIFY2(notRun.size() <= 12, "more than 12 examples are marked not run: make them runnable");
  }
};

GW_TEST_GUILESS_MAIN(DocsExamplesTest)

}  // namespace docs_examples_test

#include "docs_examples_test.moc"
