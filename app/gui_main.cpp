// groundwork-gui: the commands that need QtWidgets and VTK (gui, screenshot, bench view, bench
// live). `groundwork` hands them over with the same arguments (commands/locations.h); run on its
// own it takes the same command lines.
#include "commands/bench.h"
#include "commands/commands.h"
#include "numbers_locale.h"

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  const char* command = argc >= 2 ? argv[1] : "";
  if (std::strcmp(command, "gui") == 0) return gw::app::runGui(argc - 1, argv + 1);
  if (std::strcmp(command, "screenshot") == 0) return gw::app::runScreenshot(argc - 1, argv + 1);
  if (std::strcmp(command, "bench") == 0 && argc >= 3) {
    if (std::strcmp(argv[2], "view") == 0) return gw::app::benchView(argc - 2, argv + 2);
    if (std::strcmp(argv[2], "live") == 0) return gw::app::benchLive(argc - 2, argv + 2);
  }
  std::fprintf(stderr,
               "groundwork-gui: runs gui, screenshot, bench view and bench live (the other commands: "
               "groundwork --help)\n");
  return 2;
}
