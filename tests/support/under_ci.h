// The one rule every test uses to tell whether it runs under CI, and the one way a test skips.
// Under CI (the CI environment variable set to anything but "", "0" or "false", in any case: CI
// services set CI=true, some CI=1) nothing may skip: a missing display, peer, locale or tool
// fails the test with its reason, so a machine without them cannot turn tests into silent passes.
// Elsewhere the test is skipped with the same reason, and CTest reports the executable as
// Skipped (SKIP_REGULAR_EXPRESSION in tests/CMakeLists.txt).
#pragma once

#include <QtTest/QtTest>

#include <cstdlib>
#include <string>

namespace gw::test {

inline bool underCi() {
  const char* value = std::getenv("CI");
  if (value == nullptr) return false;
  const QString v = QString::fromLocal8Bit(value).trimmed().toLower();
  return !v.isEmpty() && v != QLatin1String("0") && v != QLatin1String("false");
}

}  // namespace gw::test

// Skips the current test function with `why`, or under CI fails it with the same reason. A macro
// because QSKIP and QFAIL return from the test function.
#define GW_SKIP_OR_FAIL_UNDER_CI(why)                                                   \
  do {                                                                                  \
    const std::string gwSkipWhy = (why);                                                \
    if (gw::test::underCi()) QFAIL(("under CI no test may skip: " + gwSkipWhy).c_str()); \
    QSKIP(gwSkipWhy.c_str());                                                           \
  } while (false)
