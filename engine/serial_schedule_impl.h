#pragma once
// The force evaluation on one thread: the listed pairs in batches or one by one, in waves, and the
// runs of grains completed behind them (find_runs, which the threads use too).
// Part of engine/soft_sphere_backend_impl.h, which includes it after its own includes.
#include "engine/soft_sphere_backend.h"

namespace silo {

// One thread: the listed pairs by batches (serial_waves), or pair by pair (recording the
// contacts, or a pair finder without a list), then the walls.
template <class P>
template <class S>
void SoftSphereBackend<P>::serial_schedule(S& st) {
  constexpr bool kRotation = S::kRotation, kFriction = S::kFriction;
  const std::size_t n = st.n;
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();
  const double* r = s_.radius.data();
  if (!S::kKick || !forces_zeroed_) {  // a fused step leaves them zero (complete_grains)
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    if constexpr (kRotation) std::fill(torque_.begin(), torque_.end(), 0.0);
  }
  OverlapRecord deepest = deepest_;
  if constexpr (ListsPairs<P> && !S::kRecord) {
    serial_waves(st, deepest);
  } else {
    double block = 0;
    std::size_t in_block = 0;
    long pair_contacts = 0;
    // A local copy of the kernel: read through a reference, its constants are reloaded after
    // every store to a force (they are doubles too).
    const auto pk = st.pairs;
    auto one_pair = [&](std::uint32_t i, std::uint32_t j, double gamma_ij) {
      Hit h;
      if (pk.touch(i, j, gamma_ij, h)) {
        ++pair_contacts;
        // A contact can only be the deepest when at least as deep: this saves loading two ids.
        if (h.overlap >= deepest.overlap) deepest = deeper(deepest, {h.overlap, s_.id[i], static_cast<long>(s_.id[j])});
        block += h.overlap * h.overlap;
        if constexpr (S::kRecord)
          contacts_.push_back({s_.id[i], static_cast<long>(s_.id[j]), -1, h.overlap, -dot(h.f.normal, h.nrm),
                               dot(h.f.tangential, perp(1, h.nrm)), h.nrm.x, h.nrm.y});
        fx[i] += h.total.x, fy[i] += h.total.y;
        fx[j] -= h.total.x, fy[j] -= h.total.y;
        if constexpr (kRotation && kFriction) tq[i] += r[i] * h.torque, tq[j] += r[j] * h.torque;
      }
      if (++in_block == kPairBlock) st.pair_overlap2 += block, block = 0, in_block = 0;
    };
    if constexpr (ListsPairs<P>) {
      const auto* pair = cells_.pairs().data();
      const double* gamma = listed_gamma_.data();
      for (std::size_t p = 0, np = cells_.pairs().size(); p < np; ++p) one_pair(pair[p].first, pair[p].second, gamma[p]);
      st.pair_overlap2 += block;
      st.pair_contacts += pair_contacts;
      lap(times_.pair_forces);
      complete_grains(st, 0, n, 0, st.wall_contacts, deepest);
    } else {
      cells_.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) { one_pair(i, j, -1); });
      st.pair_overlap2 += block;
      st.pair_contacts += pair_contacts;
      lap(times_.pair_forces);
      // Grain-wall contacts without a list (Box2D): the grains near each wall. Each grain gets at
      // most one force per wall, added in wall order; delta^2 goes to its block of kGrainBlock grains.
      const auto wk = st.walls;
      for (std::size_t k = 0; k < walls_.size(); ++k)
        for_each_grain_near_wall(k, [&](std::uint32_t i) {
          if (i < n) wall_blocks_[i / kGrainBlock] += wk.contact(i, k, -1, st.wall_contacts, deepest);
        });
    }
  }
  deepest_ = deepest;
}

