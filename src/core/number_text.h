#pragma once
// Numbers as a reader wants them: a value rounded to its error, "29.12 +- 0.48" (the error to
// two significant digits), a few significant digits, and counts in words, "1 member", "2 members".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace silo {

// Every digit a double holds (17 significant): text that reads back to the same bits, for
// input decks.
inline std::string exact_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The shortest text that reads back to the same bits, for what a person reads and may retype
// (a study's --set lines): 2.5e-05, not 2.5000000000000001e-05.
inline std::string round_trip_text(double v) {
  char buf[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::isnan(v) || std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// A value to `significant` digits for prose: "0.235", "18.5", "1.2e-05".
inline std::string digits(double v, int significant = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

inline std::string with_error(double value, double error) {
  char buf[96];
  if (!std::isfinite(value)) return "nan";
  if (!(std::isfinite(error) && error > 0)) {
    std::snprintf(buf, sizeof buf, "%.6g", value);
    return buf;
  }
  const int decimals = std::max(0, 1 - static_cast<int>(std::floor(std::log10(error))));
  std::snprintf(buf, sizeof buf, "%.*f +- %.*f", decimals, value, decimals, error);
  return buf;
}

inline std::string count_of(long n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace silo
