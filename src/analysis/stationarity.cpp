#include "src/analysis/stationarity.h"

#include <cmath>
#include <limits>

#include "src/sim/time_series.h"

namespace silo {

long mser5_truncation(const std::vector<double>& x) {
  constexpr long kBatch = 5;
  const long n = static_cast<long>(x.size()) / kBatch;
  if (n < 4) return 0;
  std::vector<double> b(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    double s = 0;
    for (long i = 0; i < kBatch; ++i) s += x[static_cast<std::size_t>(k * kBatch + i)];
    b[static_cast<std::size_t>(k)] = s / kBatch;
  }
  // Suffix sums give each truncation's mean and spread in one pass.
  std::vector<double> s1(static_cast<std::size_t>(n + 1), 0.0), s2(static_cast<std::size_t>(n + 1), 0.0);
  for (long k = n - 1; k >= 0; --k) {
    s1[static_cast<std::size_t>(k)] = s1[static_cast<std::size_t>(k + 1)] + b[static_cast<std::size_t>(k)];
    s2[static_cast<std::size_t>(k)] = s2[static_cast<std::size_t>(k + 1)] + b[static_cast<std::size_t>(k)] * b[static_cast<std::size_t>(k)];
  }
  long best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (long d = 0; d <= n / 2; ++d) {
    const double m = static_cast<double>(n - d);
    const double ss = s2[static_cast<std::size_t>(d)] - s1[static_cast<std::size_t>(d)] * s1[static_cast<std::size_t>(d)] / m;
    const double v = ss / (m * m);
    if (v < best_value) best_value = v, best = d;
  }
  return best * kBatch;
}

double geweke_z(const std::vector<double>& x, double first, double last) {
  const std::size_t n = x.size();
  const auto na = static_cast<std::size_t>(first * static_cast<double>(n));
  const auto nb = static_cast<std::size_t>(last * static_cast<double>(n));
  if (na < 8 || nb < 8) return NAN;
  const SeriesStatistics a = series_statistics({x.begin(), x.begin() + static_cast<long>(na)});
  const SeriesStatistics b = series_statistics({x.end() - static_cast<long>(nb), x.end()});
  const double e = std::sqrt(a.stderr_ * a.stderr_ + b.stderr_ * b.stderr_);
  return e > 0 ? (a.mean - b.mean) / e : 0.0;
}

nlohmann::json MemberStationarity::to_json() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"member", member},
          {"transient", transient},
          {"mser5_steady_from", {{"outlet_vy", num(mser_start_vy)}, {"discharge", num(mser_start_discharge)}}},
          {"geweke_z", {{"outlet_vy", num(geweke_z_vy)}, {"discharge", num(geweke_z_discharge)}}},
          {"stationary", stationary}};
}

MemberStationarity member_stationarity(int member, const std::vector<double>& transient_vy,
                                       const std::vector<double>& transient_discharged, double transient_dt,
                                       const std::vector<double>& sampling_vy, const std::vector<double>& sampling_discharged,
                                       double sampling_dt) {
  MemberStationarity m;
  m.member = member;
  m.transient = static_cast<double>(transient_vy.size()) * transient_dt;
  // MSER on the whole record from the opening; it needs one spacing, so the transient's points
  // are used only when they are as far apart as the window's.
  const bool joined = std::fabs(transient_dt - sampling_dt) <= 1e-9 * sampling_dt;
  auto start_of = [&](const std::vector<double>& tr, const std::vector<double>& sa) {
    std::vector<double> all = joined ? tr : std::vector<double>{};
    all.insert(all.end(), sa.begin(), sa.end());
    const double offset = joined ? 0.0 : m.transient;
    return offset + static_cast<double>(mser5_truncation(all)) * sampling_dt;
  };
  m.mser_start_vy = start_of(transient_vy, sampling_vy);
  m.mser_start_discharge = start_of(transient_discharged, sampling_discharged);
  m.geweke_z_vy = geweke_z(sampling_vy);
  m.geweke_z_discharge = geweke_z(sampling_discharged);
  const double slack = 5 * 5 * sampling_dt;  // MSER's resolution: a few batches
  m.stationary = m.mser_start_vy <= m.transient + slack && m.mser_start_discharge <= m.transient + slack &&
                 !(std::fabs(m.geweke_z_vy) > 3) && !(std::fabs(m.geweke_z_discharge) > 3);
  return m;
}

}  // namespace silo
