#pragma once
// Random numbers that are the same on every platform: std::mt19937_64 is specified bit for bit,
// but std::uniform_real_distribution is not, so the uniform draw is written out here.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

namespace silo {

// splitmix64: derives independent seeds (ensemble member k) from one master seed.
inline std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

inline std::uint64_t member_seed(std::uint64_t master, int member) {
  return splitmix64(splitmix64(master) ^ static_cast<std::uint64_t>(member));
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box-Muller, one of the pair), portable like uniform().
  double normal() {
    const double u = 1 - uniform();  // (0, 1]: the log is finite
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * std::numbers::pi * uniform());
  }

  // The engine's full state as text (the standard specifies the format), for checkpoints.
  std::string state() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  void set_state(const std::string& text) {
    std::istringstream in(text);
    in >> engine_;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace silo
