#pragma once
// Scratch for the pair forces of a run of listed pairs, as structure of arrays. The force loop
// fills it in three branch-free passes: find the touching pairs (positions only), gather their
// velocities, then evaluate the contact law over contiguous arrays, a loop the compiler
// vectorises (two contacts at a time on SSE2, four on AVX2). The loop then adds the forces to
// the grains in list order: the same additions, so the same bits, as the pair-by-pair loop.
//
// Why: pair by pair, whether a listed pair touches (a third of them do) and whether a contact
// slides are branches at random, and every mispredicted one costs about as much as the
// arithmetic of a contact.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "contact/vec2.h"
#include "engine/step_vectors.h"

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

// The contact law over a batch's touching pairs: contiguous and branch-free, so vectorised.
// Compiled for SSE2 and for AVX2, the same bits (engine/step_vectors.h).

template <bool kDamping, bool kRotation, bool kFriction, class Law>
[[gnu::always_inline]] inline void contact_law_body(const Law& law, ContactBatch& b) {
  const std::size_t count = b.count;
  double* __restrict out_x = b.fx;
  double* __restrict out_y = b.fy;
  double* __restrict out_torque = b.torque;
  double* __restrict out_overlap = b.overlap;
  for (std::size_t k = 0; k < count; ++k) {
    const double dist = std::sqrt(b.d2[k]);
    const Vec2 nrm{b.dx[k] / dist, b.dy[k] / dist};
    Vec2 u{0, 0};
    if constexpr (kDamping) {
      u = Vec2{b.ux[k], b.uy[k]};
      if constexpr (kRotation) u = u + perp(b.rw[k], nrm);
    }
    const double overlap = b.reach[k] - dist;
    const auto f = law.evaluate_with_damping(overlap, nrm, u, b.gamma[k]);
    const Vec2 total = f.normal + f.tangential;
    out_x[k] = total.x, out_y[k] = total.y, out_overlap[k] = overlap;
    if constexpr (kRotation && kFriction) out_torque[k] = cross(nrm, f.tangential);
  }
}

template <bool kDamping, bool kRotation, bool kFriction, class Law>
void contact_law_sse2(const Law& law, ContactBatch& b) {
  contact_law_body<kDamping, kRotation, kFriction>(law, b);
}

template <bool kDamping, bool kRotation, bool kFriction, class Law>
[[gnu::target("avx2")]] void contact_law_avx2(const Law& law, ContactBatch& b) {
  contact_law_body<kDamping, kRotation, kFriction>(law, b);
}

// The batch's forces: F_n + F_t on grain i, the torque factor and the overlap of each touching pair.
template <bool kDamping, bool kRotation, bool kFriction, class Law>
void evaluate_contacts(const Law& law, ContactBatch& b, StepVectors v) {
  if (v == StepVectors::avx2) contact_law_avx2<kDamping, kRotation, kFriction>(law, b);
  else contact_law_sse2<kDamping, kRotation, kFriction>(law, b);
}

}  // namespace silo
