#pragma once
// The one way the step uses several threads: a range of independent items cut into one
// contiguous piece per thread (an OpenMP team). Callers give each item its own output, or sums
// whose order does not depend on the cut, so the results are the same bits for any thread count.
#include <cstddef>

#include <omp.h>

namespace silo {

// Below this many grains per thread, waking the team costs more than it saves.
inline constexpr std::size_t kMinItemsPerThread = 512;

// Calls body(begin, end) on disjoint pieces covering [0, n), in parallel when threads > 1 and
// there are at least min_per_thread items for each of two threads. Returns the number of pieces:
// piece t is [piece_begin(n, t, pieces), piece_begin(n, t + 1, pieces)).
inline std::size_t piece_begin(std::size_t n, std::size_t t, std::size_t pieces) { return n * t / pieces; }

template <class Body>
std::size_t parallel_for(int threads, std::size_t n, Body&& body, std::size_t min_per_thread = kMinItemsPerThread) {
  if (threads <= 1 || n < 2 * min_per_thread) {
    body(std::size_t{0}, n);
    return 1;
  }
  std::size_t pieces = 1;
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
    if (t == 0) pieces = team;  // the team may be smaller than asked (OMP_THREAD_LIMIT)
    body(piece_begin(n, t, team), piece_begin(n, t + 1, team));
  }
  return pieces;
}

}  // namespace silo
