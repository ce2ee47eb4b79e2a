// Locale-independent numbers: every number Groundwork parses or prints goes through here.
//
// The C library's strtod/printf follow LC_NUMERIC, which QApplication sets from the desktop
// (a German desktop writes 0,5). What the operator approves must be what the arm runs, so numbers
// are read with std::from_chars and written with std::to_chars: always '.', never a thousands
// separator, and a parse succeeds only when the whole token is a number.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace gw {

// The whole of `text` as a finite double ("0.45", "-1e-3", "+2"); nullopt for anything else
// ("0,45", "1.5cm", "", "nan", "inf", out of range). Leading and trailing spaces are not allowed.
std::optional<double> parseDouble(std::string_view text);

// The whole of `text` as an integer in [INT64_MIN, INT64_MAX]; nullopt otherwise.
std::optional<long long> parseInteger(std::string_view text);

// True for a token that strtod would read as infinite or NaN ("nan", "-Inf", "infinity"), so that
// an error can say "not finite" rather than "not a number".
bool namesNonFinite(std::string_view text);

// The longest number at the start of `text` (like strtod, but always with '.'): its value and how
// many characters it used, or nullopt when `text` does not start with a number.
struct NumberPrefix {
  double value = 0.0;
  std::size_t length = 0;
};
std::optional<NumberPrefix> parseDoublePrefix(std::string_view text);

// `value` with exactly `decimals` digits after '.' (printf's "%.Nf" in the C locale).
std::string formatFixed(double value, int decimals);

// `value` as printf's "%.Ng" writes it in the C locale ("2.5", "90", "1e-07"); N = `precision`.
std::string formatGeneral(double value, int precision = 6);

// The shortest text that reads back as exactly `value` ("0.1", "2.5", "1e-07").
std::string formatShortest(double value);

}  // namespace gw
