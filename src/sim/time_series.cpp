#include "src/sim/time_series.h"

#include <cmath>

namespace silo {

SeriesStatistics series_statistics(const std::vector<double>& x) {
  SeriesStatistics st;
  const long n = static_cast<long>(x.size());
  st.samples = n;
  if (n < 2) return st;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n);
  st.mean = mean, st.variance = var;
  if (var <= 0) return st;
  // Autocorrelation by direct sums (series of ~1e4 snapshots: cheap), with Sokal's window.
  double tau = 0.5;
  long m = 1;
  for (; m < n / 2; ++m) {
    double c = 0;
    for (long i = 0; i + m < n; ++i) c += (x[static_cast<std::size_t>(i)] - mean) * (x[static_cast<std::size_t>(i + m)] - mean);
    tau += c / (static_cast<double>(n - m) * var);
    if (static_cast<double>(m) >= 5 * tau) break;
  }
  st.tau = std::max(tau, 0.5);
  st.window = m;
  st.effective_samples = static_cast<double>(n) / (2 * st.tau);
  st.stderr_naive = std::sqrt(var / static_cast<double>(n));
  st.stderr_ = std::sqrt(2 * st.tau * var / static_cast<double>(n));
  for (long b = 1; n / b >= 4; b *= 2) {
    const long nb = n / b;
    std::vector<double> means(static_cast<std::size_t>(nb), 0.0);
    for (long k = 0; k < nb; ++k) {
      for (long i = 0; i < b; ++i) means[static_cast<std::size_t>(k)] += x[static_cast<std::size_t>(k * b + i)];
      means[static_cast<std::size_t>(k)] /= static_cast<double>(b);
    }
    double mm = 0, vv = 0;
    for (double v : means) mm += v;
    mm /= static_cast<double>(nb);
    for (double v : means) vv += (v - mm) * (v - mm);
    st.levels.push_back({b, nb, std::sqrt(vv / static_cast<double>(nb - 1) / static_cast<double>(nb))});
  }
  return st;
}

nlohmann::json SeriesStatistics::to_json(double interval) const {
  nlohmann::json levels_j = nlohmann::json::array();
  for (const auto& l : levels) levels_j.push_back({{"block_snapshots", l.block}, {"blocks", l.blocks}, {"stderr", l.stderr_}});
  return {{"samples", samples},
          {"mean", mean},
          {"variance", variance},
          {"autocorrelation_time_snapshots", tau},
          {"autocorrelation_time", tau * interval},
          {"sokal_window", window},
          {"effective_samples", effective_samples},
          {"stderr_if_independent", stderr_naive},
          {"stderr", stderr_},
          {"block_averaging", levels_j}};
}

}  // namespace silo
