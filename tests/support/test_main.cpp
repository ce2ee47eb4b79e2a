// The main() of every test executable: runs the registered test (tests/support/test_main.h) its
// first argument names, with the rest of the arguments for QtTest; `--list` names them all.
// GW_TEST_TMP, the test's scratch folder, is CTest's tests/tmp/<test> unless already set.
#include "support/test_main.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

namespace gw::test {
namespace {

std::map<std::string, TestMain>& registry() {
  static std::map<std::string, TestMain> tests;
  return tests;
}

std::string stem(const char* file) {
  std::string name(file);
  if (const auto slash = name.find_last_of("/\\"); slash != std::string::npos) name.erase(0, slash + 1);
  if (const auto dot = name.rfind('.'); dot != std::string::npos) name.erase(dot);
  return name;
}

}  // namespace

Registration::Registration(const char* file, TestMain main) {
  const std::string name = stem(file);
  if (!registry().emplace(name, main).second) {
    std::fprintf(stderr, "test %s is registered twice (%s)\n", name.c_str(), file);
    std::abort();
  }
}

}  // namespace gw::test

int main(int argc, char** argv) {
  const auto& tests = gw::test::registry();
  const auto list = [&](std::FILE* to) {
    for (const auto& [name, main] : tests) std::fprintf(to, "  %s\n", name.c_str());
  };
  if (argc < 2 || std::strcmp(argv[1], "--list") == 0 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(argc < 2 ? stderr : stdout,
                 "usage: %s TEST [QtTest options and test functions]\ntests in this executable:\n", argv[0]);
    list(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const auto found = tests.find(argv[1]);
  if (found == tests.end()) {
    std::fprintf(stderr, "%s: no test named '%s'; tests in this executable:\n", argv[0], argv[1]);
    list(stderr);
    return 2;
  }
  // Run by hand (not by CTest): the test's scratch folder is the one CTest would give it, set
  // before the process starts again, since file-scope constants of the tests read it on start-up.
  const char* scratch = std::getenv("GW_TEST_TMP");
  if (!scratch || !*scratch) {
    const std::string dir = std::string(GW_TEST_TMP_ROOT) + "/" + argv[1];
    if (setenv("GW_TEST_TMP", dir.c_str(), 1) == 0) execv("/proc/self/exe", argv);
    std::fprintf(stderr, "%s: cannot start again with GW_TEST_TMP=%s\n", argv[0], dir.c_str());
    return 2;
  }
  // QtTest sees the executable and the arguments after the test's name.
  std::vector<char*> args{argv[0]};
  args.insert(args.end(), argv + 2, argv + argc);
  args.push_back(nullptr);
  return found->second(argc - 1, args.data());
}
