// The contact law's pass over a batch of touching pairs is compiled for SSE2 and for AVX2
// (engine/contact_batch.h, engine/step_vectors.h), chosen by the CPU. Both give
// the same bits: for contacts that stick and that slide, with and without damping and rotation,
// in the vector body and the scalar tail. Both also give the bits of the law evaluated pair by
// pair (contact/linear_spring_dashpot.h), which is what a CPU without AVX2 can check.
// (A whole silo: tests/test_thread_determinism.cpp.)
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

#include <doctest/doctest.h>

#include "contact/linear_spring_dashpot.h"
#include "engine/contact_batch.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// A batch of `count` contacts at random: overlaps up to 5% of the reach, relative velocities
// from 0.01 to 100, a tenth of them with no tangential motion at all (u_t = 0: the Coulomb
// quotient is inf or NaN and must be discarded).
void fill(ContactBatch& b, std::size_t count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
  b.count = count;
  for (std::size_t k = 0; k < count; ++k) {
    const double overlap = 0.05 * std::pow(unit(rng), 3);  // many light contacts, which slide
    const double reach = 0.9 + 0.2 * unit(rng), dist = reach * (1 - overlap), angle = 6.283185307179586 * unit(rng);
    b.pair[k] = static_cast<std::uint32_t>(k);
    b.dx[k] = dist * std::cos(angle), b.dy[k] = dist * std::sin(angle);
    b.d2[k] = b.dx[k] * b.dx[k] + b.dy[k] * b.dy[k];
    b.reach[k] = reach;
    const double speed = std::pow(10.0, -2 + 4 * unit(rng));
    b.ux[k] = speed * sym(rng), b.uy[k] = speed * sym(rng), b.rw[k] = speed * sym(rng);
    if (k % 10 == 3) {  // along the normal only
      const double un = speed * sym(rng), dist2 = std::sqrt(b.d2[k]);
      b.ux[k] = un * b.dx[k] / dist2, b.uy[k] = un * b.dy[k] / dist2, b.rw[k] = 0;
    }
    b.gamma[k] = 10 + 40 * unit(rng);
  }
}

bool same_outputs(const ContactBatch& a, const ContactBatch& b, std::size_t count, bool torque) {
  auto same = [count](const double* p, const double* q) { return std::memcmp(p, q, count * sizeof(double)) == 0; };
  return same(a.fx, b.fx) && same(a.fy, b.fy) && same(a.overlap, b.overlap) && (!torque || same(a.torque, b.torque));
}

// The law pair by pair, as the engine's pair path calls it, into `out`'s fx, fy, torque, overlap.
template <bool kDamping, bool kRotation, bool kFriction, class Law>
void law_pair_by_pair(const Law& law, const ContactBatch& in, ContactBatch& out) {
  for (std::size_t k = 0; k < in.count; ++k) {
    const double dist = std::sqrt(in.d2[k]);
    const Vec2 nrm{in.dx[k] / dist, in.dy[k] / dist};
    Vec2 u{0, 0};
    if constexpr (kDamping) {
      u = Vec2{in.ux[k], in.uy[k]};
      if constexpr (kRotation) u = u + perp(in.rw[k], nrm);
    }
    out.overlap[k] = in.reach[k] - dist;
    const ContactForce f = law.evaluate_with_damping(out.overlap[k], nrm, u, in.gamma[k]);
    out.fx[k] = f.normal.x + f.tangential.x, out.fy[k] = f.normal.y + f.tangential.y;
    if constexpr (kRotation && kFriction) out.torque[k] = cross(nrm, f.tangential);
  }
}

// `avx2`: whether this CPU also runs the AVX2 pass (otherwise the SSE2 pass is checked against
// the law pair by pair only).
template <bool kDamping, bool kRotation, bool kFriction>
void check_law_passes_agree(const char* what, bool avx2_too) {
  INFO(what);
  ContactParams p;
  p.stiffness = 1e6, p.restitution = 0.9, p.friction = 0.5;
  const LinearSpringDashpotT<kDamping, kFriction> law(p);
  static ContactBatch in, sse2, avx2, scalar;  // large: not on the stack
  for (const std::size_t count : {std::size_t{1}, std::size_t{3}, std::size_t{7}, std::size_t{130}, ContactBatch::kSize}) {
    CAPTURE(count);
    fill(in, count, 17 + static_cast<unsigned>(count));
    sse2 = in, avx2 = in, scalar = in;
    contact_law_sse2<kDamping, kRotation, kFriction>(law, sse2);
    law_pair_by_pair<kDamping, kRotation, kFriction>(law, in, scalar);
    CHECK(same_outputs(sse2, scalar, count, kRotation && kFriction));
    if (avx2_too) {
      contact_law_avx2<kDamping, kRotation, kFriction>(law, avx2);
      CHECK(same_outputs(sse2, avx2, count, kRotation && kFriction));
    }
  }
  if constexpr (kFriction && kDamping) {  // the full batch holds contacts that slide and that stick
    int sliding = 0;
    for (std::size_t k = 0; k < in.count; ++k) {
      const double d = std::sqrt(in.d2[k]), nx = in.dx[k] / d, ny = in.dy[k] / d;
      const double fn = sse2.fx[k] * nx + sse2.fy[k] * ny, ftx = sse2.fx[k] - fn * nx, fty = sse2.fy[k] - fn * ny;
      sliding += std::hypot(ftx, fty) >= 0.999999 * p.friction * std::fabs(fn) && std::hypot(ftx, fty) > 0;
    }
    CHECK(sliding > 10);
    CHECK(sliding < static_cast<int>(in.count) - 10);
  }
}

}  // namespace

TEST_CASE("the_contact_law_gives_the_same_bits_on_sse2_and_avx2_and_pair_by_pair") {
  const bool avx2 = cpu_has_avx2();
  if (!avx2) MESSAGE("this CPU has no AVX2: the AVX2 pass is skipped; SSE2 is checked against the law pair by pair");
  check_law_passes_agree<true, true, true>("the paper: damping, friction, rotation", avx2);
  check_law_passes_agree<true, false, true>("no rotation", avx2);
  check_law_passes_agree<true, true, false>("no friction", avx2);
  check_law_passes_agree<false, false, false>("springs only", avx2);

  SUBCASE("the check can fail: a different law differs") {
    ContactParams p, q;
    q.friction = p.friction * (1 + 1e-15);
    static ContactBatch a, b;
    fill(a, ContactBatch::kSize, 5);
    b = a;
    contact_law_sse2<true, true, true>(LinearSpringDashpotT<true, true>(p), a);
    contact_law_sse2<true, true, true>(LinearSpringDashpotT<true, true>(q), b);
    CHECK_FALSE(same_outputs(a, b, ContactBatch::kSize, true));
  }
}

TEST_CASE("the_step_uses_avx2_where_the_cpu_has_it") {
  CHECK((step_vectors() == StepVectors::avx2) == cpu_has_avx2());
  const StepVectors before = step_vectors();
  set_step_vectors(StepVectors::sse2);
  CHECK(step_vectors() == StepVectors::sse2);
  if (!cpu_has_avx2()) CHECK_THROWS_AS(set_step_vectors(StepVectors::avx2), std::invalid_argument);
  set_step_vectors(before);
}

TEST_SUITE_END();
