#include "src/verify/member_test.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <boost/math/distributions/students_t.hpp>

#include "src/core/random.h"

namespace silo {
namespace {

struct Moments {
  double mean = 0, var = 0;
};

Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.var += (x - m.mean) * (x - m.mean);
  m.var = v.size() > 1 ? m.var / static_cast<double>(v.size() - 1) : 0;
  return m;
}

double t_quantile(double p, double dof) { return boost::math::quantile(boost::math::students_t(dof), p); }

double statistic(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                 const std::vector<double>& weight) {
  double t = 0;
  for (std::size_t j = 0; j < weight.size(); ++j) {
    double ma = 0, mb = 0;
    for (const auto& v : a) ma += v[j];
    for (const auto& v : b) mb += v[j];
    ma /= static_cast<double>(a.size()), mb /= static_cast<double>(b.size());
    t += (ma - mb) * (ma - mb) * weight[j];
  }
  return t;
}

}  // namespace

nlohmann::json MemberTest::to_json() const {
  return {{"mode", paired ? "paired: the signs of the member differences flipped"
                          : "independent: the pooled members relabelled"},
          {"statistic", statistic},
          {"p_value", p_value},
          {"smallest_possible_p", smallest_p},
          {"relabellings", relabellings},
          {"exhaustive", exhaustive},
          {"coordinates", coordinates},
          {"test", "T = sum over outlet bins (v_y, phi) and the discharge rate of (mean_a - mean_b)^2 / "
                   "(pooled variance x (1/n_a + 1/n_b)); p = P(T >= observed) over relabellings of whole members"}};
}

