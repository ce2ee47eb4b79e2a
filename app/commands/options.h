// The one option layer of the subcommands, on top of QCommandLineParser: an option's text, and its
// number or whole number checked against a range. Every refusal names the option ("--tau: expected
// a number from 0 to 0.999, got 'x'"); the commands print it with usage() and exit 2.
#pragma once

#include "core/result.h"

#include <QCommandLineParser>

#include <string>

namespace gw::app {

// The value of --name as UTF-8 (its default when it is not given; "" when it has none).
std::string opt(const QCommandLineParser& p, const char* name);

// The whole of `text` as a number in [lo, hi] (C locale, whatever the desktop's; "inf", "1e400",
// "2,5" and "3s" are errors naming --option).
Result<double> numberOption(const std::string& text, const std::string& option, double lo, double hi);
// The whole of `text` as a whole number in [lo, hi] ("1.5", "1e3" and "7 " are errors naming --option).
Result<long long> integerOption(const std::string& text, const std::string& option, long long lo, long long hi);

// --name's value (or default) as a number in [lo, hi]; "--name is required" when it is neither
// given nor has a default.
Result<double> number(const QCommandLineParser& p, const char* name, double lo, double hi);
// --name's value (or default) as a whole number in [lo, hi]; "--name is required" as number().
Result<long long> integer(const QCommandLineParser& p, const char* name, long long lo, long long hi);

}  // namespace gw::app
