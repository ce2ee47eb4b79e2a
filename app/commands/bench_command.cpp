// groundwork bench: dispatches to the benchmarks, which print one JSON line of medians (thread
// CPU time, one thread) and write it to a file so that figures can be compared across commits.
#include "commands/bench.h"
#include "commands/commands.h"
#include "commands/locations.h"

#include <cstdio>
#include <string>

namespace gw::app {

int runBench(int argc, char** argv) {
  const std::string what = argc >= 2 ? argv[1] : "";
  if (what == "perceive") return benchPerceive(argc - 1, argv + 1);
  if (what == "lidar") return benchLidar(argc - 1, argv + 1);
  if (what == "loop") return benchLoop(argc - 1, argv + 1);
  // The workbench's benchmarks need QtWidgets and VTK: groundwork-gui runs them (app/gui_main.cpp).
  if (what == "live" || what == "view") return handOver("groundwork-gui");
  std::fprintf(stderr,
               "usage: groundwork bench perceive [--pcd FILE] [--peers] [--repeats N] [--out FILE]\n"
               "       groundwork bench lidar --bin FILE (--calib FILE --image FILE | --scene FILE)\n"
               "       groundwork bench loop [--iterations N] [--image-format png|jpeg]\n"
               "       groundwork bench live [--pcd FILE] [--rate HZ] [--seconds S]\n"
               "       groundwork bench view [--pcd FILE] [--points N] [--size WxH] [--frames N]\n");
  return 2;
}

}  // namespace gw::app
