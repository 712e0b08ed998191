#pragma once
// Error bars of a time average from one run: the autocorrelation time and block averaging.
//
// Successive snapshots of a flow are correlated, so N of them hold fewer than N independent
// samples. The integrated autocorrelation time (in snapshots)
//     tau = 1/2 + sum_{k >= 1} rho(k),
// summed up to Sokal's automatic window (the first M with M >= 5 tau(M)), gives the effective
// number of independent samples N / (2 tau) and the standard error sqrt(2 tau var / N).
// Block averaging (Flyvbjerg & Petersen 1989) says the same without a model: the standard error
// of the mean of blocks of b snapshots grows with b until the blocks are longer than the
// correlation, then stays on a plateau, the honest error bar.
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

struct BlockLevel {
  long block = 1;        // snapshots per block
  long blocks = 0;
  double stderr_ = 0;    // standard error of the mean from these blocks
};

struct SeriesStatistics {
  long samples = 0;
  double mean = 0, variance = 0;
  double tau = 0.5;            // integrated autocorrelation time, in snapshots
  long window = 0;             // Sokal's window M
  double effective_samples = 0;
  double stderr_naive = 0;     // sqrt(var / N): as if independent
  double stderr_ = 0;          // sqrt(2 tau var / N)
  std::vector<BlockLevel> levels;  // b = 1, 2, 4, ... while at least 4 blocks remain
  nlohmann::json to_json(double snapshot_interval) const;  // times in units of the interval too
};

SeriesStatistics series_statistics(const std::vector<double>& x);

}  // namespace silo
