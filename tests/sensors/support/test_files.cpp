#include "support/test_files.h"
#include "support/scratch.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace gw::test {

std::string dataPath(const std::string& relative) {
  return std::string(GW_DATA_DIR) + "/" + relative;
}

std::string tmpPath(const std::string& name) {
  const std::string dir = scratchRoot();
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) {
    std::fprintf(stderr, "test_files: cannot write %s\n", path.c_str());
    std::abort();
  }
}

void copyPrefix(const std::string& from, const std::string& to, size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.eof() && all.empty()) {
    std::fprintf(stderr, "test_files: cannot read %s\n", from.c_str());
    std::abort();
  }
  writeBytes(to, all.substr(0, bytes));
}

}  // namespace gw::test
