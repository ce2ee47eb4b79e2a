#include "core/modules.h"

#include <dlfcn.h>

#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

namespace gw::modules {

const void* load(const std::string& fileName, const std::string& buildPath, const char* entry, int version,
                 std::string& error) {
  namespace fs = std::filesystem;
  std::vector<std::string> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / ".." / "lib" / "groundwork" / fileName).lexically_normal().string());
  if (!buildPath.empty()) candidates.push_back(buildPath);
  std::string tried;
  for (const auto& c : candidates) {
    if (!fs::is_regular_file(c, ec)) {
      tried += (tried.empty() ? "" : "; ") + c + ": not there";
      continue;
    }
    void* handle = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      tried += (tried.empty() ? "" : "; ") + std::string(why ? why : c + ": cannot be loaded");
      continue;
    }
    using Entry = const void* (*)();
    void* symbol = ::dlsym(handle, entry);
    Entry function = nullptr;
    std::memcpy(&function, &symbol, sizeof function);  // POSIX: dlsym's object pointer is the function
    const void* table = function ? function() : nullptr;
    int found = 0;
    if (table) std::memcpy(&found, table, sizeof found);
    if (table && found == version) return table;
    tried += (tried.empty() ? "" : "; ") + c + ": not Groundwork's module of this version";
  }
  error = fileName + " cannot be loaded (" + tried + ")";
  return nullptr;
}

}  // namespace gw::modules
