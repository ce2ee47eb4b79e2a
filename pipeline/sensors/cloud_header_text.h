// What the PCD and PLY readers (pcd_reader.cpp, ply_reader.cpp) share: a header read line by
// line with a cap on each line's length, overflow-safe sizes, word splitting, whole-number parsing
// and the byte size of a PCL field type. Internal to pipeline/sensors.
#pragma once

#include <pcl/PCLPointCloud2.h>

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

namespace gw::sensors::cloud_text {

// The lines of a header as std::getline reads them, with at most kMaxHeaderLine bytes of each kept
// and the rest skipped: a header line is short, and a file of one 1 GB line costs no 1 GB string.
constexpr std::size_t kMaxHeaderLine = 64 * 1024;

class HeaderLines {
 public:
  explicit HeaderLines(const std::string& path) : file_(std::fopen(path.c_str(), "rb")) {}
  ~HeaderLines() {
    if (file_) std::fclose(file_);
  }
  HeaderLines(const HeaderLines&) = delete;
  HeaderLines& operator=(const HeaderLines&) = delete;
  bool opened() const { return file_ != nullptr; }
  // The next line without its '\n'; false at the end of the file. `longer`: bytes were skipped.
  bool next(std::string& line, bool& longer) {
    line.clear();
    longer = false;
    bool any = false;
    for (int c; (c = getc_unlocked(file_)) != EOF;) {
      ++offset_, any = true;
      if (c == '\n') return true;
      if (line.size() < kMaxHeaderLine) line.push_back(char(c));
      else longer = true;
    }
    return any;
  }
  // Bytes consumed so far: where the next line starts.
  std::uint64_t offset() const { return offset_; }

 private:
  std::FILE* file_;
  std::uint64_t offset_ = 0;
};

// a * b, or the largest uint64 when that overflows.
inline std::uint64_t saturatingProduct(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

inline std::vector<std::string> splitWords(const std::string& line, const char* separators) {
  std::vector<std::string> tokens;
  for (std::size_t at = line.find_first_not_of(separators); at != std::string::npos;) {
    const std::size_t end = line.find_first_of(separators, at);
    tokens.push_back(line.substr(at, end == std::string::npos ? std::string::npos : end - at));
    at = end == std::string::npos ? end : line.find_first_not_of(separators, end);
  }
  return tokens;
}

template <typename T>
inline bool wholeNumber(const std::string& text, T& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

inline std::size_t fieldBytes(std::uint8_t type) {
  using F = pcl::PCLPointField;
  return type == F::INT8 || type == F::UINT8 ? 1 : type == F::INT16 || type == F::UINT16 ? 2
         : type == F::FLOAT64 ? 8 : 4;
}

}  // namespace gw::sensors::cloud_text
