// Bounded, error-reporting file access: every reader of untrusted input goes through these, so a
// missing, empty or oversized file becomes a message naming the file, never a crash.
#pragma once

#include "core/result.h"

#include <cstdint>
#include <string>

namespace gw {

// Refuses files larger than this unless a caller asks for more.
constexpr std::uint64_t kDefaultMaxFileBytes = 256ull * 1024 * 1024;

// Fails with "<path>: no such file" / "is a directory" / "is empty" / "is larger than ...".
Status checkReadableFile(const std::string& path, std::uint64_t maxBytes = kDefaultMaxFileBytes);
Result<std::string> readFile(const std::string& path, std::uint64_t maxBytes = kDefaultMaxFileBytes);
// Written to a temporary file of a unique name beside `path`, fsynced, then renamed over `path`
// (and the folder fsynced): a crash leaves the old file or the new one, and two writers of one
// file never share a temporary.
Status writeFile(const std::string& path, const std::string& contents);
Status ensureDirectory(const std::string& path);
// `relative` resolved against the folder of `anchorFile`; absolute paths pass through.
std::string resolveRelativeTo(const std::string& anchorFile, const std::string& relative);

}  // namespace gw
