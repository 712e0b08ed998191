#pragma once
// The tangential spring with history (Cundall & Strack, Geotechnique 29, 47, 1979), as LAMMPS'
// pair granular `linear_history` and `mindlin` keep it:
//   1. the stored displacement xi is turned into the current tangent plane, its length kept
//      (Luding, Granular Matter 10, 235, 2008, Eq. 17), since the contact rotates as a whole;
//   2. xi += u_t dt, u_t the relative tangential velocity at the contact;
//   3. F_t = -k_t xi - gamma_t u_t;
//   4. Coulomb: where |F_t| > F_c = mu |F_n|, F_t is scaled back to F_c and the spring is set to
//      what that force requires, xi = -(F_t + gamma_t u_t) / k_t: the grains slide.
// A pure function of the stored xi and the pair state; `advance` false evaluates without moving
// the history (a force evaluation that is not a time step, as at the start of a run).
#include <cmath>

#include "contact/vec2.h"

namespace silo {

struct TangentialSpringResult {
  Vec2 force;         // F_t on grain i
  Vec2 displacement;  // xi after this step
};

// xi kept in the tangent plane of n (step 1): the projection, rescaled to the old length. Below
// a relative tilt of 1e-10 of the Coulomb force the frame is left as it is (LAMMPS' EPSILON).
// Branch-free (selects; no division by zero even where its result is not taken), so that the
// engine's batches vectorise it: the same bits as the branches would give.
inline Vec2 turn_into_tangent_plane(Vec2 xi, Vec2 n, double stiffness, double coulomb) {
  const double along_n = dot(xi, n);
  const bool tilted = std::fabs(along_n) * stiffness > 1e-10 * coulomb;
  const double length = norm(xi);
  const Vec2 projected = xi - along_n * n;
  const double projected_length = norm(projected);
  const bool kept = projected_length > 0;
  const double scale = length / (kept ? projected_length : 1.0);
  const Vec2 turned = select(kept, scale * projected, Vec2{0, 0});
  return select(tilted, turned, xi);
}

inline TangentialSpringResult tangential_spring(Vec2 xi, Vec2 n, Vec2 u_t, double stiffness, double damping, double coulomb,
                                                double dt, bool advance) {
  const Vec2 stepped = turn_into_tangent_plane(xi, n, stiffness, coulomb) + dt * u_t;
  xi = select(advance, stepped, xi);
  const Vec2 f = -stiffness * xi - damping * u_t;
  const double magnitude = norm(f);
  const bool slides = magnitude > coulomb;  // then magnitude > 0
  const bool stretched = dot(xi, xi) > 0;
  const double scale = coulomb / (slides ? magnitude : 1.0);
  const Vec2 capped = select(stretched, scale * f, Vec2{0, 0});
  const Vec2 slid = (-1 / stiffness) * (capped + damping * u_t);
  const bool resets = slides && stretched && advance;
  return {select(slides, capped, f), select(resets, slid, xi)};
}

// Mindlin's no-slip tangential stiffness k_t = 8 G_eff a (Mindlin 1949; LAMMPS' `mindlin`): the
// factor 8 G_eff is the scene's tangential_stiffness, a = sqrt(R_e delta) the contact radius.
inline double mindlin_stiffness(double factor, double contact_radius) { return factor * contact_radius; }

}  // namespace silo
