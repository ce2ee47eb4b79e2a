// Included once by each executable's main file (main.cpp, gui_main.cpp, bench_peers_main.cpp).
//
// QCoreApplication adopts the desktop's locale (setlocale(LC_ALL, "")), and a German desktop
// would make the C library and Qt's default locale write 0,5. Groundwork's own code formats and
// parses numbers with core/numbers.h whatever the locale; this pins the rest (third-party
// libraries, spin boxes and table cells) to '.' right after every QCoreApplication is built, so
// that the numbers an operator reads are the numbers the arm gets. Texts and dates keep the
// user's language.
#pragma once

#include <QCoreApplication>
#include <QLocale>

#include <clocale>

namespace {

void pinNumbersToCLocale() {
  std::setlocale(LC_NUMERIC, "C");
  QLocale::setDefault(QLocale::c());
}

}  // namespace

Q_COREAPP_STARTUP_FUNCTION(pinNumbersToCLocale)
