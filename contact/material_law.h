#pragma once
// A contact law composed of sub-models, one per term, as LAMMPS' pair granular composes them:
// normal (linear | hertz | dmt), its damping (contact/restitution_damping.h), tangential
// (dashpot | spring | mindlin), rolling (none | sds). The paper's law is one composition; the
// engine runs it on its own fast path (contact/linear_spring_dashpot.h), and runs this one
// wherever a scene names another sub-model.
//
// The state a contact carries from step to step (the tangential and the rolling springs'
// stretch) is ContactMemory, kept by the engine per contact for as long as the contact lasts.
// Sign conventions as in the paper's law: n from i to j, u the velocity of i relative to j at the
// contact point, forces on i; the stretch is stored as seen from i.
#include <algorithm>
#include <cmath>

#include "contact/contact_params.h"
#include "contact/hertz.h"
#include "contact/linear_spring_dashpot.h"
#include "contact/restitution_damping.h"
#include "contact/rolling_resistance.h"
#include "contact/tangential_spring.h"
#include "contact/vec2.h"

namespace silo {

struct ContactMemory {
  Vec2 slip;  // xi: the tangential spring's stretch
  Vec2 roll;  // psi: the rolling spring's stretch
};

// One contact as the law sees it.
struct PairState {
  double overlap;           // delta > 0
  Vec2 n;                   // unit, from i to j
  Vec2 u;                   // u_i - u_j + (R_i w_i + R_j w_j) z x n
  double roll_rate;         // w_i - w_j (a wall does not spin)
  double effective_mass;    // m_i m_j / (m_i + m_j), or m_i against a wall
  double effective_radius;  // R_i R_j / (R_i + R_j), or R_i against a flat wall
};

struct MaterialForce {
  Vec2 force;             // F_n + F_t on i
  double normal;          // F_n along -n (positive: repulsive), with its dashpot
  Vec2 tangential;        // F_t on i: the torque on each grain is its radius times n x F_t
  double rolling_torque;  // on i (on j: minus this)
};

class MaterialLaw {
 public:
  MaterialLaw() = default;
  MaterialLaw(const ContactParams& p, double dt)
      : p_(p),
        dt_(dt),
        alpha_(p.restitution >= 1 ? 0
               : p.normal == NormalModel::linear ? linear_damping_factor(p.restitution)
                                                 : hertz_damping_factor(p.restitution)) {}

  const ContactParams& params() const { return p_; }
  double damping_factor() const { return alpha_; }
  double time_step() const { return dt_; }

  // The forces of one contact; `memory` is advanced by one step where `advance` is set.
  MaterialForce evaluate(const PairState& s, ContactMemory& memory, bool advance) const {
    return dispatch<MaterialForce>([&]<NormalModel N, TangentialModel T, RollingModel R>() { return evaluate_as<N, T, R>(s, memory, advance); });
  }
  // The elastic energy stored in one contact: the normal spring's (and DMT's pull work), the
  // tangential and the rolling springs'.
  double energy(double overlap, double effective_radius, const ContactMemory& m) const {
    return dispatch<double>([&]<NormalModel N, TangentialModel T, RollingModel R>() { return energy_as<N, T, R>(overlap, effective_radius, m); });
  }

  // The same with the composition known at compile time (params() must be it): branch-free, so
  // that the engine's batches vectorise it (engine/material_batch.h), with the same bits.
  template <NormalModel N, TangentialModel T, RollingModel R>
  [[gnu::always_inline]] MaterialForce evaluate_as(const PairState& s, ContactMemory& memory, bool advance) const {
    return force_of<N, T, R>(p_, alpha_, dt_, s, memory, advance);
  }
  template <NormalModel N, TangentialModel T, RollingModel R>
  [[gnu::always_inline]] double energy_as(double overlap, double effective_radius, const ContactMemory& m) const {
    return energy_of<N, T, R>(p_, overlap, effective_radius, m);
  }