// Whether this sweep takes two steps (serial_waves), and what the second wave waits for: pair
// block b may go once the first wave has completed every grain the block names (block_need_; and
// block_late_ for a late grain, one reinserted since the last reordering, which completes once
// its last pair is done). Only where the first step is sure to end needing neither a new list nor
// a grain moved by the scene (first_step_needs_nothing): a step between the two would change the
// second's list or grains.
template <class P>
template <class S>
bool SoftSphereBackend<P>::plan_second_wave(const S& st) {
  const auto* pair = cells_.pairs().data();
  const std::size_t np = cells_.pairs().size();
  const std::size_t nb = (np + kPairBlock - 1) / kPairBlock;
  if (need_rebuild_ != cells_.version() || block_need_.size() != nb) {
    block_need_.assign(nb, 0);
    for (std::size_t p = 0; p < np; ++p) {
      std::uint32_t& need = block_need_[p / kPairBlock];
      need = std::max(need, std::max(pair[p].first, pair[p].second) + 1);
    }
    // The late grains' blocks, those from the grain's first pair to its last, wait for the
    // grain's own completion in the first wave (when its last pair is done), not for the
    // completed grains to reach its place in the grain order.
    block_late_.assign(nb, 0);
    const std::uint32_t* first = cells_.first_pair().data();
    for (const auto& [wait, g] : serial_late_order_)
      for (std::size_t b = first[g] / kPairBlock; b <= (wait - 1) / kPairBlock; ++b) block_late_[b] = std::max(block_late_[b], wait);
    auto is_late = [&](std::uint32_t i) { return std::binary_search(serial_late_.begin(), serial_late_.end(), i); };
    for (std::size_t b = 0; b < nb; ++b) {
      if (block_late_[b] == 0) continue;
      std::uint32_t need = 0;
      for (std::size_t p = b * kPairBlock, e = std::min(np, p + kPairBlock); p < e; ++p) {
        if (!is_late(pair[p].first)) need = std::max(need, pair[p].first + 1);
        if (!is_late(pair[p].second)) need = std::max(need, pair[p].second + 1);
      }
      block_need_[b] = need;
    }
    need_rebuild_ = cells_.version();
    // A pair across a strip's edge (a pair finder's strips) names a grain a strip ahead: the
    // second wave would wait a strip behind the first, out of the caches, and the sweep takes one step.
    second_wave_pays_ = true;
    for (std::size_t b = 0; b < nb; ++b)
      if (block_late_[b] == 0 && block_need_[b] > pair[b * kPairBlock].first + kSecondWaveReach) second_wave_pays_ = false;
  }
  if (!second_wave_pays_) return false;
  const auto& law = st.pairs.law;
  const auto& wall_law = st.walls.law;
  if (!first_step_needs_nothing(law.stiffness(), wall_law.stiffness(), law.damping(mass_max_ / 2), wall_law.damping(mass_max_))) {
    ++two_steps_declined_;
    return false;
  }
  second_wall_delta2_.resize(wall_delta2_.size());
  return true;
}

// One thread, the listed pairs by batches; the forces are added in list order, as one pair at a
// time would add them. Fused (kKick): after each block of pairs, the grains whose pairs are all
// done complete their step (find_runs): about one row of cells behind the pairs, so still in
// cache. Two steps in this sweep (two_steps_, set by advance_impl; plan_second_wave): a second
// wave of pairs, for the next step, runs behind the first, and a grain completes its second step
// once its second-wave pairs are done, a block or two of pairs behind the first wave's: each
// grain is read from memory once per two steps. The arithmetic is each step's, in the same
// order, so the bits are those of two sweeps.
template <class P>
template <class S>
void SoftSphereBackend<P>::serial_waves(S& st, OverlapRecord& deepest_so_far) {
  static_assert(kPairBlock % ContactBatch::kSize == 0, "the energy's blocks end at batch ends");
  // A local: through the reference, every store to a force could change it, and it is read per contact.
  OverlapRecord deepest = deepest_so_far;
  const std::size_t n = st.n;
  const auto* pair = cells_.pairs().data();
  const double* gamma = S::kPoly ? listed_gamma_.data() : nullptr;
  ContactBatch& batch = batches_.at(0);
  const auto evaluate = st.pairs;  // local copies: their constants stay in registers
  const auto add_serial = st.sums;
  if (S::kKick && runs_rebuild_ != cells_.version()) {
    const std::uint32_t* first = cells_.first_pair().data();
    const std::uint32_t* last = cells_.last_pair().data();
    find_runs(serial_runs_, serial_late_, n, 0, [](std::size_t) { return true; },
              [first, last](std::size_t i) { return first[i] > last[i] ? 0u : last[i] + 1; });
    serial_late_order_.clear();
    for (const std::uint32_t g : serial_late_) serial_late_order_.push_back({last[g] + 1, g});
    std::sort(serial_late_order_.begin(), serial_late_order_.end());
    runs_rebuild_ = cells_.version();
  }
  const std::size_t np = cells_.pairs().size();
  const std::size_t nb = (np + kPairBlock - 1) / kPairBlock;
  const auto& runs = serial_runs_;
  const auto& late = serial_late_order_;
  const std::size_t normal_runs = runs.size() - late.size();  // the late grains' runs come last
  const bool two = S::kKick && two_steps_ && plan_second_wave(st);
  long pair_contacts = 0, wall_contacts = 0;
  double overlap2 = 0, block = 0;
  std::size_t next_run = 0, next_late = 0;
  std::size_t done = 0;       // the first wave completed the grains [0, done), but for the late ones
  std::size_t late_done = 0;  // ... and the late ones waiting for fewer pairs than this
  bool first_done = false;    // ... and all of them
  struct Second {
    std::size_t block = 0, run = 0;  // the next pair block and run of grains
    double overlap2 = 0;
    long contacts = 0, wall_contacts = 0;
    OverlapRecord deepest{-INFINITY, 0, -1};  // never deeper than a contact
  } second;
  keep_first_found_ = two;
  auto second_wave = [&] {  // as far as the first wave's completed grains allow
    while (true) {
      const std::size_t pairs_done = std::min(np, second.block * kPairBlock);
      for (; second.run < runs.size() && runs[second.run].after <= pairs_done && runs[second.run].end <= done; ++second.run)
        complete_grains(st, runs[second.run].begin, runs[second.run].end, 0, second.wall_contacts, second.deepest, 1);
      if (second.block == nb || ((block_need_[second.block] > done || block_late_[second.block] > late_done) && !first_done)) break;
      const std::size_t q0 = second.block * kPairBlock, q1 = std::min(np, q0 + kPairBlock);
      double block2 = 0;  // the energy's block, as the first wave's
      for (std::size_t q = q0; q < q1; q += ContactBatch::kSize) {
        evaluate.evaluate_batch(pair, gamma, q, std::min(q1, q + ContactBatch::kSize), batch);
        add_serial.add_batch(pair, batch, second.deepest, block2);
        second.contacts += static_cast<long>(batch.count);
      }
      second.overlap2 += block2;
      ++second.block;
    }
  };
  // The first wave's grains whose pairs below p are all done (every grain's, at p = np: a grain
  // waits for 1 + its last pair at most).
  auto first_wave_through = [&](std::size_t p) {
    for (; next_run < normal_runs && runs[next_run].after <= p; ++next_run)
      complete_grains(st, runs[next_run].begin, runs[next_run].end, 0, wall_contacts, deepest);
    for (; next_late < late.size() && late[next_late].first <= p; ++next_late)
      complete_grains(st, late[next_late].second, late[next_late].second + 1, 0, wall_contacts, deepest);
  };
  for (std::size_t p0 = 0; p0 < np; p0 += ContactBatch::kSize) {
    const std::size_t p1 = std::min(np, p0 + ContactBatch::kSize);
    evaluate.evaluate_batch(pair, gamma, p0, p1, batch);
    add_serial.add_batch(pair, batch, deepest, block);
    pair_contacts += static_cast<long>(batch.count);
    if (p1 % kPairBlock == 0) {
      overlap2 += block, block = 0;  // the energy's blocks
      if constexpr (S::kKick) {
        lap(times_.pair_forces);
        first_wave_through(p1);
        if (two) {
          done = next_run == 0 ? 0 : runs[next_run - 1].end, late_done = p1;
          second_wave();
        }
      }
    }
  }
  overlap2 += block;
  lap(times_.pair_forces);
  if constexpr (S::kKick) {
    first_wave_through(np);
    if (two) {
      done = n, first_done = true;
      // first_step_needs_nothing ruled these out; had it been wrong, the second wave's grains
      // would have taken a step they must not take.
      bool moves = moved_[0] != 0;
      for (const FoundState& f : first_found_) moves = moves || events_->moves(f.y);
      if (moves) throw std::logic_error("two steps a sweep: the first step needed a new list or moved grains, which was ruled out");
      second_wave();
      for (; second.run < runs.size(); ++second.run)  // the late grains
        complete_grains(st, runs[second.run].begin, runs[second.run].end, 0, second.wall_contacts, second.deepest, 1);
      // The sweep's results are its second step's, as after two sweeps.
      overlap2 = second.overlap2, pair_contacts = second.contacts, wall_contacts = second.wall_contacts;
      deepest = deeper(deepest, second.deepest);
      wall_delta2_.swap(second_wall_delta2_);
      second_done_ = true, keep_first_found_ = false;
      ++two_step_sweeps_, two_step_late_grains_ += static_cast<long>(late.size());
      lap(times_.pair_forces);
    }
  } else {
    complete_grains(st, 0, n, 0, wall_contacts, deepest);
  }
  st.pair_overlap2 += overlap2, st.pair_contacts += pair_contacts, st.wall_contacts += wall_contacts;
  deepest_so_far = deepest;
}

