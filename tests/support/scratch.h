// The scratch folder of the running test: CTest sets GW_TEST_TMP for each test (one folder per
// test executable, under the build tree), so support libraries compiled once serve every test.
#pragma once

#include <cstdlib>
#include <string>

namespace gw::test {

inline std::string scratchRoot() {
  const char* dir = std::getenv("GW_TEST_TMP");
  return dir && *dir ? std::string(dir) : std::string("gw-test-tmp");
}

// The same folder as a C string, for the places that take one (QString, std::filesystem::path).
inline const char* scratchDir() {
  static const std::string dir = scratchRoot();
  return dir.c_str();
}

}  // namespace gw::test