  // The law as a function of its numbers: p has ContactParams' parameters (the engine's batches
  // hand each contact its own, where species differ), alpha is damping_factor(), dt the step.
  template <NormalModel N, TangentialModel T, RollingModel R, class P>
  [[gnu::always_inline]] static MaterialForce force_of(const P& p, double alpha, double dt, const PairState& s,
                                                       ContactMemory& memory, bool advance) {
    // Normal: elastic part and the stiffness the dashpot scales with.
    double elastic, k, a = 0;
    if constexpr (N == NormalModel::linear) {
      elastic = p.stiffness * s.overlap, k = p.stiffness;
    } else {
      const HertzForce h = hertz_force(p.stiffness, s.effective_radius, s.overlap);
      elastic = h.elastic, k = h.stiffness, a = h.radius;
      if constexpr (N == NormalModel::dmt) elastic -= dmt_pull_off(p.surface_energy, s.effective_radius);
    }
    const double gamma_n = alpha * std::sqrt(s.effective_mass * k);
    const double u_n = dot(s.u, s.n);
    const double fn = elastic + gamma_n * u_n;  // repulsive positive: u_n > 0 approaches
    // The load the Coulomb limits scale with: |F_n| with its dashpot; for DMT the elastic force
    // measured from the pull-off point, |F_el + 2 F_pull| (F_el holding -F_pull), as LAMMPS has it.
    double normal_load;
    if constexpr (N == NormalModel::dmt) normal_load = std::fabs(elastic + 2 * dmt_pull_off(p.surface_energy, s.effective_radius));
    else normal_load = std::fabs(fn);
    const Vec2 u_t = s.u - u_n * s.n;
    const double gamma_t = p.tangential_damping_ratio * gamma_n;
    const double coulomb = p.friction * normal_load;
    Vec2 ft;
    if constexpr (T == TangentialModel::dashpot) {
      const double ut = norm(u_t);  // Eq. (3)
      const double scale = -std::min(coulomb, gamma_t * ut) / (ut > 0 ? ut : 1.0);
      ft = select(ut > 0, scale * u_t, Vec2{0, 0});
    } else {
      double kt;
      if constexpr (T == TangentialModel::mindlin) kt = mindlin_stiffness(p.tangential_stiffness, a);
      else kt = p.tangential_stiffness;
      const TangentialSpringResult t = tangential_spring(memory.slip, s.n, u_t, kt, gamma_t, coulomb, dt, advance);
      ft = t.force, memory.slip = t.displacement;
    }
    double rolling_torque = 0;
    if constexpr (R == RollingModel::sds) {
      const RollingResult r = rolling_resistance(memory.roll, s.n, s.roll_rate, s.effective_radius, p.rolling_stiffness,
                                                 p.rolling_damping, p.rolling_friction * normal_load, dt, advance);
      rolling_torque = r.torque, memory.roll = r.displacement;
    }
    return {-fn * s.n + ft, fn, ft, rolling_torque};
  }

  template <NormalModel N, TangentialModel T, RollingModel R, class P>
  [[gnu::always_inline]] static double energy_of(const P& p, double overlap, double effective_radius, const ContactMemory& m) {
    double e;
    if constexpr (N == NormalModel::linear) e = 0.5 * p.stiffness * overlap * overlap;
    else e = hertz_energy(p.stiffness, effective_radius, overlap);
    if constexpr (N == NormalModel::dmt) e -= dmt_pull_off(p.surface_energy, effective_radius) * overlap;
    if constexpr (T == TangentialModel::spring) e += 0.5 * p.tangential_stiffness * dot(m.slip, m.slip);
    if constexpr (R == RollingModel::sds) e += 0.5 * p.rolling_stiffness * dot(m.roll, m.roll);
    return e;
  }

  // f.template operator()<N, T, R>() for this law's composition: one instantiation of each.
  template <class Result, class F>
  Result dispatch(F&& f) const {
    switch (p_.normal) {
      case NormalModel::linear: return with_normal<Result, NormalModel::linear>(f);
      case NormalModel::hertz: return with_normal<Result, NormalModel::hertz>(f);
      default: return with_normal<Result, NormalModel::dmt>(f);
    }
  }

 private:
  template <class Result, NormalModel N, class F>
  Result with_normal(F& f) const {
    switch (p_.tangential) {
      case TangentialModel::dashpot: return with_tangential<Result, N, TangentialModel::dashpot>(f);
      case TangentialModel::spring: return with_tangential<Result, N, TangentialModel::spring>(f);
      default: return with_tangential<Result, N, TangentialModel::mindlin>(f);
    }
  }
  template <class Result, NormalModel N, TangentialModel T, class F>
  Result with_tangential(F& f) const {
    if (p_.rolling == RollingModel::sds) return f.template operator()<N, T, RollingModel::sds>();
    return f.template operator()<N, T, RollingModel::none>();
  }

  ContactParams p_;
  double dt_ = 0;
  double alpha_ = 0;
};

}  // namespace silo
