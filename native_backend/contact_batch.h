#pragma once
// Scratch for the pair forces of a run of listed pairs, as structure of arrays. The force loop
// fills it in three branch-free passes: find the touching pairs (positions only), gather their
// velocities, then evaluate the contact law over contiguous arrays, a loop the compiler
// vectorises (sqrt and divisions two contacts at a time, SSE2). The loop then adds the forces to
// the grains in list order: the same additions, so the same bits, as the pair-by-pair loop.
//
// Why: pair by pair, whether a listed pair touches (a third of them do) and whether a contact
// slides are branches at random, and every mispredicted one costs about as much as the
// arithmetic of a contact.
#include <cstddef>
#include <cstdint>

namespace silo {

struct ContactBatch {
  static constexpr std::size_t kSize = 256;  // listed pairs per batch: ~30 KiB, in L1
  std::size_t count = 0;                     // touching pairs found
  // Per touching pair, in list order:
  std::uint32_t pair[kSize];                 // index in the list
  double dx[kSize], dy[kSize], d2[kSize];    // r_j - r_i and its square
  double reach[kSize];                       // R_i + R_j
  double ux[kSize], uy[kSize];               // u_i - u_j
  double rw[kSize];                          // R_i w_i + R_j w_j
  double gamma[kSize];                       // gamma_n, Eq. (4)
  // ... and what the law gives:
  double fx[kSize], fy[kSize];               // F_n + F_t on grain i
  double torque[kSize];                      // n x F_t: each grain's torque is its radius times this
  double overlap[kSize];                     // delta
};

}  // namespace silo
