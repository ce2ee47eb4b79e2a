// Paths into the shared data and this test's scratch folder, and small writers for the bad or
// synthetic files the sensor tests feed to the loaders.
#pragma once

#include <string>

namespace gw::test {

std::string dataPath(const std::string& relative);  // GW_DATA_DIR/relative
std::string tmpPath(const std::string& name);       // GW_TEST_TMP/name (folder created)
void writeBytes(const std::string& path, const std::string& bytes);  // aborts on failure
// A file's first `bytes` bytes copied to `to`.
void copyPrefix(const std::string& from, const std::string& to, size_t bytes);

}  // namespace gw::test
