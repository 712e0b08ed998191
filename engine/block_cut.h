#pragma once
// Where the force loop's threads cut the listed pairs (engine/soft_sphere_backend_impl.h):
// thread k computes the pair blocks [cut[k], cut[k + 1]). The cut aims at equal time. A cost model
// weighs each block (its pairs and contacts), and each thread's pace, measured over the last cut,
// corrects the model where it is wrong: more grains per pair in the silo's loose top, grains
// reinserted out of order, a core slowed by its host. Where the cut falls changes no result, only
// the balance.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace silo {

// A thread's pace is kept within this factor of the threads' mean: one step lost to the host
// must not hand a thread almost nothing to do.
inline constexpr double kPaceClamp = 4;

// The cut of blocks weighed `weight` (the model's estimate of each block's cost) among `threads`
// threads. `last` is the previous cut (threads + 1 entries) and pace[k] the seconds per unit of
// weight thread k took over it; with either missing or any pace not positive, the model alone.
// The list keeps its cell order from one rebuild to the next, so block b lies where block b lay
// before, give or take the pairs gained or lost: it is weighed by the pace of the thread whose
// range held it (the last thread's range extends to the end). Each cut lies at the block
// boundary nearest its share of the total, so a thread is never given a whole block too many.
inline std::vector<std::size_t> cut_blocks(std::vector<double> weight, std::size_t threads,
                                           const std::vector<std::size_t>& last, const std::vector<double>& pace) {
  const std::size_t nb = weight.size(), T = std::max<std::size_t>(1, threads);
  bool measured = last.size() == T + 1 && pace.size() == T;
  double mean = 0;
  for (std::size_t k = 0; measured && k < T; ++k) measured = pace[k] > 0, mean += pace[k] / static_cast<double>(T);
  for (std::size_t k = 0; measured && k < T; ++k) {
    const double p = std::clamp(pace[k], mean / kPaceClamp, mean * kPaceClamp);
    for (std::size_t b = std::min(nb, last[k]), e = k + 1 == T ? nb : std::min(nb, last[k + 1]); b < e; ++b) weight[b] *= p;
  }
  double total = 0;
  for (double v : weight) total += v;
  std::vector<std::size_t> cut(T + 1, nb);
  cut[0] = 0;
  double sum = 0;
  for (std::size_t b = 0, k = 1; b < nb && k < T; ++b) {
    sum += weight[b];
    for (double share; k < T && sum >= (share = total * static_cast<double>(k) / static_cast<double>(T)); ++k)
      cut[k] = sum - share < weight[b] / 2 || b < cut[k - 1] ? b + 1 : b;
  }
  return cut;
}

}  // namespace silo
