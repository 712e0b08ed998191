#pragma once
// The per-contact maths of one force evaluation, apart from how the contacts are scheduled
// (soft_sphere_backend_impl.h: one thread or several, one wave or two):
//  - the geometry of a contact, shared by the pair path, the batch path and the wall path:
//    PairGap (r_j - r_i and the reach R_i + R_j), WallGap (the closest point of a segment);
//  - PairKernel: the law (contact/) on one pair, or on a batch of listed pairs, branch-free;
//  - ForceSums: a batch's forces added to both grains, in list order;
//  - WallKernel: the law on one grain and one wall segment (a wall has infinite mass).
// Each is a small struct of pointers and constants, copied into the loop that calls it, so that
// the compiler knows no store to a force changes them.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "contact/linear_spring_dashpot.h"
#include "contact/vec2.h"
#include "engine/contact_batch.h"
#include "engine/step_vectors.h"
#include "src/core/backend.h"

namespace silo {

// Two discs i and j: r_j - r_i, its square and the reach R_i + R_j. They touch when
// 0 < d2 < reach^2 (two grains at one point have no normal and do not interact).
struct PairGap {
  double dx, dy, d2, reach;
};
inline PairGap pair_gap(const double* x, const double* y, std::uint32_t i, std::uint32_t j, double reach) {
  const double dx = x[j] - x[i], dy = y[j] - y[i];
  return {dx, dy, dx * dx + dy * dy, reach};
}

// A disc at p and a wall segment: from p to the segment's closest point (an end point is a real
// corner, not a phantom continuation), and its square.
struct WallGap {
  Vec2 d;
  double d2;
};
inline WallGap wall_gap(const WallSegment& wall, Vec2 p) {
  const Vec2 ab = wall.b - wall.a;
  const double len2 = dot(ab, ab);
  const double inv_len2 = len2 > 0 ? 1 / len2 : 0;
  const double t = std::clamp(dot(p - wall.a, ab) * inv_len2, 0.0, 1.0);
  const Vec2 d = (wall.a + t * ab) - p;
  return {d, dot(d, d)};
}

// One touching pair's contact: n from i to j, the force on i and its torque arm.
struct Hit {
  double overlap;
  Vec2 nrm, total;  // total: normal + tangential force on i
  ContactForce f;
  double torque;    // n x F_t: the torque on each grain is its radius times this
};

template <bool kDamping, bool kFriction, bool kRotation, bool kPoly>
struct PairKernel {
  const double *x, *y, *vx, *vy, *w, *r, *m;
  double uniform_reach;  // R_i + R_j of equal grains
  LinearSpringDashpotT<kDamping, kFriction> law;
  double pair_gamma;     // gamma_n of equal grains (Eq. 4)
  StepVectors vectors;

  double reach(std::uint32_t i, std::uint32_t j) const { return kPoly ? r[i] + r[j] : uniform_reach; }
  double gamma(std::uint32_t i, std::uint32_t j) const { return law.damping(m[i] * m[j] / (m[i] + m[j])); }

  // One pair (Eqs. 1-4): false when i and j do not touch. listed_gamma: gamma_n of this pair where
  // it was found beforehand (a listed pair of unequal grains); < 0: compute it here.
  bool touch(std::uint32_t i, std::uint32_t j, double listed_gamma, Hit& h) const {
    const PairGap g = pair_gap(x, y, i, j, reach(i, j));
    if (g.d2 >= g.reach * g.reach || g.d2 == 0) return false;
    const double dist = std::sqrt(g.d2);
    h.nrm = Vec2{g.dx / dist, g.dy / dist};
    Vec2 u{0, 0};  // relative velocity at the contact, only where a dashpot needs it
    if constexpr (kDamping) {
      u = Vec2{vx[i] - vx[j], vy[i] - vy[j]};
      if constexpr (kRotation) u = u + perp(r[i] * w[i] + r[j] * w[j], h.nrm);
    }
    h.overlap = g.reach - dist;
    const double gm = !kPoly ? pair_gamma : listed_gamma >= 0 ? listed_gamma : gamma(i, j);
    h.f = law.evaluate_with_damping(h.overlap, h.nrm, u, gm);
    h.total = h.f.normal + h.f.tangential;
    // Torque about each centre from the tangential force at the contact point (arm R n).
    if constexpr (kRotation && kFriction) h.torque = cross(h.nrm, h.f.tangential);
    return true;
  }

