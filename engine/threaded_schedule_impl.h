#pragma once
// The force evaluation on a team of threads, with the same bits as on one: pair ranges, grains
// owned by one range or shared by several, and their sums in list order.
// Part of engine/soft_sphere_backend_impl.h, which includes it after its own includes.
#include "engine/soft_sphere_backend.h"

namespace silo {

// Several threads, one team for the whole evaluation. Each thread owns a contiguous range of
// pairs (by blocks) and one of grains (by grain blocks). A grain whose pairs all lie in one pair
// range (most: the list runs in cell order) gets its force summed there, as the serial schedule
// sums it. A grain whose pairs straddle ranges gets each pair's force from a slot of its own,
// summed afterwards over its pairs in list order: again the serial additions. Then each thread
// adds the walls' forces to its own grains. The bits do not depend on the number of threads.
template <class P>
template <class S>
void SoftSphereBackend<P>::threaded_schedule(S& st) {
  const std::size_t n = st.n;
  const std::size_t np = cells_.pairs().size(), nb = (np + kPairBlock - 1) / kPairBlock, ngb = (n + kGrainBlock - 1) / kGrainBlock;
  pair_fx_.resize(np), pair_fy_.resize(np);
  if constexpr (S::kRotation && S::kFriction) pair_torque_.resize(np);
  // The cut of the pair blocks among the threads (engine/block_cut.h), fixed from one rebuild or
  // renaming of the list to the next: equal time by a cost model, each block weighed by the last
  // evaluation's contacts in it (a touching pair costs about kContactCost untouching ones; the
  // bottom of a silo is denser than its top), corrected by each thread's pace since the last cut.
  const bool stale = owner_rebuild_ != cells_.version() || owner_.size() != n;
  if (stale) {
    const auto T = static_cast<std::size_t>(threads_);
    std::vector<double> weight(nb, static_cast<double>(kPairBlock));
    if (blocks_.size() == nb)
      for (std::size_t b = 0; b < nb; ++b) weight[b] += kContactCost * static_cast<double>(blocks_[b].contacts);
    std::vector<double> pace;
    if (thread_busy_.size() == T && thread_weight_.size() == T)
      for (std::size_t k = 0; k < T; ++k) pace.push_back(thread_weight_[k] > 0 ? thread_busy_[k].busy / thread_weight_[k] : 0.0);
    block_cut_ = cut_blocks(weight, T, block_cut_, pace);
    if (thread_busy_.size() != T) thread_busy_.assign(T, ThreadClock{});
    for (ThreadClock& c : thread_busy_) c.busy = 0;
    thread_weight_.assign(T, 0.0);
    for (std::size_t k = 0; k < T; ++k)
      for (std::size_t b = block_cut_[k]; b < block_cut_[k + 1]; ++b) thread_weight_[k] += weight[b];
  }
  blocks_.assign(nb, PairBlock{});
  thread_walls_.assign(static_cast<std::size_t>(threads_), PairBlock{});
  // Which thread owns each grain's force (kStraddles: none) depends on the list and the team:
  // found again after a rebuild of the list, by each thread for its own grains.
  if (stale) {
    owner_.resize(n);
    // The straddlers' index (find_shared) tags a pair's index with kSecond; checked once per list.
    if (np >= kSecond) throw std::length_error("Verlet list: too many pairs for 31-bit indices");
  }
  const auto T = static_cast<std::size_t>(threads_);
  straddlers_.resize(T), straddler_start_.resize(T), straddler_pairs_.resize(T), straddler_cursor_.resize(T);
  shared_pairs_.resize(T), runs_.resize(T), late_.resize(T);
  std::size_t team_used = 0;
  const bool zero_forces = !S::kKick || !forces_zeroed_;  // a fused step leaves them zero (complete_grains)
#pragma omp parallel num_threads(threads_)
  {
    ThreadShare t;
    t.me = static_cast<std::size_t>(omp_get_thread_num()), t.team = static_cast<std::size_t>(omp_get_num_threads());
    t.g0 = std::min(n, piece_begin(ngb, t.me, t.team) * kGrainBlock);
    t.g1 = std::min(n, piece_begin(ngb, t.me + 1, t.team) * kGrainBlock);
    if (zero_forces) {
      std::fill(fx_.data() + t.g0, fx_.data() + t.g1, 0.0), std::fill(fy_.data() + t.g0, fy_.data() + t.g1, 0.0);
      if constexpr (S::kRotation) std::fill(torque_.data() + t.g0, torque_.data() + t.g1, 0.0);
    }
    // The team may be smaller than asked (OMP_THREAD_LIMIT): then equal numbers of blocks.
    t.balanced = t.team + 1 == block_cut_.size();
    t.b0 = t.balanced ? block_cut_[t.me] : piece_begin(nb, t.me, t.team);
    t.b1 = t.balanced ? block_cut_[t.me + 1] : piece_begin(nb, t.me + 1, t.team);
    const bool recut = stale || t.team != owner_team_;
    if (recut) find_owners(st, t, nb);
    if (t.me == 0) team_used = t.team;
    // Every thread must see the owners and the zeroed forces before the pairs. With neither
    // new (the same cut, forces left zero by the last fused step), there is nothing to wait for.
    if (recut || zero_forces) {
#pragma omp barrier
    }
    if (recut) find_shared(st, t);
    long wall_contacts = 0;  // kept here and stored once at the end: the threads' entries share a cache line
    OverlapRecord wall_deepest;
    thread_pairs(st, t, wall_contacts, wall_deepest);
#pragma omp barrier
    sum_straddlers(st, t, wall_contacts, wall_deepest);
    thread_walls_[t.me] = {wall_contacts, 0, wall_deepest};
  }
  owner_rebuild_ = cells_.version(), owner_team_ = team_used;
  OverlapRecord deepest = deepest_;
  for (const PairBlock& acc : blocks_) {
    st.pair_contacts += acc.contacts;
    st.pair_overlap2 += acc.overlap2;
    deepest = deeper(deepest, acc.deepest);
  }
  for (const PairBlock& acc : thread_walls_) st.wall_contacts += acc.contacts, deepest = deeper(deepest, acc.deepest);
  deepest_ = deepest;
  lap(times_.pair_forces);  // walls included
}

// Thread t's grains' owners, by groups of kLine grains (a cache line of forces): a group that two
// threads would write in the pair phase is summed from the slots instead (a straddler), so no
// line is written by two cores at once. Grains without pairs are written by nobody.
template <class P>
template <class S>
void SoftSphereBackend<P>::find_owners(const S& /*st*/, const ThreadShare& t, std::size_t nb) {
  constexpr std::size_t kLine = 64 / sizeof(double);
  const std::size_t np = cells_.pairs().size();
  const std::uint32_t* first = cells_.first_pair().data();
  const std::uint32_t* last = cells_.last_pair().data();
  std::uint8_t* owner = owner_.data();
  std::size_t cut[kMaxPieces + 1];
  for (std::size_t k = 0; k <= t.team; ++k)
    cut[k] = std::min(np, (t.balanced ? block_cut_[k] : piece_begin(nb, k, t.team)) * kPairBlock);
  std::vector<std::uint32_t>& straddlers = straddlers_[t.me];
  straddlers.clear();
  for (std::size_t i0 = t.g0; i0 < t.g1; i0 += kLine) {
    const std::size_t i1 = std::min(t.g1, i0 + kLine);
    std::uint8_t group = kNoPairs;
    for (std::size_t i = i0; i < i1; ++i) {
      if (first[i] > last[i]) {
        owner[i] = kNoPairs;
        continue;
      }
      std::size_t k = 0;  // the pair range of the grain's first pair
      while (k + 1 < t.team && cut[k + 1] <= first[i]) ++k;
      owner[i] = last[i] < cut[k + 1] ? static_cast<std::uint8_t>(k) : kStraddles;
      group = group == kNoPairs || group == owner[i] ? owner[i] : kStraddles;
    }
    for (std::size_t i = i0; i < i1; ++i)
      if (owner[i] != kNoPairs && group == kStraddles) owner[i] = kStraddles, straddlers.push_back(static_cast<std::uint32_t>(i));
  }
}

// After every thread's owners: thread t's pairs with a grain it does not own (their forces go to
// slots), its runs of grains completed as soon as their pairs are done (the grains it owns, and
// those of its grain range without pairs), and each of its straddlers' pairs in list order (a
// counting sort of the pairs from the first straddler's first pair to the last one's last).
template <class P>
template <class S>
void SoftSphereBackend<P>::find_shared(const S& /*st*/, const ThreadShare& t) {
  const std::size_t n = s_.size(), np = cells_.pairs().size();
  const auto* pair = cells_.pairs().data();
  const std::uint32_t* first = cells_.first_pair().data();
  const std::uint32_t* last = cells_.last_pair().data();
  const std::uint8_t* owner = owner_.data();
  const auto mine = static_cast<std::uint8_t>(t.me);
  const std::vector<std::uint32_t>& straddlers = straddlers_[t.me];
  std::vector<std::uint32_t>& shared = shared_pairs_[t.me];
  shared.clear();
  for (std::size_t p = t.b0 * kPairBlock, e = std::min(np, t.b1 * kPairBlock); p < e; ++p)
    if (owner[pair[p].first] != mine || owner[pair[p].second] != mine) shared.push_back(static_cast<std::uint32_t>(p));
  find_runs(runs_[t.me], late_[t.me], n, static_cast<std::uint32_t>(std::min(np, t.b0 * kPairBlock)),
            [&](std::size_t i) { return owner[i] == mine || (owner[i] == kNoPairs && i >= t.g0 && i < t.g1); },
            [&](std::size_t i) { return owner[i] == mine ? last[i] + 1 : 0u; });
  std::vector<std::uint32_t>& sstart = straddler_start_[t.me];
  std::vector<std::uint32_t>& spairs = straddler_pairs_[t.me];
  std::vector<std::uint32_t>& cursor = straddler_cursor_[t.me];
  sstart.assign(straddlers.size() + 1, 0);
  std::uint32_t p_lo = 0xffffffffu, p_hi = 0;
  for (const std::uint32_t i : straddlers) p_lo = std::min(p_lo, first[i]), p_hi = std::max(p_hi, last[i]);
  // f(k, entry) for each end of those pairs that is straddler k: entry is the pair's index, with
  // kSecond where the straddler is the pair's second grain.
  auto each_straddler_end = [&](auto&& f) {
    auto visit = [&](std::uint32_t g, std::uint32_t entry) {
      if (owner[g] != kStraddles || g < t.g0 || g >= t.g1) return;
      f(static_cast<std::size_t>(std::lower_bound(straddlers.begin(), straddlers.end(), g) - straddlers.begin()), entry);
    };
    for (std::uint32_t p = p_lo; p <= p_hi && p < np; ++p) visit(pair[p].first, p), visit(pair[p].second, p | kSecond);
  };
  each_straddler_end([&](std::size_t k, std::uint32_t) { ++sstart[k + 1]; });
  for (std::size_t k = 0; k < straddlers.size(); ++k) sstart[k + 1] += sstart[k];
  spairs.resize(sstart.back());
  cursor.assign(sstart.begin(), sstart.end() - 1);
  each_straddler_end([&](std::size_t k, std::uint32_t entry) { spairs[cursor[k]++] = entry; });
}

// Thread t's pair blocks. A pair whose grains it owns both is added in place, as the serial
// schedule adds it; a pair with a grain of another thread leaves its force in its slot, or zero
// where it does not touch (adding a zero leaves a sum unchanged: a sum from +0 is never -0). Its
// runs of grains complete as their pairs are done (kKick).
template <class P>
template <class S>
void SoftSphereBackend<P>::thread_pairs(S& st, const ThreadShare& t, long& wall_contacts, OverlapRecord& wall_deepest) {
  constexpr bool kTorque = S::kRotation && S::kFriction;
  const double started = omp_get_wtime();  // this thread's pair blocks (thread_busy_)
  const std::size_t np = cells_.pairs().size();
  const auto* pair = cells_.pairs().data();
  const std::uint8_t* owner = owner_.data();
  const std::uint32_t* ids = s_.id.data();
  const double* r = s_.radius.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();
  double* pfx = pair_fx_.data();
  double* pfy = pair_fy_.data();
  double* ptq = pair_torque_.data();
  const auto mine = static_cast<std::uint8_t>(t.me);
  const std::vector<std::uint32_t>& shared = shared_pairs_[t.me];
  const std::vector<Run>& runs = runs_[t.me];
  const double* gamma = S::kPoly ? listed_gamma_.data() : nullptr;
  ContactBatch& batch = batches_[t.me];
  const auto evaluate_here = st.pairs;  // this thread's copies: their constants in registers
  const auto add_here = st.sums;
  std::size_t next_run = 0, next_shared = 0;
  for (std::size_t b = t.b0; b < t.b1; ++b) {
    PairBlock acc;
    const std::size_t e = std::min(np, (b + 1) * kPairBlock);
    for (std::size_t q0 = b * kPairBlock; q0 < e; q0 += ContactBatch::kSize) {
      const std::size_t q1 = std::min(e, q0 + ContactBatch::kSize);
      const std::size_t first_shared = next_shared;
      for (; next_shared < shared.size() && shared[next_shared] < q1; ++next_shared) {
        const std::uint32_t p = shared[next_shared];
        pfx[p] = 0, pfy[p] = 0;
        if constexpr (kTorque) ptq[p] = 0;
      }
      evaluate_here.evaluate_batch(pair, gamma, q0, q1, batch);
      acc.contacts += static_cast<long>(batch.count);
      // Most batches hold no pair with a grain of another thread: then the serial additions,
      // without asking who owns each grain (a cost even for a team of one).
      if (next_shared == first_shared) {
        add_here.add_batch(pair, batch, acc.deepest, acc.overlap2);
        continue;
      }
      for (std::size_t k = 0; k < batch.count; ++k) {
        const std::uint32_t p = batch.pair[k];
        const auto [i, j] = pair[p];
        const bool own_i = owner[i] == mine, own_j = owner[j] == mine;
        const double overlap = batch.overlap[k], tx = batch.fx[k], ty = batch.fy[k];
        if (overlap >= acc.deepest.overlap) acc.deepest = deeper(acc.deepest, {overlap, ids[i], static_cast<long>(ids[j])});
        acc.overlap2 += overlap * overlap;
        if (own_i) {
          fx[i] += tx, fy[i] += ty;
          if constexpr (kTorque) tq[i] += r[i] * batch.torque[k];
        }
        if (own_j) {
          fx[j] -= tx, fy[j] -= ty;
          if constexpr (kTorque) tq[j] += r[j] * batch.torque[k];
        }
        if (!own_i || !own_j) {
          pfx[p] = tx, pfy[p] = ty;
          if constexpr (kTorque) ptq[p] = batch.torque[k];
        }
      }
    }
    blocks_[b] = acc;
    if constexpr (S::kKick)
      for (; next_run < runs.size() && runs[next_run].after <= e; ++next_run)
        complete_grains(st, runs[next_run].begin, runs[next_run].end, t.me, wall_contacts, wall_deepest);
  }
  for (; next_run < runs.size(); ++next_run)  // all pairs of the grains it owns lie in its range
    complete_grains(st, runs[next_run].begin, runs[next_run].end, t.me, wall_contacts, wall_deepest);
  if (t.balanced) {
    const double seconds = omp_get_wtime() - started;
    thread_busy_[t.me].busy += seconds, thread_busy_[t.me].total += seconds;
  }
}

// After every thread's pairs: thread t's straddling grains, each pair's force from its slot in
// list order, then completed by runs of consecutive indices (they come in groups of a cache line).
template <class P>
template <class S>
void SoftSphereBackend<P>::sum_straddlers(S& st, const ThreadShare& t, long& wall_contacts, OverlapRecord& wall_deepest) {
  const std::vector<std::uint32_t>& straddlers = straddlers_[t.me];
  const std::uint32_t* sstart = straddler_start_[t.me].data();
  const std::uint32_t* spairs = straddler_pairs_[t.me].data();
  const double* pfx = pair_fx_.data();
  const double* pfy = pair_fy_.data();
  const double* ptq = pair_torque_.data();
  const double* r = s_.radius.data();
  for (std::size_t s = 0; s < straddlers.size(); ++s) {
    const std::uint32_t i = straddlers[s];
    double sx = 0, sy = 0, sq = 0;
    for (std::uint32_t k = sstart[s], e = sstart[s + 1]; k < e; ++k) {
      const std::uint32_t p = spairs[k] & ~kSecond;
      if (spairs[k] & kSecond) sx -= pfx[p], sy -= pfy[p];
      else sx += pfx[p], sy += pfy[p];
      if constexpr (S::kRotation && S::kFriction) sq += r[i] * ptq[p];
    }
    fx_[i] = sx, fy_[i] = sy;
    if constexpr (S::kRotation) torque_[i] = sq;
  }
  for (std::size_t a = 0, b = 0; a < straddlers.size(); a = b) {
    for (b = a + 1; b < straddlers.size() && straddlers[b] == straddlers[b - 1] + 1;) ++b;
    complete_grains(st, straddlers[a], straddlers[b - 1] + std::size_t{1}, t.me, wall_contacts, wall_deepest);
  }
}

}  // namespace silo
