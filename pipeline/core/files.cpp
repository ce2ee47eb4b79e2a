#include "core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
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

namespace {

// write(2) until every byte is out (it may write less than asked, or be interrupted).
bool writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n, size -= std::size_t(n);
  }
  return true;
}

// A temporary name beside `path` that no other writer (another thread, another process writing
// the same file) uses: the process id, a per-process counter and the clock. O_EXCL makes sure.
std::string temporaryName(const std::string& path, int attempt) {
  static std::atomic<unsigned long> counter{0};
  const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
  return path + ".part-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
         std::to_string((now ^ (long long)(attempt) << 20) & 0xffffff);
}

std::string errnoText() { return std::strerror(errno); }

}  // namespace

Status writeFile(const std::string& path, const std::string& contents) {
  int fd = -1;
  std::string tmp;
  for (int attempt = 0; attempt < 8 && fd < 0; ++attempt) {
    tmp = temporaryName(path, attempt);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);  // the umask applies
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) return makeError(path + ": cannot open for writing (" + errnoText() + ")");
  // The bytes reach the disk before the rename makes them the file: a crash or power cut leaves
  // the old file or the new one, never an empty or half-written one under the real name.
  const bool written = writeAll(fd, contents.data(), contents.size());
  const std::string writeError = written ? std::string() : errnoText();
  const bool synced = written && ::fsync(fd) == 0;
  const std::string syncError = written && !synced ? errnoText() : std::string();
  ::close(fd);
  std::error_code ec;
  if (!written || !synced) {
    fs::remove(tmp, ec);
    return makeError(path + ": write failed (" + (written ? syncError : writeError) + ")");
  }
  fs::rename(tmp, path, ec);  // atomic on POSIX: readers never see half a file
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    return makeError(path + ": cannot replace (" + ec.message() + ")");
  }
  // The rename itself is durable once the folder's entry is on disk.
  const fs::path parent = fs::path(path).parent_path();
  const int dir = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);  // some file systems refuse fsync on a folder; the file itself is synced
    ::close(dir);
  }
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
