// groundwork: the command-line entry point. Dispatches to one subcommand; each lives in commands/.
#include "commands/commands.h"

#include <QCoreApplication>
#include <QLocale>

#include <clocale>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

// QCoreApplication adopts the desktop's locale (setlocale(LC_ALL, "")), and a German desktop
// would make the C library and Qt's default locale write 0,5. Groundwork's own code formats and
// parses numbers with core/numbers.h whatever the locale; this pins the rest (third-party
// libraries, spin boxes and table cells) to '.' right after every QCoreApplication is built, so
// that the numbers an operator reads are the numbers the arm gets. Texts and dates keep the
// user's language.
void pinNumbersToCLocale() {
  std::setlocale(LC_NUMERIC, "C");
  QLocale::setDefault(QLocale::c());
}

}  // namespace

Q_COREAPP_STARTUP_FUNCTION(pinNumbersToCLocale)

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
