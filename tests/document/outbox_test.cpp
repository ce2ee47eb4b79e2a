// The outbox keeps one file per sent plan, never overwrites one, creates its folder, and names
// the folder when it cannot write; runInWorker delivers a worker's result on the caller's thread.
#include "core/files.h"
#include "document/outbox.h"
#include "document/worker.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QCoreApplication>
#include <QSignalSpy>
#include <QtTest/QtTest>

#include <filesystem>
#include <set>

namespace outbox_test {

using namespace gw;

class OutboxTest : public QObject {
  Q_OBJECT

 private slots:
  void every_record_gets_its_own_file_in_a_created_folder() {
    const std::string folder = std::string(gw::test::scratchDir()) + "/outbox/nested";
    std::filesystem::remove_all(folder);
    const document::Outbox outbox(folder);
    std::set<std::string> paths;
    for (int i = 0; i < 5; ++i) {
      auto path = outbox.record({{"plan", i}});
      QVERIFY2(path.ok(), path.error().c_str());
      paths.insert(*path);
      auto text = readFile(*path);
      QVERIFY(text.ok());
      QCOMPARE(nlohmann::json::parse(*text)["plan"].get<int>(), i);
    }
    QCOMPARE(paths.size(), std::size_t(5));  // five sends in the same millisecond stay five files
  }

  void a_folder_that_cannot_be_made_is_an_error_naming_it() {
    const std::string file = std::string(gw::test::scratchDir()) + "/a_file";
    QVERIFY(writeFile(file, "x").ok());
    auto path = document::Outbox(file + "/outbox").record({{"plan", 1}});
    QVERIFY(!path.ok());
    QVERIFY2(path.error().find("a_file") != std::string::npos, path.error().c_str());
    QVERIFY(!document::Outbox("").record({}).ok());
  }

  void a_worker_result_arrives_on_the_callers_thread() {
    QThread* caller = QThread::currentThread();
    QThread* ranOn = nullptr;
    QThread* doneOn = nullptr;
    int value = 0;
    QThread* t = document::runInWorker(
        this, [&ranOn] { ranOn = QThread::currentThread(); return 42; },
        [&](int v) { doneOn = QThread::currentThread(); value = v; });
    QVERIFY(t != nullptr);
    QTRY_COMPARE_WITH_TIMEOUT(value, 42, 10000);
    QVERIFY(ranOn != caller);
    QCOMPARE(doneOn, caller);
  }
};

GW_TEST_GUILESS_MAIN(OutboxTest)

}  // namespace outbox_test

#include "outbox_test.moc"