  // The contacts among the listed pairs [p0, p1) (at most ContactBatch::kSize) and their forces,
  // in list order: touch()'s arithmetic in branch-free passes (contact_batch.h). listed: gamma_n
  // per listed pair, or null (compute it).
  void evaluate_batch(const std::pair<std::uint32_t, std::uint32_t>* pair, const double* listed, std::size_t p0,
                      std::size_t p1, ContactBatch& b) const {
    std::size_t k = 0;
    for (std::size_t p = p0; p < p1; ++p) {  // every pair is written, only a touching one is kept
      const auto [i, j] = pair[p];
      const PairGap g = pair_gap(x, y, i, j, reach(i, j));
      b.pair[k] = static_cast<std::uint32_t>(p), b.dx[k] = g.dx, b.dy[k] = g.dy, b.d2[k] = g.d2, b.reach[k] = g.reach;
      k += (g.d2 < g.reach * g.reach) & (g.d2 != 0);
    }
    b.count = k;
    for (k = 0; k < b.count; ++k) {
      const auto [i, j] = pair[b.pair[k]];
      if constexpr (kDamping) {
        b.ux[k] = vx[i] - vx[j], b.uy[k] = vy[i] - vy[j];
        if constexpr (kRotation) b.rw[k] = r[i] * w[i] + r[j] * w[j];
      }
      b.gamma[k] = !kPoly ? pair_gamma : listed ? listed[b.pair[k]] : gamma(i, j);
    }
    evaluate_contacts<kDamping, kRotation, kFriction>(law, b, vectors);  // the law, vectorised
  }
};

// A batch's contacts added to both grains' forces, in list order, with the energy's sum of
// delta^2 and the deepest overlap: the serial loop, and a thread for a batch whose grains it owns
// all of, add the same numbers in the same order.
template <bool kRotation, bool kFriction>
struct ForceSums {
  double *fx, *fy, *tq;
  const double* r;
  const std::uint32_t* ids;

  void add_batch(const std::pair<std::uint32_t, std::uint32_t>* pair, const ContactBatch& b, OverlapRecord& deepest,
                 double& overlap2) const {
    for (std::size_t k = 0; k < b.count; ++k) {
      const auto [i, j] = pair[b.pair[k]];
      const double overlap = b.overlap[k], tx = b.fx[k], ty = b.fy[k];
      if (overlap >= deepest.overlap) deepest = deeper(deepest, {overlap, ids[i], static_cast<long>(ids[j])});
      overlap2 += overlap * overlap;
      fx[i] += tx, fy[i] += ty;
      fx[j] -= tx, fy[j] -= ty;
      if constexpr (kRotation && kFriction) tq[i] += r[i] * b.torque[k], tq[j] += r[j] * b.torque[k];
    }
  }
};

template <bool kDamping, bool kFriction, bool kRotation, bool kPoly, bool kRecord>
struct WallKernel {
  const WallSegment* walls;
  const double *x, *y, *vx, *vy, *w, *r, *m;
  const std::uint32_t* ids;
  double *fx, *fy, *tq;
  LinearSpringDashpotT<kDamping, kFriction> law;
  double wall_gamma;                     // gamma_n of equal grains against a wall (Eq. 4, m_e = m_i)
  std::vector<ContactRecord>* record;   // kRecord: the contacts, for trajectories

  // Grain i against segment k, its force added to i. Returns delta^2 (0 where it does not touch),
  // for the elastic energy. listed_gamma: gamma_n for the grain where it was found beforehand (a
  // listed wall candidate); < 0: compute it.
  double contact(std::uint32_t i, std::size_t k, double listed_gamma, long& contacts, OverlapRecord& deepest) const {
    const WallGap g = wall_gap(walls[k], Vec2{x[i], y[i]});
    const double reach = r[i] + walls[k].radius;
    if (g.d2 >= reach * reach || g.d2 == 0) return 0.0;
    const double dist = std::sqrt(g.d2);
    const Vec2 nrm = (1 / dist) * g.d;
    Vec2 u{0, 0};
    if constexpr (kDamping) {
      u = Vec2{vx[i], vy[i]};
      if constexpr (kRotation) u = u + perp(r[i] * w[i], nrm);
    }
    const double overlap = reach - dist;
    ++contacts;
    // Only a contact at least as deep can be the deepest: the id, an array no other part of the
    // step reads, is loaded only then.
    if (overlap >= deepest.overlap) deepest = deeper(deepest, {overlap, ids[i], -1});
    const double gamma = !kPoly ? wall_gamma : listed_gamma >= 0 ? listed_gamma : law.damping(m[i]);
    const ContactForce f = law.evaluate_with_damping(overlap, nrm, u, gamma);
    if constexpr (kRecord)
      record->push_back({ids[i], -1, static_cast<long>(k), overlap, -dot(f.normal, nrm), dot(f.tangential, perp(1, nrm)),
                         nrm.x, nrm.y});
    fx[i] += f.normal.x + f.tangential.x;
    fy[i] += f.normal.y + f.tangential.y;
    if constexpr (kRotation && kFriction) tq[i] += r[i] * cross(nrm, f.tangential);
    return overlap * overlap;
  }
};

}  // namespace silo
