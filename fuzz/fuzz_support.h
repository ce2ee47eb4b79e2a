// Helpers shared by the fuzz targets: a scratch folder in memory (/dev/shm) for loaders that only
// take a path, and a quiet PCL.
#pragma once

#include <pcl/console/print.h>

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

inline void quietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

}  // namespace gw::fuzz