// A thread's runs of grains for the fused step: the grains of [0, n) for which ours(i), in
// order, cut into runs of at most kRunLength grains; each run waits for the pairs below the
// largest waits(i) (1 + the grain's last pair, 0 without pairs) of it and the runs before it. The
// list runs in cell order, so that is about one row of cells behind. A grain out of place (one
// reinserted on top since the grains were last reordered) would hold up every grain after it, so
// a grain that waits more than kLatePairs beyond the others is late: it gets a run of its own at
// the end (`late` lists them). On threads such a run goes after all the thread's pairs; on one
// thread, as soon as the grain's own last pair is done (compute_forces_impl).
template <class P>
template <class Ours, class Waits>
void SoftSphereBackend<P>::find_runs(std::vector<Run>& runs, std::vector<std::uint32_t>& late, std::size_t n,
                                     std::uint32_t first_pair, Ours ours, Waits waits) {
  constexpr std::uint32_t kLate = kLateRun;  // completed after all the thread's pairs
  runs.clear(), late.clear();
  std::uint32_t after = first_pair, begin = 0;  // the thread's pairs start at first_pair
  bool open = false;
  auto close = [&](std::size_t end) {
    if (open) runs.push_back({begin, static_cast<std::uint32_t>(end), after});
    open = false;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!ours(i)) {
      close(i);
      continue;
    }
    const std::uint32_t w = waits(i);
    if (w > after + kLatePairs) {
      close(i);
      late.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    if (open && i - begin == kRunLength) close(i);
    if (!open) begin = static_cast<std::uint32_t>(i), open = true;
    after = std::max(after, w);
  }
  close(n);
  for (const std::uint32_t i : late) runs.push_back({i, i + 1, kLate});
}

}  // namespace silo
