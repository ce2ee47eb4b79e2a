// A writer process killed (SIGKILL) while it writes iterations into the archive: afterwards the
// database opens, checks sound, every iteration the writer saw committed is there and intact,
// no iteration is half written, and the killed writer's session is marked 'interrupted' while
// the sessions of this (living) process stay running (issue 23). The writer is this test, started
// again as `archive_tests crash_test --write-until-killed`. An archive of schema version 3 migrates with its
// sessions and iterations.
#include "archive/archive.h"
#include "archive/schema.h"
#include "archive/sqlite.h"
#include "core/files.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sys/wait.h>
#include <unistd.h>

namespace crash_test {

using namespace gw;
using namespace gw::archive;

namespace {

const std::string kTmp = gw::test::scratchDir();

// The content of iteration `index` of session `session`, reproducible by the checker. Sizes
// vary from 20 KB to 600 KB so that writes take long enough to be interrupted.
IterationRow payload(std::int64_t session, int index) {
  std::mt19937 rng(static_cast<unsigned>(session * 7919 + index));
  IterationRow row;
  row.index = index;
  row.prompt = "session " + std::to_string(session) + " iteration " + std::to_string(index);
  const std::size_t size = 20000 + rng() % 580000;
  row.rawReply.resize(size);
  for (auto& c : row.rawReply) c = static_cast<char>('a' + rng() % 26);
  row.plan = {{"task_steps", {{{"step_id", 1}, {"action", "release()"}}}}};
  const int findings = 1 + index % 4;
  for (int f = 0; f < findings; ++f)
    row.findings.push_back({{"type", "logic"},
                            {"kind", "k" + std::to_string(f)},
                            {"step_id", std::to_string(f)},
                            {"message", row.prompt + " finding " + std::to_string(f)}});
  row.supervisor = {{"confidence", 0.5}};
  return row;
}

int writeUntilKilled(const std::string& path, int round) {
  auto archive = Archive::open(path);
  if (!archive) return std::fprintf(stderr, "%s\n", archive.error().c_str()), 3;
  auto session = (*archive)->beginSession({"crash round " + std::to_string(round), "", nullptr, nullptr});
  if (!session) return 4;
  for (int i = 1;; ++i) {
    std::printf("B %lld %d\n", static_cast<long long>(*session), i);
    std::fflush(stdout);
    if (!(*archive)->addIteration(*session, payload(*session, i))) return 5;
    std::printf("C %lld %d\n", static_cast<long long>(*session), i);
    std::fflush(stdout);
  }
}

struct Progress {
  std::set<std::pair<long long, int>> committed;
  std::pair<long long, int> lastBegun{0, 0};
  bool killedInFlight = false;
};

// Starts the writer, lets it commit `commits` iterations, kills it right after it begins the
// next one (after a random delay of up to 3 ms), and returns what it reported.
Progress runAndKill(const std::string& path, int round, int commits, std::mt19937& rng) {
  Progress p;
  int fds[2];
  if (pipe(fds) != 0) return p;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    const std::string r = std::to_string(round);
    execl("/proc/self/exe", "archive_tests", "crash_test", "--write-until-killed", path.c_str(),
          r.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  std::string buffer;
  bool killed = false;
  auto handle = [&](const std::string& line) {
    char kind = 0;
    long long s = 0;
    int i = 0;
    if (std::sscanf(line.c_str(), "%c %lld %d", &kind, &s, &i) != 3) return;
    if (kind == 'C') p.committed.insert({s, i});
    if (kind == 'B') p.lastBegun = {s, i};
    if (!killed && kind == 'B' && static_cast<int>(p.committed.size()) >= commits) {
      usleep(static_cast<useconds_t>(rng() % 3000));
      kill(pid, SIGKILL);
      killed = true;
    }
  };
  char chunk[256];
  for (ssize_t n; (n = read(fds[0], chunk, sizeof chunk)) > 0;) {
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
      handle(buffer.substr(0, nl));
      buffer.erase(0, nl + 1);
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  p.killedInFlight = WIFSIGNALED(status) && !p.committed.count(p.lastBegun);
  return p;
}

}  // namespace

class CrashTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QVERIFY(ensureDirectory(kTmp).ok()); }

