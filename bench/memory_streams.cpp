// What this machine's memory alone costs a step, per grain, at the sizes of bench/scaling.sh.
//
//   ./build/bench/silo_memory_streams [--repeats 7] [--work K]
//
// One pass over n grains moving the bytes the fused step moves (native_backend/
// soft_sphere_backend_impl.h), with almost no arithmetic: it reads the state, the radius, the
// forces and the inverse masses and inertias (11 arrays of doubles) and 3 listed pairs with their
// damping (the paper silo has 2.8), and writes back the state and the forces (8 arrays). That is
// 136 bytes read and 64 written per grain, structure of arrays, as the backend holds them.
// The rise of this floor from the caches to memory is what bandwidth alone explains; a step
// that rises more is not overlapping its arithmetic with its memory traffic.
// --work K adds K chained square roots per grain (independent from grain to grain, as a step's
// contacts are), so that the pass costs about what a step costs in the caches: how much of the
// memory's cost such a pass still pays shows how much a plain stream overlaps.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

constexpr int kRead = 11, kWrite = 8, kPairsPerGrain = 3;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Nanoseconds per grain of one pass, median of `repeats` (after one untimed pass).
double pass_ns(std::size_t n, int repeats, int work) {
  std::vector<std::vector<double>> a(kRead, std::vector<double>(n, 1.0));
  std::vector<std::uint32_t> pair_i(kPairsPerGrain * n), pair_j(kPairsPerGrain * n);
  std::vector<double> gamma(kPairsPerGrain * n, 0.5);
  for (std::size_t p = 0; p < pair_i.size(); ++p) pair_i[p] = static_cast<std::uint32_t>(p / kPairsPerGrain), pair_j[p] = pair_i[p];
  double* arr[kRead];
  for (int k = 0; k < kRead; ++k) arr[k] = a[static_cast<std::size_t>(k)].data();
  volatile double sink = 0;
  std::vector<double> times;
  for (int r = 0; r <= repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double s = 0;
      for (int k = 0; k < kRead; ++k) s += arr[k][i];
      for (std::size_t p = kPairsPerGrain * i; p < kPairsPerGrain * (i + 1); ++p) s += gamma[p] + pair_i[p] + pair_j[p];
      for (int q = 0; q < work; ++q) s = std::sqrt(s + 1.0);
      for (int k = 0; k < kWrite; ++k) arr[k][i] = 0.5 * arr[k][i] + 1e-9 * s;
      total += s;
    }
    sink = sink + total;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r > 0) times.push_back(seconds / static_cast<double>(n) * 1e9);
  }
  return median(times);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 7, work = 0;
  for (int k = 1; k + 1 < argc; ++k) {
    if (std::string(argv[k]) == "--repeats") repeats = std::max(1, std::atoi(argv[k + 1]));
    if (std::string(argv[k]) == "--work") work = std::max(0, std::atoi(argv[k + 1]));
  }
  const int bytes = kRead * 8 + kPairsPerGrain * 16, written = kWrite * 8;
  std::printf("one pass moving a step's bytes: %d read and %d written per grain, %d square roots; median of %d passes\n", bytes,
              written, work, repeats);
  std::printf("%9s %12s %12s %10s\n", "grains", "MiB", "ns/grain", "GB/s");
  for (const std::size_t n : {1000ul, 13200ul, 118312ul, 328536ul, 1064320ul}) {
    const double ns = pass_ns(n, repeats, work);
    const double mib = static_cast<double>(n) * (bytes + written) / (1 << 20);
    std::printf("%9zu %12.1f %12.2f %10.1f\n", n, mib, ns, (bytes + written) / ns);
  }
}
