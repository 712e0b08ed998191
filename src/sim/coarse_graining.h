#pragma once
// Coarse-grained fields on a grid of bins (the 2D field near the outlet), with the kernel as a
// policy, after MercuryDPM's CG design: a kernel says how much a grain at offset (dx, dy) from a
// bin centre counts there, normalised so that its integral over the plane is 1. Then, over the
// grains i and the snapshots,
//     phi = < sum_i A_i W(r_b - r_i) >            solid fraction (A_i = pi r_i^2)
//     v   = sum_i W_i v_i / sum_i W_i             the kernel-weighted mean grain velocity
// With the Heaviside kernel (the paper's, Sec. II) W = 1 / w^2 inside the w x w bin and 0 outside:
// phi is the disc area in the bin over its area and v the plain mean of its grains' velocities,
// Eqs. (5)-(6). The grid tiles the silo between its side walls from y = 0 up, so no bin crosses a
// boundary. A new kernel is a struct with support() and weight(); nothing else changes.
// (The outlet profile, src/sim/outlet_profile.h, is the paper's Heaviside row at y = 0 with its
// boundary windows.)
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "src/core/grain_state.h"

namespace silo {

// The paper's: a square bin of width w.
struct HeavisideKernel {
  double w = 1;
  double support() const { return w / 2; }  // in x and in y
  double weight(double dx, double dy) const { return std::fabs(dx) <= w / 2 && std::fabs(dy) <= w / 2 ? 1 / (w * w) : 0.0; }
};

// Lucy's polynomial (smooth, compact): W = 5 / (pi c^2) (1 + 3 r/c) (1 - r/c)^3 for r < c.
struct LucyKernel {
  double c = 2;
  double support() const { return c; }
  double weight(double dx, double dy) const {
    const double q = std::sqrt(dx * dx + dy * dy) / c;
    return q < 1 ? 5 / (std::numbers::pi * c * c) * (1 + 3 * q) * (1 - q) * (1 - q) * (1 - q) : 0.0;
  }
};

struct FieldGrid {
  double x0 = -20, y0 = 0, w = 1;  // lower left corner of bin (0, 0); bin width
  int nx = 40, ny = 60;
  double x(int ix) const { return x0 + (ix + 0.5) * w; }  // bin centres
  double y(int iy) const { return y0 + (iy + 0.5) * w; }
  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
};

struct FieldSums {
  std::vector<double> sum_w, sum_wvx, sum_wvy, sum_phi;  // per bin, row-major (iy * nx + ix)
  long snapshots = 0;
  void resize(std::size_t n) {
    for (auto* v : {&sum_w, &sum_wvx, &sum_wvy, &sum_phi}) v->assign(n, 0.0);
  }
  void add(const FieldSums& o) {
    if (sum_w.size() < o.sum_w.size()) resize(o.sum_w.size());
    for (std::size_t b = 0; b < o.sum_w.size(); ++b)
      sum_w[b] += o.sum_w[b], sum_wvx[b] += o.sum_wvx[b], sum_wvy[b] += o.sum_wvy[b], sum_phi[b] += o.sum_phi[b];
    snapshots += o.snapshots;
  }
};

// Adds one snapshot of the grains to `sums` (sized to grid.size()).
template <class Kernel>
void sample_field(const FieldGrid& g, const Kernel& k, const GrainState& s, FieldSums& sums) {
  const double reach = k.support();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double x = s.x[i], y = s.y[i];
    const int ix0 = std::max(0, static_cast<int>(std::ceil((x - reach - g.x0) / g.w - 0.5)));
    const int ix1 = std::min(g.nx - 1, static_cast<int>(std::floor((x + reach - g.x0) / g.w - 0.5)));
    const int iy0 = std::max(0, static_cast<int>(std::ceil((y - reach - g.y0) / g.w - 0.5)));
    const int iy1 = std::min(g.ny - 1, static_cast<int>(std::floor((y + reach - g.y0) / g.w - 0.5)));
    if (ix0 > ix1 || iy0 > iy1) continue;
    const double area = std::numbers::pi * s.radius[i] * s.radius[i];
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const double wgt = k.weight(x - g.x(ix), y - g.y(iy));
        if (wgt <= 0) continue;
        const std::size_t b = static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(ix);
        sums.sum_w[b] += wgt, sums.sum_wvx[b] += wgt * s.vx[i], sums.sum_wvy[b] += wgt * s.vy[i], sums.sum_phi[b] += wgt * area;
      }
  }
  ++sums.snapshots;
}

// The kernels by name (scenario key sampling.field_kernel), bound to the grid's bin width.
class FieldSampler {
 public:
  FieldSampler(const FieldGrid& g, const std::string& kernel) : grid_(g), lucy_(kernel == "lucy") {}
  void sample(const GrainState& s, FieldSums& sums) const {
    if (lucy_) sample_field(grid_, LucyKernel{2 * grid_.w}, s, sums);
    else sample_field(grid_, HeavisideKernel{grid_.w}, s, sums);
  }
  const FieldGrid& grid() const { return grid_; }

 private:
  FieldGrid grid_;
  bool lucy_;
};

}  // namespace silo