  void every_committed_iteration_survives_a_writer_killed_mid_write() {
    const std::string path = kTmp + "/crash.sqlite";
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
    std::mt19937 rng(2024);
    std::set<std::pair<long long, int>> committed;
    std::map<long long, int> lastBegun;
    int inFlight = 0;
    for (int round = 0; round < 6; ++round) {
      const Progress p = runAndKill(path, round, 2 + round, rng);
      QVERIFY2(p.committed.size() >= std::size_t(2 + round), "the writer did not run");
      committed.insert(p.committed.begin(), p.committed.end());
      lastBegun[p.lastBegun.first] = p.lastBegun.second;
      inFlight += p.killedInFlight ? 1 : 0;

      auto archive = Archive::open(path);  // recovers the WAL left by the killed writer
      QVERIFY2(archive.ok(), archive.error().c_str());
      QCOMPARE(*(*archive)->integrityCheck(), std::string("ok"));
      auto sessions = (*archive)->sessions();
      QVERIFY(sessions.ok());
      QCOMPARE(sessions->size(), std::size_t(2 * round + 1));  // plus one written after each crash
      for (const auto& s : *sessions) {  // the killed writers' sessions end; this process's do not
        const bool killedWriter = s.task.rfind("crash round", 0) == 0;
        QVERIFY2(s.outcome == (killedWriter ? "interrupted" : ""), (s.task + ": outcome '" + s.outcome + "'").c_str());
        if (killedWriter) QVERIFY2(s.outcomeReason.find("ended before it finished") != std::string::npos, s.outcomeReason.c_str());
      }
      std::set<std::pair<long long, int>> present;
      for (const auto& s : *sessions) {
        auto rows = (*archive)->iterations(s.id);
        QVERIFY(rows.ok());
        for (const auto& row : *rows) {
          const IterationRow want = payload(s.id, row.index);
          QVERIFY2(row.rawReply == want.rawReply, "an iteration's reply is damaged");
          QCOMPARE(row.findings, want.findings);
          QVERIFY(row.index <= lastBegun[s.id]);  // nothing the writer never began
          present.insert({s.id, row.index});
        }
      }
      for (const auto& c : committed)
        QVERIFY2(present.count(c), ("committed iteration " + std::to_string(c.second) +
                                    " of session " + std::to_string(c.first) + " is lost").c_str());
      // Every iteration row has exactly its findings rows: nothing half written.
      auto orphan = (*archive)->database().prepare(
          "SELECT COUNT(*) FROM iterations i WHERE i.finding_count !="
          " (SELECT COUNT(*) FROM findings f WHERE f.iteration_id = i.id)");
      QVERIFY(orphan.ok());
      QVERIFY(*orphan->step());
      QCOMPARE(orphan->integer(0), std::int64_t(0));
      QVERIFY((*archive)->beginSession({"after the crash", "", nullptr, nullptr}).ok());
    }
    qInfo("%d of 6 kills landed while an iteration was being written", inFlight);
    QVERIFY2(inFlight >= 1, "no kill interrupted a write: the test proved nothing");
  }

  void an_archive_of_version_3_migrates_with_its_sessions_and_iterations() {
    const std::string path = kTmp + "/version3.sqlite";
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
    {
      auto db = Database::open(path);
      QVERIFY(db.ok());
      QVERIFY(migrateTo(**db, 3).ok());
      QVERIFY((*db)->exec("INSERT INTO sessions(id, created_at, updated_at, task, outcome) VALUES"
                          " (1, 't', 't', 'finished', 'accepted'), (2, 't', 't', 'of an older build', NULL);"
                          "INSERT INTO iterations(session_id, idx, created_at, prompt) VALUES (1, 1, 't', 'p1'), (2, 1, 't', 'p2');")
                  .ok());
    }
    auto archive = Archive::open(path);
    QVERIFY2(archive.ok(), archive.error().c_str());
    QCOMPARE(*(*archive)->schemaVersion(), kSchemaVersion);
    auto sessions = (*archive)->sessions();
    QVERIFY(sessions.ok());
    QCOMPARE(sessions->size(), std::size_t(2));
    QCOMPARE((*sessions)[0].outcome, std::string("accepted"));
    QCOMPARE((*sessions)[1].outcome, std::string());  // its process is not known: left as it is
    for (const auto& s : *sessions) QCOMPARE(s.iterations, 1);  // nothing cascaded away
    QVERIFY((*archive)->finishSession(2, "interrupted", "marked by hand", nullptr).ok());
    QCOMPARE(*(*archive)->integrityCheck(), std::string("ok"));
  }
};

int testMain(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--write-until-killed") == 0)
    return writeUntilKilled(argv[2], std::atoi(argv[3]));
  CrashTest test;
  QTEST_SET_MAIN_SOURCE_PATH
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace crash_test

#include "crash_test.moc"
