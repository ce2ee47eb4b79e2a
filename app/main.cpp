// groundwork-headless: the command-line entry point behind the front (front_main.cpp), which hands it
// every command line but --help. Dispatches to one subcommand; each lives in commands/.
// The headless commands run in this executable, which links no QtWidgets, VTK or Open3D; the GUI
// commands (gui, screenshot, bench view and live) and `bench perceive --peers` are handed to
// groundwork-gui and groundwork-bench-peers beside it (commands/locations.h, docs/install.md).
#include "commands/commands.h"
#include "commands/locations.h"
#include "numbers_locale.h"

#include <malloc.h>

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  // A frame's buffers (a 640x480 image is 0.9 MB, its cloud 5 MB) come from the heap and go back to
  // it, instead of one fresh mmap each that the kernel zeroes page by page (glibc's default for
  // anything over 128 KB): perceive of the sample takes about 10 000 page faults fewer. Freed memory
  // over 64 MB is still returned to the system (docs/architecture.md, "Start-up").
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  gw::app::rememberCommandLine(argc, argv);
  const auto& table = gw::app::commandTable();
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::printf("usage: groundwork <command> [options]\n\ncommands:\n");
    for (const auto& c : table) std::printf("  %-12s %s\n", c.name, c.summary);
    std::printf("\n'groundwork <command> --help' describes a command's options.\n");
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : table)
    if (std::strcmp(argv[1], c.name) == 0) return c.run ? c.run(argc - 1, argv + 1) : gw::app::handOver(c.helper);
  std::fprintf(stderr, "groundwork: unknown command '%s' (try --help)\n", argv[1]);
  return 2;
}
