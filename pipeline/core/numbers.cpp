// Locale-independent number parsing and printing on std::from_chars / std::to_chars.
#include "core/numbers.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace gw {

std::optional<NumberPrefix> parseDoublePrefix(std::string_view text) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  // from_chars takes no leading '+'; accept one as strtod does.
  const bool plus = begin != end && *begin == '+';
  if (plus) ++begin;
  if (begin != end && (*begin == '+' || *begin == '-') && plus) return std::nullopt;
  double value = 0.0;
  const auto r = std::from_chars(begin, end, value, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr == begin) return std::nullopt;
  // from_chars reads "inf" and "nan"; a number in a plan or a file never is one.
  if (!std::isfinite(value)) return std::nullopt;
  return NumberPrefix{value, static_cast<std::size_t>(r.ptr - text.data())};
}

bool namesNonFinite(std::string_view text) {
  while (!text.empty() && (text.front() == '+' || text.front() == '-')) text.remove_prefix(1);
  auto starts = [&](const char* word) {
    for (std::size_t i = 0; word[i]; ++i)
      if (i >= text.size() || (text[i] | 0x20) != word[i]) return false;
    return true;
  };
  return starts("nan") || starts("inf");
}

std::optional<double> parseDouble(std::string_view text) {
  const auto prefix = parseDoublePrefix(text);
  if (!prefix || prefix->length != text.size()) return std::nullopt;
  return prefix->value;
}

std::optional<long long> parseInteger(std::string_view text) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end || *begin == '+') return std::nullopt;
  long long value = 0;
  const auto r = std::from_chars(begin, end, value);
  if (r.ec != std::errc() || r.ptr != end) return std::nullopt;
  return value;
}

namespace {

std::string nonFiniteText(double value) { return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf"); }

// std::to_chars in `format` with `precision` (< 0: the shortest exact text).
std::string toChars(double value, std::chars_format format, int precision) {
  if (!std::isfinite(value)) return nonFiniteText(value);
  char buffer[512];
  auto r = precision < 0 ? std::to_chars(buffer, buffer + sizeof buffer, value)
                         : std::to_chars(buffer, buffer + sizeof buffer, value, format, precision);
  if (r.ec != std::errc()) r = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, r.ptr);
}

}  // namespace

std::string formatFixed(double value, int decimals) {
  std::string out = toChars(value, std::chars_format::fixed, decimals < 0 ? 0 : decimals);
  if (out.size() > 1 && out[0] == '-' && out.find_first_not_of("-0.") == std::string::npos)
    out.erase(0, 1);  // "-0.00" reads as a sign the value does not have
  return out;
}

std::string formatGeneral(double value, int precision) {
  return toChars(value, std::chars_format::general, precision < 1 ? 1 : precision);
}

std::string formatShortest(double value) { return toChars(value, std::chars_format::general, -1); }

}  // namespace gw
