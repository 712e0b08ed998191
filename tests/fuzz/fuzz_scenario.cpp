// libFuzzer target: the scenario loader must turn any input into a Scenario or a ScenarioError,
// never a crash, a hang, an uncaught exception or undefined behaviour (built with ASan + UBSan).
// Input: the scenario text; after a NUL byte, one --set override per line.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "src/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto nul = input.find('\0');
  const std::string text = input.substr(0, nul);
  std::vector<std::string> overrides;
  if (nul != std::string::npos) {
    std::string rest = input.substr(nul + 1);
    for (std::size_t start = 0; start <= rest.size();) {
      const auto end = rest.find('\n', start);
      overrides.push_back(rest.substr(start, end == std::string::npos ? std::string::npos : end - start));
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  try {
    const silo::Scenario s = silo::parse_scenario(text, "fuzz.json", overrides);
    (void)s;
  } catch (const silo::ScenarioError&) {
    // a refusal with a reason: what bad input must get
  }
  return 0;
}
