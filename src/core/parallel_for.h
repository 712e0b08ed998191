#pragma once
// How the step uses several threads: a range of independent items cut into one contiguous piece
// per thread (an OpenMP team). Callers give each item its own output, or sums whose order does
// not depend on the cut, so the results are the same bits for any thread count. The force loop
// (engine/soft_sphere_backend_impl.h) runs one team of its own through all its phases.
#include <cstddef>

#include <omp.h>

namespace silo {

// Below this many grains per thread, waking the team costs more than it saves.
inline constexpr std::size_t kMinItemsPerThread = 512;

// Piece t of [0, n) cut into `pieces` contiguous pieces starts here (the force loop's own team
// cuts its blocks the same way).
inline std::size_t piece_begin(std::size_t n, std::size_t t, std::size_t pieces) { return n * t / pieces; }

// Calls body(begin, end) on disjoint pieces covering [0, n), in parallel when threads > 1 and
// there are at least kMinItemsPerThread items for each of two threads. The team may be smaller
// than asked (OMP_THREAD_LIMIT): the pieces follow the team.
// Whether n items are worth a team of `threads`: at least kMinItemsPerThread for each of two.
inline bool worth_threads(int threads, std::size_t n) { return threads > 1 && n >= 2 * kMinItemsPerThread; }

template <class Body>
void parallel_for(int threads, std::size_t n, Body&& body) {
  if (!worth_threads(threads, n)) {
    body(std::size_t{0}, n);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
    body(piece_begin(n, t, team), piece_begin(n, t + 1, team));
  }
}

}  // namespace silo
