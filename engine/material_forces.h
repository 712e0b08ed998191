#pragma once
// The force evaluation of the laws beyond the paper's (contact/material_law.h): Hertz, DMT, the
// tangential spring, rolling resistance. Included by soft_sphere_backend_impl.h; runs in place of
// the paper's fast path (compute_forces_impl) wherever a scene names such a law, and only then.
//
// On a team of threads, in two passes, so that the bits do not depend on the thread count:
//   1. each listed contact, on any thread: the law on the pair state and the contact's memory
//      (slot p of the history, engine/contact_history.h), its forces written to slot p;
//   2. the forces added to the grains in list order, on one thread: the same sums for any team.
// The pairs go in batches at each step (engine/material_batch.h: the law vectorised; species with
// each pair's parameters gathered); the walls go pair by pair: the same arithmetic.
// No fused step, no second wave: those serve the paper's law, whose speed is this engine's
// benchmark. What this path costs on the paper silo: docs/PERFORMANCE.md.
#include "engine/soft_sphere_backend.h"

#include <algorithm>
#include <cmath>

#include "engine/material_batch.h"
#include "src/core/parallel_for.h"

namespace silo {

// Pair finders that hand out their pair list (the Verlet list): the history stays aligned with it
// between rebuilds. Others (Box2D) are realigned by key at every evaluation.
template <class P>
concept HandsOutPairs = requires(const P p) { p.pairs(); p.version(); };

template <class P>
void SoftSphereBackend<P>::compute_material_forces(bool advance) {
  const std::size_t n = s_.size();
  const double *x = s_.x.data(), *y = s_.y.data(), *vx = s_.vx.data(), *vy = s_.vy.data(), *w = s_.omega.data();
  const double *r = s_.radius.data(), *m = s_.mass.data();
  const std::uint32_t* ids = s_.id.data();
  const bool rotation = cfg_.effects.rotation;

  if constexpr (KeepsPairs<P>) cells_.build(x, y, n, cell_size_, x_min_, x_max_, known_moved_);
  else cells_.build(x, y, n, cell_size_, x_min_, x_max_);
  known_moved_ = -1;
  lap(times_.neighbour_search);

  // The candidate pairs and the grains near each wall, and the history aligned with them.
  const std::pair<std::uint32_t, std::uint32_t>* pairs = nullptr;
  std::size_t np = 0;
  long version = -1;  // no list kept: a new one at every evaluation
  if constexpr (HandsOutPairs<P>) {
    pairs = cells_.pairs().data(), np = cells_.pairs().size(), version = cells_.version();
  } else {
    material_pairs_.clear();
    cells_.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) { material_pairs_.emplace_back(i, j); });
    pairs = material_pairs_.data(), np = material_pairs_.size();
  }
  const bool walls_found = version < 0 || wall_rebuild_ != version;
  if (walls_found) find_wall_candidates();
  const std::size_t nw = wall_grain_.size();
  if (version < 0 || pair_history_.version() != version || pair_history_.size() != np) {
    history_keys_.resize(np);
    for (std::size_t p = 0; p < np; ++p) history_keys_[p] = ContactHistory::pair_key(ids[pairs[p].first], ids[pairs[p].second]);
    pair_history_.realign(history_keys_, version);
  }
  if (walls_found || wall_history_.version() != version || wall_history_.size() != nw) {
    history_keys_.resize(nw);
    for (std::size_t c = 0; c < nw; ++c) history_keys_[c] = ContactHistory::wall_key(ids[wall_grain_[c]], wall_index_[c]);
    wall_history_.realign(history_keys_, version);
  }

  ContactMemory* pair_memory = pair_history_.slots();
  ContactMemory* wall_memory = wall_history_.slots();
  const std::size_t species = species_count_;  // 0: one material
  const std::uint8_t* kind = species_of_id_.data();
  // The sub-models are the same for every species (they differ in parameters): the loops below
  // are compiled for the composition, which these laws name.
  const MaterialLaw& pair_shape = species == 0 ? grain_law_ : species_laws_.front();
  const MaterialLaw& wall_shape = species == 0 ? wall_law_ : species_wall_laws_.front();
  // Listed pair p's contact into o (o.overlap 0: none).
  auto pair_contact = [&]<NormalModel N, TangentialModel T, RollingModel R>(std::size_t p, ContactOut& o) {
    const auto [i, j] = pairs[p];
    const PairGap g = pair_gap(x, y, i, j, r[i] + r[j]);
    if (g.d2 >= g.reach * g.reach || g.d2 == 0) {
      o.overlap = 0, pair_memory[p] = ContactMemory{};
      return;
    }
    const double dist = std::sqrt(g.d2);
    const Vec2 nrm{g.dx / dist, g.dy / dist};
    Vec2 u{vx[i] - vx[j], vy[i] - vy[j]};
    if (rotation) u = u + perp(r[i] * w[i] + r[j] * w[j], nrm);
    const PairState st{g.reach - dist, nrm, u, rotation ? w[i] - w[j] : 0.0, m[i] * m[j] / (m[i] + m[j]), r[i] * r[j] / (r[i] + r[j])};
    // The memory is kept as seen from the grain of smaller id: from j, the slip turns round.
    const bool flip = ids[i] > ids[j];
    ContactMemory mem = pair_memory[p];
    if (flip) mem.slip = -mem.slip;
    const MaterialLaw& law = species == 0 ? grain_law_ : species_laws_[kind[ids[i]] * species + kind[ids[j]]];
    const MaterialForce f = law.evaluate_as<N, T, R>(st, mem, advance);
    o = ContactOut::of(f, nrm, st.overlap, law.energy_as<N, T, R>(st.overlap, st.effective_radius, mem));
    if (flip) mem.slip = -mem.slip;
    pair_memory[p] = mem;
  };
  // Wall candidate c's contact into o.
  auto wall_contact = [&]<NormalModel N, TangentialModel T, RollingModel R>(std::size_t c, ContactOut& o) {
    const std::uint32_t i = wall_grain_[c];
    const WallSegment& wall = walls_[wall_index_[c]];
    const WallGap g = wall_gap(wall, Vec2{x[i], y[i]});
    const double reach = r[i] + wall.radius;
    if (g.d2 >= reach * reach || g.d2 == 0) {
      o.overlap = 0, wall_memory[c] = ContactMemory{};
      return;
    }
    const double dist = std::sqrt(g.d2);
    const Vec2 nrm = (1 / dist) * g.d;
    Vec2 u{vx[i], vy[i]};
    if (rotation) u = u + perp(r[i] * w[i], nrm);
    const double radius = wall.radius > 0 ? r[i] * wall.radius / (r[i] + wall.radius) : r[i];
    const PairState st{reach - dist, nrm, u, rotation ? w[i] : 0.0, m[i], radius};
    const MaterialLaw& law = species == 0 ? wall_law_ : species_wall_laws_[kind[ids[i]]];
    const MaterialForce f = law.evaluate_as<N, T, R>(st, wall_memory[c], advance);
    o = ContactOut::of(f, nrm, st.overlap, law.energy_as<N, T, R>(st.overlap, radius, wall_memory[c]));
  };
  // pair_contact (wall_contact) on the listed pairs [p0, p1) (wall candidates), each into
  // slot(p), then handed to then(p, slot(p)).
  auto each_pair = [&](std::size_t p0, std::size_t p1, auto&& slot, auto&& then) {
    pair_shape.dispatch<void>([&]<NormalModel N, TangentialModel T, RollingModel R>() {
      for (std::size_t p = p0; p < p1; ++p) pair_contact.template operator()<N, T, R>(p, slot(p)), then(p, slot(p));
    });
  };
  auto each_wall = [&](std::size_t c0, std::size_t c1, auto&& slot, auto&& then) {
    wall_shape.dispatch<void>([&]<NormalModel N, TangentialModel T, RollingModel R>() {
      for (std::size_t c = c0; c < c1; ++c) wall_contact.template operator()<N, T, R>(c, slot(c)), then(c, slot(c));
    });
  };
  const auto nothing = [](std::size_t, const ContactOut&) {};

  // The listed pairs [p0, p1) of one material, a batch at a time: found, gathered, the law over
  // the batch, the memory handed back (a listed pair that does not touch forgets its own), and
  // then emit(q0, q1, batch) for the batch of listed pairs [q0, q1).
  const bool batched = advance && rotation;
  const StepVectors vectors = step_vectors();
  auto pair_batches = [&](std::size_t p0, std::size_t p1, auto&& emit) {
    pair_shape.dispatch<void>([&]<NormalModel N, TangentialModel T, RollingModel R>() {
      MaterialBatch b;
      for (std::size_t q0 = p0; q0 < p1; q0 += MaterialBatch::kSize) {
        const std::size_t q1 = std::min(p1, q0 + MaterialBatch::kSize);
        std::size_t k = 0;
        for (std::size_t p = q0; p < q1; ++p) {  // every pair is written, only a touching one is kept
          const auto [i, j] = pairs[p];
          const PairGap g = pair_gap(x, y, i, j, r[i] + r[j]);
          b.pair[k] = static_cast<std::uint32_t>(p), b.dx[k] = g.dx, b.dy[k] = g.dy, b.d2[k] = g.d2, b.reach[k] = g.reach;
          k += (g.d2 < g.reach * g.reach) & (g.d2 != 0);
        }
        b.count = k;
        for (k = 0; k < b.count; ++k) {
          const auto [i, j] = pairs[b.pair[k]];
          b.ux[k] = vx[i] - vx[j], b.uy[k] = vy[i] - vy[j];
          b.rw[k] = r[i] * w[i] + r[j] * w[j], b.roll_rate[k] = w[i] - w[j];
          b.mass[k] = m[i] * m[j] / (m[i] + m[j]), b.radius[k] = r[i] * r[j] / (r[i] + r[j]);
          const ContactMemory& mem = pair_memory[b.pair[k]];
          const bool flip = ids[i] > ids[j];  // as pair_contact: the memory as seen from i
          b.slip_x[k] = flip ? -mem.slip.x : mem.slip.x, b.slip_y[k] = flip ? -mem.slip.y : mem.slip.y;
          b.roll_x[k] = mem.roll.x, b.roll_y[k] = mem.roll.y;
          if (species == 0) continue;
          const MaterialLaw& law = species_laws_[kind[ids[i]] * species + kind[ids[j]]];
          const ContactParams& q = law.params();
          b.stiffness[k] = q.stiffness, b.friction[k] = q.friction, b.tangential_damping_ratio[k] = q.tangential_damping_ratio;
          b.surface_energy[k] = q.surface_energy, b.tangential_stiffness[k] = q.tangential_stiffness;
          b.rolling_stiffness[k] = q.rolling_stiffness, b.rolling_damping[k] = q.rolling_damping;
          b.rolling_friction[k] = q.rolling_friction, b.alpha[k] = law.damping_factor();
        }
        std::fill(pair_memory + q0, pair_memory + q1, ContactMemory{});
        if (species == 0) evaluate_material_contacts<N, T, R, false>(grain_law_, b, vectors);
        else evaluate_material_contacts<N, T, R, true>(pair_shape, b, vectors);
        for (k = 0; k < b.count; ++k) {
          const auto [i, j] = pairs[b.pair[k]];
          const bool flip = ids[i] > ids[j];
          pair_memory[b.pair[k]] = {{flip ? -b.slip_x[k] : b.slip_x[k], flip ? -b.slip_y[k] : b.slip_y[k]}, {b.roll_x[k], b.roll_y[k]}};
        }
        emit(q0, q1, b);
      }
    });
  };
  auto out_of = [](const MaterialBatch& b, std::size_t k) {
    return ContactOut{b.fx[k], b.fy[k], b.arm[k], b.roll[k], b.overlap[k], b.normal[k], b.tangential[k], b.nx[k], b.ny[k], b.energy[k]};
  };

  // On one thread each contact is added as soon as it is found, in list order: the same numbers
  // added in the same order as the two passes of a team, without the slots' memory traffic.
  const bool team = worth_threads(threads_, np) || worth_threads(threads_, nw);
  if (team) {  // pass 1: every listed contact's forces, in its own slot
    contact_out_.resize(np + nw);
    ContactOut* slots = contact_out_.data();
    parallel_for(threads_, np, [&](std::size_t p0, std::size_t p1) {
      if (!batched) return each_pair(p0, p1, [&](std::size_t p) -> ContactOut& { return slots[p]; }, nothing);
      pair_batches(p0, p1, [&](std::size_t q0, std::size_t q1, const MaterialBatch& b) {
        for (std::size_t p = q0; p < q1; ++p) slots[p].overlap = 0;
        for (std::size_t k = 0; k < b.count; ++k) slots[b.pair[k]] = out_of(b, k);
      });
    });
    parallel_for(threads_, nw, [&](std::size_t c0, std::size_t c1) {
      each_wall(c0, c1, [&](std::size_t c) -> ContactOut& { return slots[np + c]; }, nothing);
    });
    lap(times_.pair_forces);
  }

  // Pass 2: the sums, in list order.
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fy_.begin(), fy_.end(), 0.0);
  std::fill(torque_.begin(), torque_.end(), 0.0);
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();
  if (record_) contacts_.clear();
  OverlapRecord deepest = deepest_;
  double energy = 0;
  long pair_contacts = 0, wall_contacts = 0;
  auto add_pair = [&](std::size_t p, const ContactOut& o) {
    if (o.overlap == 0) return;
    const auto [i, j] = pairs[p];
    ++pair_contacts, energy += o.energy;
    if (o.overlap >= deepest.overlap) deepest = deeper(deepest, {o.overlap, ids[i], static_cast<long>(ids[j])});
    fx[i] += o.fx, fy[i] += o.fy, fx[j] -= o.fx, fy[j] -= o.fy;
    if (rotation) tq[i] += r[i] * o.arm + o.roll, tq[j] += r[j] * o.arm - o.roll;
    if (record_) contacts_.push_back({ids[i], static_cast<long>(ids[j]), -1, o.overlap, o.normal, o.tangential, o.nx, o.ny});
  };
  auto add_wall = [&](std::size_t c, const ContactOut& o) {
    if (o.overlap == 0) return;
    const std::uint32_t i = wall_grain_[c];
    ++wall_contacts, energy += o.energy;
    if (o.overlap >= deepest.overlap) deepest = deeper(deepest, {o.overlap, ids[i], -1});
    fx[i] += o.fx, fy[i] += o.fy;
    if (rotation) tq[i] += r[i] * o.arm + o.roll;
    if (record_) contacts_.push_back({ids[i], -1, static_cast<long>(wall_index_[c]), o.overlap, o.normal, o.tangential, o.nx, o.ny});
  };
  ContactOut one;
  const auto into_one = [&](std::size_t) -> ContactOut& { return one; };
  if (team) {
    for (std::size_t p = 0; p < np; ++p) add_pair(p, contact_out_[p]);
  } else if (batched) {
    pair_batches(0, np, [&](std::size_t, std::size_t, const MaterialBatch& b) {
      for (std::size_t k = 0; k < b.count; ++k) add_pair(b.pair[k], out_of(b, k));
    });
  } else {
    each_pair(0, np, into_one, add_pair);
  }
  if (!team) lap(times_.pair_forces);
  if (team) {
    for (std::size_t c = 0; c < nw; ++c) add_wall(c, contact_out_[np + c]);
  } else {
    each_wall(0, nw, into_one, add_wall);
  }
  deepest_ = deepest;
  elastic_energy_ = energy;
  pair_contacts_ = pair_contacts, wall_contacts_ = wall_contacts;
  lap(times_.wall_forces);
}

// The walls changed (set_walls): a wall contact keeps its memory where its segment is still
// there, found by its geometry (an outlet opening replaces the base's segments).
template <class P>
void SoftSphereBackend<P>::rename_wall_history(const std::vector<WallSegment>& before) {
  std::vector<long> to(before.size(), -1);
  for (std::size_t k = 0; k < before.size(); ++k)
    for (std::size_t q = 0; q < walls_.size(); ++q)
      if (before[k].a.x == walls_[q].a.x && before[k].a.y == walls_[q].a.y && before[k].b.x == walls_[q].b.x &&
          before[k].b.y == walls_[q].b.y && before[k].radius == walls_[q].radius) {
        to[k] = static_cast<long>(q);
        break;
      }
  wall_history_.rename_walls(to);
}

}  // namespace silo
