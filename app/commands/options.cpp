// The option layer (see the header).
#include "commands/options.h"

#include "core/numbers.h"

#include <charconv>

namespace gw::app {

std::string opt(const QCommandLineParser& p, const char* name) {
  return p.value(QString::fromLatin1(name)).toStdString();
}

Result<double> numberOption(const std::string& text, const std::string& option, double lo, double hi) {
  if (const auto v = parseDouble(text); v && *v >= lo && *v <= hi) return *v;
  return makeError("--" + option + ": expected a number from " + formatGeneral(lo) + " to " + formatGeneral(hi) +
                   ", got '" + text + "'");
}

Result<long long> integerOption(const std::string& text, const std::string& option, long long lo, long long hi) {
  long long v = 0;
  const char* end = text.data() + text.size();
  const auto [at, ec] = std::from_chars(text.data(), end, v);
  if (!text.empty() && ec == std::errc() && at == end && v >= lo && v <= hi) return v;
  return makeError("--" + option + ": expected a whole number from " + std::to_string(lo) + " to " +
                   std::to_string(hi) + ", got '" + text + "'");
}

namespace {

// An option that is not given and has no default has nothing to parse.
bool missing(const QCommandLineParser& p, const char* name) {
  return !p.isSet(QString::fromLatin1(name)) && p.value(QString::fromLatin1(name)).isEmpty();
}

}  // namespace

Result<double> number(const QCommandLineParser& p, const char* name, double lo, double hi) {
  if (missing(p, name)) return makeError(std::string("--") + name + " is required");
  return numberOption(opt(p, name), name, lo, hi);
}

Result<long long> integer(const QCommandLineParser& p, const char* name, long long lo, long long hi) {
  if (missing(p, name)) return makeError(std::string("--") + name + " is required");
  return integerOption(opt(p, name), name, lo, hi);
}

}  // namespace gw::app
