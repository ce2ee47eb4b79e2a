// core/files: writeFile replaces a file whole through a temporary of its own (issue 23: it used one
// fixed ".part" name, so two writers of one file could rename each other's half-written bytes),
// leaves no temporary behind, and reports a folder it cannot write into.
#include "core/files.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <filesystem>
#include <thread>
#include <vector>

namespace files_test {

using namespace gw;
namespace fs = std::filesystem;

class FilesTest : public QObject {
  Q_OBJECT
  fs::path dir_;

  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    return names;
  }

 private slots:
  void init() {
    dir_ = fs::path(test::scratchRoot()) / "files";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  void a_write_replaces_the_file_and_leaves_no_temporary() {
    const std::string path = (dir_ / "session.json").string();
    QVERIFY(writeFile(path, "first"));
    QVERIFY(writeFile(path, "second, longer"));
    QCOMPARE(readFile(path).value(), std::string("second, longer"));
    QCOMPARE(entries(), std::vector<std::string>{"session.json"});
  }

  void a_leftover_part_file_of_the_old_name_is_neither_used_nor_harmful() {
    const std::string path = (dir_ / "plan.json").string();
    QVERIFY(writeFile(path + ".part", "someone else's half-written bytes"));
    QVERIFY(writeFile(path, "mine"));
    QCOMPARE(readFile(path).value(), std::string("mine"));
    QCOMPARE(readFile(path + ".part").value(), std::string("someone else's half-written bytes"));
  }

  void concurrent_writers_of_one_file_each_write_a_whole_file() {
    const std::string path = (dir_ / "shared.json").string();
    std::vector<std::string> contents;
    for (int i = 0; i < 8; ++i) contents.push_back(std::string(200000 + i, char('a' + i)));
    std::vector<std::thread> writers;
    std::atomic<int> failures{0};
    for (int i = 0; i < 8; ++i)
      writers.emplace_back([&, i] {
        for (int k = 0; k < 20; ++k)
          if (!writeFile(path, contents[std::size_t(i)])) ++failures;
      });
    for (auto& t : writers) t.join();
    QCOMPARE(failures.load(), 0);
    const std::string final = readFile(path).value();
    bool whole = false;
    for (const auto& c : contents) whole = whole || final == c;
    QVERIFY2(whole, "the file is a mix of two writers");
    QCOMPARE(entries(), std::vector<std::string>{"shared.json"});
  }

  void a_folder_that_does_not_exist_is_an_error_naming_the_file() {
    const std::string path = (dir_ / "missing" / "x.json").string();
    auto st = writeFile(path, "x");
    QVERIFY(!st);
    QVERIFY2(st.error().find(path + ": cannot open for writing") == 0, st.error().c_str());
  }
};

GW_TEST_GUILESS_MAIN(FilesTest)

}  // namespace files_test

#include "files_test.moc"
