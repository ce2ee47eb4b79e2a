// groundwork-headless: the command-line entry point behind the front (front_main.cpp), which hands it
// every command line but --help. Dispatches to one subcommand; each lives in commands/.
// The headless commands run in this executable, which links no QtWidgets, VTK or Open3D; the GUI
// commands (gui, screenshot, bench view and live) and `bench perceive --peers` are handed to
// groundwork-gui and groundwork-bench-peers beside it (commands/locations.h, docs/install.md).
#include "commands/commands.h"
#include "commands/locations.h"
#include "numbers_locale.h"

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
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
