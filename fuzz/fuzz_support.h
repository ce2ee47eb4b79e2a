// Helpers shared by the fuzz targets: a scratch folder in memory (/dev/shm) for loaders that only
// take a path, a quiet PCL (for the targets whose stages link it), and a reader of the input's
// steering bytes.
#pragma once

#if __has_include(<pcl/console/print.h>)
#include <pcl/console/print.h>
#define GW_FUZZ_HAS_PCL 1
#endif

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace gw::fuzz {

// A folder of this process's own, created once and removed at exit.
inline const std::string& scratchDir() {
  static const std::string dir = [] {
    const std::filesystem::path base =
        std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    const auto path = base / ("gw-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    static const std::string removeAtExit = path.string();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(removeAtExit, ignored);
    });
    return path.string();
  }();
  return dir;
}

inline std::string scratchPath(const std::string& name) { return scratchDir() + "/" + name; }

inline void writeFile(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();  // the harness is broken, not the parser
}

#ifdef GW_FUZZ_HAS_PCL
inline void quietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
#endif

}  // namespace gw::fuzz

namespace gw::fuzz {

// Reads a fuzz input front to back: small numbers to steer the harness, then the rest as text.
// Past the end every read gives 0 / "" (the input decides, never the harness).
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}
  std::uint8_t byte() { return n_ ? (--n_, *p_++) : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | byte() << 8); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(u16() | static_cast<std::uint32_t>(u16()) << 16); }
  // Up to `max` bytes, ended early by a 0 byte (consumed).
  std::string text(std::size_t max) {
    std::string out;
    while (n_ && out.size() < max) {
      const char c = static_cast<char>(byte());
      if (c == 0) break;
      out.push_back(c);
    }
    return out;
  }
  std::string rest() {
    std::string out(reinterpret_cast<const char*>(p_), n_);
    p_ += n_, n_ = 0;
    return out;
  }
  std::size_t left() const { return n_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
};

inline void writeText(const std::string& path, const std::string& text) {
  writeFile(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace gw::fuzz
