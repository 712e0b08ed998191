#pragma once
// One row of a results CSV that silo-dem wrote: n comma-separated numbers.
#include <cstdlib>
#include <string>

namespace silo {

// Reads n numbers into out; false when one is missing or a separator is not a comma. strtod, not
// operator>>: it reads the "nan" of a profile bin without error bars, and 17 digits exactly.
inline bool read_csv_numbers(const std::string& line, double* out, int n) {
  const char* p = line.c_str();
  for (int k = 0; k < n; ++k) {
    char* end = nullptr;
    out[k] = std::strtod(p, &end);
    if (end == p || (k < n - 1 && *end != ',')) return false;
    p = end + 1;
  }
  return true;
}

}  // namespace silo