MemberTest member_test(const std::vector<std::vector<double>>& a_in, const std::vector<std::vector<double>>& b_in, bool paired,
                       std::uint64_t seed) {
  MemberTest r;
  r.paired = paired;
  const std::size_t na = a_in.size(), nb = b_in.size();
  if (na < 2 || nb < 2 || (paired && na != nb)) return r;
  // The coordinates finite in every member, with a spread to weigh them by.
  std::vector<std::size_t> keep;
  const std::size_t dim = std::min(a_in.front().size(), b_in.front().size());
  for (std::size_t j = 0; j < dim; ++j) {
    bool finite = true;
    for (const auto& v : a_in) finite = finite && std::isfinite(v[j]);
    for (const auto& v : b_in) finite = finite && std::isfinite(v[j]);
    if (finite) keep.push_back(j);
  }
  auto project = [&](const std::vector<std::vector<double>>& in) {
    std::vector<std::vector<double>> out;
    for (const auto& v : in) {
      std::vector<double> w;
      for (std::size_t j : keep) w.push_back(v[j]);
      out.push_back(w);
    }
    return out;
  };
  std::vector<std::vector<double>> a = project(a_in), b = project(b_in);
  if (paired) {  // differences, tested against zero by sign flips
    for (std::size_t k = 0; k < na; ++k)
      for (std::size_t j = 0; j < keep.size(); ++j) a[k][j] -= b[k][j];
  }
  // Weights that every relabelling shares (the pooled spread; for pairs, the mean square
  // difference), so that the relabelled statistics are the exact null distribution.
  std::vector<double> weight;
  int used = 0;
  for (std::size_t j = 0; j < keep.size(); ++j) {
    std::vector<double> x;
    for (const auto& v : a) x.push_back(v[j]);
    double s2 = 0;
    if (paired) {
      for (double d : x) s2 += d * d;
      s2 /= static_cast<double>(na) * static_cast<double>(na);
    } else {
      for (const auto& v : b) x.push_back(v[j]);
      s2 = moments(x).var * (1.0 / static_cast<double>(na) + 1.0 / static_cast<double>(nb));
    }
    weight.push_back(s2 > 0 ? 1 / s2 : 0.0);
    used += s2 > 0;
  }
  r.coordinates = used;
  auto paired_statistic = [&](const std::vector<std::vector<double>>& d) {
    double t = 0;
    for (std::size_t j = 0; j < weight.size(); ++j) {
      double m = 0;
      for (const auto& v : d) m += v[j];
      m /= static_cast<double>(d.size());
      t += m * m * weight[j];
    }
    return t;
  };
  r.statistic = paired ? paired_statistic(a) : statistic(a, b, weight);
  const double eps = 1e-12 * std::max(1.0, r.statistic);
  long at_least = 0, total = 0;
  Rng rng(seed);
  if (paired) {
    const long all = na < 20 ? (1L << na) : 0;
    r.exhaustive = all > 0 && all <= 20000;
    const long draws = r.exhaustive ? all : 20000;
    std::vector<std::vector<double>> d = a;
    for (long k = 0; k < draws; ++k) {
      for (std::size_t m = 0; m < na; ++m) {
        const bool flip = r.exhaustive ? ((k >> m) & 1) : rng.uniform() < 0.5;
        for (std::size_t j = 0; j < d[m].size(); ++j) d[m][j] = flip ? -a[m][j] : a[m][j];
      }
      at_least += paired_statistic(d) >= r.statistic - eps, ++total;
    }
    r.smallest_p = r.exhaustive ? 2.0 / static_cast<double>(all) : 1.0 / 20000;  // all flipped gives the same T
  } else {
    std::vector<std::vector<double>> pooled = a;
    pooled.insert(pooled.end(), b.begin(), b.end());
    const std::size_t n = na + nb;
    // Every split when there are few: choose(n, na) <= 20000.
    double splits = 1;
    for (std::size_t k = 0; k < na; ++k) splits = splits * static_cast<double>(n - k) / static_cast<double>(k + 1);
    r.exhaustive = splits <= 20000;
    std::vector<std::vector<double>> ga, gb;
    auto count = [&](const std::vector<bool>& in_a) {
      ga.clear(), gb.clear();
      for (std::size_t m = 0; m < n; ++m) (in_a[m] ? ga : gb).push_back(pooled[m]);
      at_least += statistic(ga, gb, weight) >= r.statistic - eps, ++total;
    };
    if (r.exhaustive) {
      std::vector<bool> in_a(n, false);
      std::fill(in_a.begin(), in_a.begin() + static_cast<long>(na), true);
      std::sort(in_a.begin(), in_a.end());
      do count(in_a);
      while (std::next_permutation(in_a.begin(), in_a.end()));
    } else {
      std::vector<std::size_t> idx(n);
      std::iota(idx.begin(), idx.end(), 0);
      for (long k = 0; k < 20000; ++k) {
        for (std::size_t m = n - 1; m > 0; --m) std::swap(idx[m], idx[static_cast<std::size_t>(rng.uniform() * static_cast<double>(m + 1)) % (m + 1)]);
        std::vector<bool> in_a(n, false);
        for (std::size_t m = 0; m < na; ++m) in_a[idx[m]] = true;
        count(in_a);
      }
    }
    // The observed split is one of them; with na == nb its mirror gives the same T.
    r.smallest_p = r.exhaustive ? (na == nb ? 2.0 : 1.0) / splits : 1.0 / 20000;
  }
  r.relabellings = total;
  r.p_value = total > 0 ? static_cast<double>(at_least) / static_cast<double>(total) : 1;
  return r;
}

double minimum_detectable_relative(const std::vector<double>& x, const std::vector<double>& y, bool paired) {
  if (x.size() < 2 || y.size() < 2) return NAN;
  const Moments mx = moments(x), my = moments(y);
  double se2 = 0, dof = 0;
  if (paired && x.size() == y.size()) {
    std::vector<double> d;
    for (std::size_t k = 0; k < x.size(); ++k) d.push_back(x[k] - y[k]);
    se2 = moments(d).var / static_cast<double>(d.size());
    dof = static_cast<double>(d.size() - 1);
  } else {
    const double va = mx.var / static_cast<double>(x.size()), vb = my.var / static_cast<double>(y.size());
    se2 = va + vb;
    // Welch-Satterthwaite degrees of freedom.
    dof = se2 > 0 ? se2 * se2 / (va * va / static_cast<double>(x.size() - 1) + vb * vb / static_cast<double>(y.size() - 1)) : 1;
  }
  if (!(mx.mean != 0)) return NAN;
  return (t_quantile(0.975, dof) + t_quantile(0.8, dof)) * std::sqrt(se2) / std::fabs(mx.mean);
}

}  // namespace silo
