// The archive under hostile conditions: many connections (threads with their own SQLite
// connections, and real processes) opening one new file at once all succeed and find it migrated
// once; rows edited by hand into other types, broken JSON or JSON nested 100,000 deep read back
// without an exception; an approval is consumed once.
#include "archive/archive.h"
#include "archive/slm_dataset.h"
#include "archive/sqlite.h"

#include <QCoreApplication>
#include <QProcess>
#include <QtTest>

#include <atomic>
#include <filesystem>
#include <thread>

using namespace gw;
using namespace gw::archive;

namespace {

const std::string kTmp = GW_TEST_TMP;

std::string fresh(const std::string& name) {
  std::filesystem::create_directories(kTmp);
  const std::string path = kTmp + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

std::string deepJson(int depth) { return std::string(std::size_t(depth), '[') + std::string(std::size_t(depth), ']'); }

}  // namespace

class ArchiveHardeningTest : public QObject {
  Q_OBJECT

 private slots:
  void many_connections_opening_a_new_archive_at_once_all_succeed();
  void two_processes_opening_a_new_archive_at_once_both_succeed();
  void rows_edited_by_hand_read_back_without_an_exception_data();
  void rows_edited_by_hand_read_back_without_an_exception();
  void an_approval_is_consumed_once();
};

void ArchiveHardeningTest::many_connections_opening_a_new_archive_at_once_all_succeed() {
  for (int round = 0; round < 5; ++round) {
    const std::string path = fresh("race_" + std::to_string(round) + ".sqlite");
    constexpr int kConnections = 8;
    std::atomic<int> ready{0};
    std::vector<std::string> errors(kConnections);
    std::vector<std::thread> threads;
    for (int i = 0; i < kConnections; ++i)
      threads.emplace_back([&, i] {
        ++ready;
        while (ready.load() < kConnections) std::this_thread::yield();  // all start together
        auto a = Archive::open(path);
        if (!a) {
          errors[std::size_t(i)] = a.error();
          return;
        }
        auto id = (*a)->beginSession({"task " + std::to_string(i), "scene.json", nullptr, {}});
        if (!id) errors[std::size_t(i)] = id.error();
      });
    for (auto& t : threads) t.join();
    for (const auto& e : errors) QVERIFY2(e.empty(), e.c_str());
    auto a = Archive::open(path);
    QVERIFY(a.ok());
    QCOMPARE(*(*a)->schemaVersion(), kSchemaVersion);
    QCOMPARE(int((*a)->sessions()->size()), kConnections);
  }
}

// The test executable runs itself as the second process (see main below).
void ArchiveHardeningTest::two_processes_opening_a_new_archive_at_once_both_succeed() {
  const std::string path = fresh("two_processes.sqlite");
  QProcess first, second;
  const QStringList args = {"--open-archive", QString::fromStdString(path)};
  first.start(QCoreApplication::applicationFilePath(), args);
  second.start(QCoreApplication::applicationFilePath(), args);
  QVERIFY(first.waitForFinished(60000));
  QVERIFY(second.waitForFinished(60000));
  QVERIFY2(first.exitCode() == 0, first.readAllStandardError().constData());
  QVERIFY2(second.exitCode() == 0, second.readAllStandardError().constData());
  auto a = Archive::open(path);
  QVERIFY(a.ok());
  QCOMPARE(*(*a)->schemaVersion(), kSchemaVersion);
  QCOMPARE(int((*a)->sessions()->size()), 2);
}

void ArchiveHardeningTest::rows_edited_by_hand_read_back_without_an_exception_data() {
  QTest::addColumn<QString>("column");
  QTest::addColumn<QString>("value");
  const QString deep = QString::fromStdString(deepJson(100000));
  for (const char* column : {"plan_json", "findings_json", "supervisor_json", "request_json"}) {
    QTest::addRow("%s: broken JSON", column) << column << "{\"a\": [1, 2";
    QTest::addRow("%s: nested 100000 deep", column) << column << deep;
    QTest::addRow("%s: a number", column) << column << "5";
  }
  QTest::newRow("supervisor fields of other types")
      << "supervisor_json"
      << R"({"feedback": 5, "confidence": "high", "prompt_for_vlm": [1], "suggestions": [{"text": 7, "confidence": "x"}, 3], "correction": "text"})";
  QTest::newRow("suggestions not a list") << "supervisor_json" << R"({"suggestions": "none"})";
  QTest::newRow("findings of other types") << "findings_json" << R"([5, {"type": 3}, "x"])";
}

void ArchiveHardeningTest::rows_edited_by_hand_read_back_without_an_exception() {
  QFETCH(QString, column);
  QFETCH(QString, value);
  const std::string path = fresh("edited.sqlite");
  std::int64_t session = 0;
  {
    auto a = Archive::open(path);
    QVERIFY(a.ok());
    auto id = (*a)->beginSession({"pick up the mug", "scene.json", nullptr, {}});
    QVERIFY(id.ok());
    session = *id;
    IterationRow row;
    row.index = 1;
    row.prompt = "p";
    row.rawReply = "{}";
    row.supervisor = {{"confidence", 0.5}};
    QVERIFY((*a)->addIteration(session, row).ok());
  }
  {
    auto db = Database::open(path);
    QVERIFY(db.ok());
    auto st = (*db)->prepare("UPDATE iterations SET " + column.toStdString() + " = ?");
    QVERIFY(st.ok());
    st->bind(1, value.toStdString());
    QVERIFY(st->run().ok());
  }
  auto a = Archive::open(path);
  QVERIFY(a.ok());
  auto rows = (*a)->iterations(session);
  QVERIFY2(rows.ok(), rows.ok() ? "" : rows.error().c_str());
  QCOMPARE(rows->size(), std::size_t(1));
  const IterationRow& row = rows->front();
  // What is not usable JSON comes back as its text; the answer template reads any shape.
  if (value.size() > 1000) {
    QVERIFY(row.plan.is_string() || column != "plan_json");
    QVERIFY(row.supervisor.is_string() || column != "supervisor_json");
  }
  const nlohmann::json answer = templateAnswer(row.supervisor);
  QVERIFY(answer["Feedback"].is_string());
  QVERIFY(answer["Confidence"].is_number());
  QVERIFY(answer["Suggestions"].is_array());
  for (const auto& s : answer["Suggestions"]) QVERIFY(s["text"].is_string() && s["confidence"].is_number());
}

void ArchiveHardeningTest::an_approval_is_consumed_once() {
  const std::string path = fresh("approvals.sqlite");
  const std::string id(32, 'a');
  {
    auto a = Archive::open(path);
    QVERIFY(a.ok());
    QCOMPARE(*(*a)->approvalConsumed(id), false);
    QVERIFY((*a)->consumeApproval(id, std::string(64, 'b'), "alice", "sim").ok());
    QCOMPARE(*(*a)->approvalConsumed(id), true);
  }
  auto again = Archive::open(path);  // another process, later
  QVERIFY(again.ok());
  const Status second = (*again)->consumeApproval(id, std::string(64, 'b'), "alice", "rosbridge");
  QVERIFY(!second.ok());
  QVERIFY2(second.error().find("was already used") != std::string::npos, second.error().c_str());
  QVERIFY((*again)->consumeApproval(std::string(32, 'c'), std::string(64, 'b'), "alice", "sim").ok());
}

// `--open-archive PATH`: the second process of the race above; opens, writes a session, exits.
int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--open-archive") {
    auto a = Archive::open(argv[2]);
    if (!a) {
      std::fprintf(stderr, "%s\n", a.error().c_str());
      return 1;
    }
    auto id = (*a)->beginSession({"from a process", "scene.json", nullptr, {}});
    if (!id) {
      std::fprintf(stderr, "%s\n", id.error().c_str());
      return 1;
    }
    return 0;
  }
  QCoreApplication app(argc, argv);
  ArchiveHardeningTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "archive_hardening_test.moc"
