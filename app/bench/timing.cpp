// Medians of CPU and wall time for the bench subcommands, and their JSON report.
#include "bench/timing.h"
#include "core/json_limits.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>

namespace gw::bench {

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) / 1e6;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

Timing medianMs(int repeats, const std::function<void()>& work) {
  std::vector<double> cpu, wall;
  for (int i = 0; i < repeats; ++i) {
    const double cpu0 = threadCpuMs();
    const auto start = std::chrono::steady_clock::now();
    work();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    cpu.push_back(threadCpuMs() - cpu0);
  }
  return {median(cpu), median(wall)};
}

bool report(const nlohmann::json& line, const std::string& path) {
  const std::string text = dumpLenient(line);
  std::printf("%s\n", text.c_str());
  // The file's folder is made, as perceive makes its own (`--out out/bench_loop.json` in a fresh clone).
  std::error_code ec;
  if (const auto folder = std::filesystem::path(path).parent_path(); !folder.empty())
    std::filesystem::create_directories(folder, ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text << "\n";
  if (!out) {
    std::fprintf(stderr, "groundwork: cannot write the bench figures to %s\n", path.c_str());
    return false;
  }
  std::fprintf(stderr, "wrote %s\n", path.c_str());
  return true;
}

}  // namespace gw::bench
