#include "src/sim/outlet_profile.h"

#include "src/sim/disc_overlap.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace silo {

void ProfileSums::add(const ProfileSums& o) {
  if (sum_vy.size() < o.sum_vy.size()) resize(o.sum_vy.size());
  for (std::size_t b = 0; b < o.sum_vy.size(); ++b) {
    sum_vy[b] += o.sum_vy[b];
    count[b] += o.count[b];
    sum_phi[b] += o.sum_phi[b];
    sum_mean_vy[b] += o.sum_mean_vy[b];
    occupied[b] += o.occupied[b];
  }
  snapshots += o.snapshots;
  discharged += o.discharged;
  duration += o.duration;
}

OutletProfile::OutletProfile(const Scenario& s, const SiloGeometry& g)
    : w_(s.sampling.bin_width), phi_by_area_(s.sampling.phi_by_area) {
  const double left = -g.width / 2, right = g.width / 2, h = s.sampling.profile_height;
  // Centres at outlet_left + k w, for every k that keeps the centre inside the silo.
  const double eps = 1e-9 * w_;
  const auto k_min = static_cast<long>(std::ceil((left - g.outlet_left) / w_ - eps));
  const auto k_max = static_cast<long>(std::floor((right - g.outlet_left) / w_ + eps));
  first_center_ = g.outlet_left + static_cast<double>(k_min) * w_;
  y_band_lo_ = 1e300, y_band_hi_ = -1e300;
  for (long k = k_min; k <= k_max; ++k) {
    ProfileBin b;
    b.x = g.outlet_left + static_cast<double>(k) * w_;
    b.x_lo = std::max(left, b.x - w_ / 2);
    b.x_hi = b.x_lo + w_;
    if (b.x_hi > right) b.x_hi = right, b.x_lo = right - w_;
    b.y_lo = h - w_ / 2;
    if (b.y_lo < 0 && !g.over_outlet(b.x) && h >= 0) b.y_lo = 0;  // the base is a boundary here
    b.y_hi = b.y_lo + w_;
    y_band_lo_ = std::min(y_band_lo_, b.y_lo);
    y_band_hi_ = std::max(y_band_hi_, b.y_hi);
    bins_.push_back(b);
  }
}

void OutletProfile::sample(const GrainState& st, ProfileSums& sums) const {
  const double inv_area = 1 / (w_ * w_);
  const long nb = static_cast<long>(bins_.size());
  // This snapshot's disc area, v_y sum and grain count per bin.
  std::vector<double> area(bins_.size(), 0.0), vy(bins_.size(), 0.0), n(bins_.size(), 0.0);
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double x = st.x[i], y = st.y[i];
    if (y < y_band_lo_ || y > y_band_hi_) continue;
    // Shifted boundary windows overlap their neighbour, so look one bin either side.
    const long k = std::lround((x - first_center_) / w_);
    for (long b = std::max(0L, k - 1); b <= std::min(nb - 1, k + 1); ++b) {
      const ProfileBin& bin = bins_[static_cast<std::size_t>(b)];
      if (x < bin.x_lo || x > bin.x_hi || y < bin.y_lo || y > bin.y_hi) continue;
      sums.sum_vy[static_cast<std::size_t>(b)] += st.vy[i];
      sums.count[static_cast<std::size_t>(b)] += 1;
      vy[static_cast<std::size_t>(b)] += st.vy[i];
      n[static_cast<std::size_t>(b)] += 1;
      if (!phi_by_area_) area[static_cast<std::size_t>(b)] += std::numbers::pi * st.radius[i] * st.radius[i];
    }
  }
  if (phi_by_area_)  // each disc's area inside each bin it reaches
    for (std::size_t i = 0; i < st.size(); ++i) {
      const double x = st.x[i], y = st.y[i], r = st.radius[i];
      if (y + r < y_band_lo_ || y - r > y_band_hi_) continue;
      const long k = std::lround((x - first_center_) / w_), reach = static_cast<long>(std::ceil(r / w_)) + 1;
      for (long b = std::max(0L, k - reach); b <= std::min(nb - 1, k + reach); ++b) {
        const ProfileBin& bin = bins_[static_cast<std::size_t>(b)];
        area[static_cast<std::size_t>(b)] += disc_rectangle_overlap(x, y, r, bin.x_lo, bin.x_hi, bin.y_lo, bin.y_hi);
      }
    }
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    sums.sum_phi[b] += area[b] * inv_area;
    if (n[b] > 0) sums.sum_mean_vy[b] += vy[b] / n[b], sums.occupied[b] += 1;
  }
  ++sums.snapshots;
}

}  // namespace silo
