#include "core/files.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace gw {

Status checkReadableFile(const std::string& path, std::uint64_t maxBytes) {
  std::error_code ec;
  if (path.empty()) return makeError("no file name given");
  if (!fs::exists(path, ec)) return makeError(path + ": no such file");
  if (fs::is_directory(path, ec)) return makeError(path + ": is a directory, expected a file");
  const auto size = fs::file_size(path, ec);
  if (ec) return makeError(path + ": cannot read its size (" + ec.message() + ")");
  if (size == 0) return makeError(path + ": file is empty");
  if (size > maxBytes)
    return makeError(path + ": file is " + std::to_string(size) + " bytes, more than the limit of " +
                     std::to_string(maxBytes));
  return {};
}

Result<std::string> readFile(const std::string& path, std::uint64_t maxBytes) {
  if (auto st = checkReadableFile(path, maxBytes); !st) return Error{st.error()};
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(path + ": cannot open for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

Status writeFile(const std::string& path, const std::string& contents) {
  const fs::path tmp = path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return makeError(path + ": cannot open for writing");
    out << contents;
    if (!out) return makeError(path + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);  // atomic on POSIX: readers never see half a file
  if (ec) return makeError(path + ": cannot replace (" + ec.message() + ")");
  return {};
}

Status ensureDirectory(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path)) return makeError(path + ": cannot create directory");
  return {};
}

std::string resolveRelativeTo(const std::string& anchorFile, const std::string& relative) {
  const fs::path rel(relative);
  if (rel.is_absolute()) return relative;
  return (fs::path(anchorFile).parent_path() / rel).lexically_normal().string();
}

}  // namespace gw
