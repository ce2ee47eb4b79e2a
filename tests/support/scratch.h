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

}  // namespace gw::test
