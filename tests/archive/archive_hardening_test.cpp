// The archive under hostile conditions: many connections (threads with their own SQLite
// connections, and real processes) opening one new file at once all succeed and find it migrated
// once; rows edited by hand into other types, broken JSON or JSON nested 100,000 deep read back
// without an exception; an approval is consumed once.
#include "archive/archive.h"
#include "archive/slm_dataset.h"
#include "archive/sqlite.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QCoreApplication>
#include <QProcess>
#include <QtTest>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace archive_hardening_test {

using namespace gw;
using namespace gw::archive;

namespace {

const std::string kTmp = gw::test::scratchDir();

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
  void two_processes_writing_at_once_both_land_every_row();
  void a_writer_waits_for_another_connections_lock();
  void a_lock_held_past_the_busy_timeout_fails_with_its_reason();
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

// The test executable runs this test again as the second process (see testMain below).
void ArchiveHardeningTest::two_processes_opening_a_new_archive_at_once_both_succeed() {
  const std::string path = fresh("two_processes.sqlite");
  QProcess first, second;
  const QStringList args = {"archive_hardening_test", "--open-archive", QString::fromStdString(path)};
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

// Two real processes (this executable, --write-sessions) append sessions with iterations to one
// archive at the same moment: every write waits for the other's lock (SQLite's busy handler), so
// both finish and every row lands.
void ArchiveHardeningTest::two_processes_writing_at_once_both_land_every_row() {
  const std::string path = fresh("two_writers.sqlite");
  {
    auto a = Archive::open(path);  // created and migrated before the race
    QVERIFY2(a.ok(), a.ok() ? "" : a.error().c_str());
  }
  constexpr int kSessions = 40;
  QProcess first, second;
  const QStringList args = {"archive_hardening_test", "--write-sessions", QString::fromStdString(path), QString::number(kSessions)};
  first.start(QCoreApplication::applicationFilePath(), args);
  second.start(QCoreApplication::applicationFilePath(), args);
  QVERIFY(first.waitForFinished(120000));
  QVERIFY(second.waitForFinished(120000));
  QVERIFY2(first.exitCode() == 0, first.readAllStandardError().constData());
  QVERIFY2(second.exitCode() == 0, second.readAllStandardError().constData());
  auto a = Archive::open(path);
  QVERIFY(a.ok());
  const auto sessions = (*a)->sessions();
  QVERIFY(sessions.ok());
  QCOMPARE(int(sessions->size()), 2 * kSessions);
  int iterations = 0;
  for (const auto& s : *sessions) {
    auto rows = (*a)->iterations(s.id);
    QVERIFY2(rows.ok(), rows.ok() ? "" : rows.error().c_str());
    iterations += int(rows->size());
  }
  QCOMPARE(iterations, 2 * kSessions * 2);
  QCOMPARE(*(*a)->integrityCheck(), std::string("ok"));
}

// A second real connection holds the write lock (BEGIN IMMEDIATE) for 400 ms: the archive's write
// waits for it instead of failing with SQLITE_BUSY, and lands once the lock is released.
void ArchiveHardeningTest::a_writer_waits_for_another_connections_lock() {
  const std::string path = fresh("held_lock.sqlite");
  auto a = Archive::open(path);
  QVERIFY(a.ok());
  auto other = Database::open(path);
  QVERIFY2(other.ok(), other.ok() ? "" : other.error().c_str());
  QVERIFY((*other)->exec("BEGIN IMMEDIATE").ok());
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    (void)(*other)->exec("COMMIT");
  });
  const auto start = std::chrono::steady_clock::now();
  auto id = (*a)->beginSession({"waits for the lock", "scene.json", nullptr, {}});
  const auto waited = std::chrono::steady_clock::now() - start;
  release.join();
  QVERIFY2(id.ok(), id.ok() ? "" : id.error().c_str());
  QVERIFY(waited >= std::chrono::milliseconds(300));
  QCOMPARE(int((*a)->sessions()->size()), 1);
}

// Held longer than the 5 s busy timeout, the write fails, and says where and why.
void ArchiveHardeningTest::a_lock_held_past_the_busy_timeout_fails_with_its_reason() {
  const std::string path = fresh("lock_past_timeout.sqlite");
  auto a = Archive::open(path);
  QVERIFY(a.ok());
  auto other = Database::open(path);
  QVERIFY(other.ok());
  QVERIFY((*other)->exec("BEGIN IMMEDIATE").ok());
  const auto start = std::chrono::steady_clock::now();
  auto id = (*a)->beginSession({"times out", "scene.json", nullptr, {}});
  const auto waited = std::chrono::steady_clock::now() - start;
  QVERIFY((*other)->exec("ROLLBACK").ok());
  QVERIFY(!id.ok());
  QVERIFY2(id.error().find(path) != std::string::npos, id.error().c_str());
  QVERIFY2(id.error().find("database is locked") != std::string::npos, id.error().c_str());
  QVERIFY(waited >= std::chrono::milliseconds(4500));
  // Released, the same archive writes again.
  QVERIFY((*a)->beginSession({"after the lock", "scene.json", nullptr, {}}).ok());
}

// `--write-sessions PATH N`: a writer of the race above; N sessions of two iterations each.
int writeSessions(const std::string& path, int n) {
  auto a = Archive::open(path);
  if (!a) {
    std::fprintf(stderr, "%s\n", a.error().c_str());
    return 1;
  }
  for (int i = 0; i < n; ++i) {
    auto id = (*a)->beginSession({"writer " + std::to_string(::getpid()), "scene.json", nullptr, {}});
    if (!id) {
      std::fprintf(stderr, "session %d: %s\n", i, id.error().c_str());
      return 1;
    }
    for (int k = 1; k <= 2; ++k) {
      IterationRow row;
      row.index = k;
      row.prompt = "prompt " + std::to_string(k);
      if (auto st = (*a)->addIteration(*id, row); !st) {
        std::fprintf(stderr, "session %d iteration %d: %s\n", i, k, st.error().c_str());
        return 1;
      }
    }
  }
  return 0;
}

// `--open-archive PATH`: the second process of the race above; opens, writes a session, exits.
int testMain(int argc, char** argv) {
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
  if (argc == 4 && std::string(argv[1]) == "--write-sessions") return writeSessions(argv[2], std::atoi(argv[3]));
  QCoreApplication app(argc, argv);
  ArchiveHardeningTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace archive_hardening_test

#include "archive_hardening_test.moc"
