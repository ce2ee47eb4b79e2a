// groundwork: the command-line entry point. Dispatches to one subcommand; each lives in commands/.
#include "commands/commands.h"

#include <cstdio>
#include <cstring>
#include <string>

int main(int argc, char** argv) {
  const auto& table = gw::app::commandTable();
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::printf("usage: groundwork <command> [options]\n\ncommands:\n");
    for (const auto& c : table) std::printf("  %-12s %s\n", c.name, c.summary);
    std::printf("\n'groundwork <command> --help' describes a command's options.\n");
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : table)
    if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
  std::fprintf(stderr, "groundwork: unknown command '%s' (try --help)\n", argv[1]);
  return 2;
}
