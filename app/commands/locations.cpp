#include "commands/locations.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#ifndef GW_SOURCE_SHARED_DIR
#define GW_SOURCE_SHARED_DIR ""
#endif

namespace gw::app {
namespace {

namespace fs = std::filesystem;

int gArgc = 0;
char** gArgv = nullptr;

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool isDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// `relative` under the installed data folder, else under ../shared beside the source tree.
std::string installedOrShared(const std::string& installed, const std::string& shared) {
  const std::string data = installedDataFolder();
  if (!data.empty() && isFile(fs::path(data) / installed)) return (fs::path(data) / installed).string();
  const fs::path beside = fs::path(GW_SOURCE_SHARED_DIR) / shared;
  if (std::strlen(GW_SOURCE_SHARED_DIR) > 0 && isFile(beside)) return beside.lexically_normal().string();
  return {};
}

}  // namespace

void rememberCommandLine(int argc, char** argv) {
  gArgc = argc;
  gArgv = argv;
}

std::string executableFolder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

int handOver(const char* executable) {
  const std::string here = executableFolder();
  const fs::path beside = fs::path(here) / executable;
  if (isFile(beside) && gArgv != nullptr) {
    ::execv(beside.c_str(), gArgv);  // returns only on failure
    std::fprintf(stderr, "groundwork: cannot start %s: %s\n", beside.c_str(), std::strerror(errno));
    return 2;
  }
  std::fprintf(stderr,
               "groundwork: '%s' is done by %s, which is not beside this executable (no %s; build "
               "the target %s, or install Groundwork)\n",
               gArgc > 1 ? gArgv[1] : "this command", executable, beside.c_str(), executable);
  return 2;
}

std::string installedDataFolder() {
  const std::string here = executableFolder();
  if (here.empty()) return {};
  const fs::path data = (fs::path(here) / ".." / "share" / "groundwork").lexically_normal();
  return isDirectory(data) ? data.string() : std::string();
}

std::string samplePcd() {
  return installedOrShared("samples/data/pcd/table_scene_mug_stereo_textured.pcd",
                           "data/pcd/table_scene_mug_stereo_textured.pcd");
}

std::string paperTableFile() { return installedOrShared("paper/table.json", "paper/table.json"); }

}  // namespace gw::app
