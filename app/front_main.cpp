// groundwork: the front (docs/architecture.md, "Start-up"). It links nothing but the C library:
// `groundwork --help` prints the command list (built into it from groundwork-headless --help, so
// the two never differ) without loading Qt, OpenCV, PCL or FCL; any other command line goes,
// unchanged (argv[0] included), to groundwork-headless beside it, which runs the command or hands
// it on to groundwork-gui or groundwork-bench-peers (commands/locations.h).
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>

extern const char kGroundworkHelp[];  // front_help.cpp, generated (cmake/front_help.cmake)

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::fputs(kGroundworkHelp, stdout);
    return argc < 2 ? 2 : 0;
  }
  // The folder of the file this process runs (a link to it, as in the examples test, is followed).
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "groundwork: cannot find its own executable (/proc/self/exe: %s)\n", std::strerror(errno));
    return 2;
  }
  self[n] = '\0';
  char* slash = std::strrchr(self, '/');
  static const char kHeadless[] = "groundwork-headless";
  if (slash == nullptr || std::size_t(slash - self) + 1 + sizeof kHeadless > sizeof self) {
    std::fprintf(stderr, "groundwork: cannot find its own folder (%s)\n", self);
    return 2;
  }
  std::memcpy(slash + 1, kHeadless, sizeof kHeadless);
  ::execv(self, argv);  // returns only on failure
  std::fprintf(stderr, "groundwork: cannot start %s: %s (build the target groundwork-headless, or install Groundwork)\n",
               self, std::strerror(errno));
  return 2;
}
