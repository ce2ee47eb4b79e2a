// Timing for the `bench` subcommands: medians of this thread's CPU time (the primary figure: on a
// shared machine wall time also counts the time other processes held the core) and of wall time,
// and the one JSON line every bench prints and also writes to a file.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace gw::bench {

struct Timing {
  double cpuMs = 0, wallMs = 0;
};

double threadCpuMs();
double median(std::vector<double> values);  // 0 when empty

// Runs `work` `repeats` times and gives the median CPU and wall time of one run.
Timing medianMs(int repeats, const std::function<void()>& work);

// Prints `line` as one JSON line on stdout and writes it (with a newline) to `path`; false, with
// a message on stderr, when the file cannot be written.
bool report(const nlohmann::json& line, const std::string& path);

}  // namespace gw::bench
