// The comma-decimal locales the locale tests switch the C library to (de_DE.UTF-8, fr_FR.UTF-8;
// scripts/install-deps.sh generates both). Under CI a missing locale fails the test instead of
// skipping it (support/under_ci.h), so a machine without them cannot turn the locale tests into
// silent passes.
#pragma once

#include <QtTest/QtTest>

#include "support/under_ci.h"

#include <clocale>
#include <cstdlib>
#include <cstring>
#include <string>

namespace gw::test {

inline const char* const kCommaLocales[] = {"de_DE.UTF-8", "fr_FR.UTF-8"};

// Switches LC_ALL to `name`; false (with a QtTest failure under CI, else a skip) when the
// machine does not have it. The caller restores "C" with restoreCLocale().
inline bool useLocale(const char* name) {
  if (std::setlocale(LC_ALL, name) != nullptr) {
    // The locale really writes a comma: otherwise the test would prove nothing.
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", 0.5);
    if (std::strcmp(buf, "0,5") == 0) return true;
  }
  std::setlocale(LC_ALL, "C");
  const std::string why = std::string("locale ") + name + " is not installed (locale-gen " + name + ")";
  if (underCi()) QTest::qFail(why.c_str(), __FILE__, __LINE__);
  else QTest::qSkip(why.c_str(), __FILE__, __LINE__);
  return false;
}

inline void restoreCLocale() { std::setlocale(LC_ALL, "C"); }

}  // namespace gw::test
