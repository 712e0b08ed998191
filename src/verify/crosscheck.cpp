#include "src/verify/crosscheck.h"

#include <cmath>
#include <sstream>

namespace silo {

Comparison compare_profiles(const std::vector<ProfileRow>& a, const MeanAndError& rate_a, const std::vector<ProfileRow>& b,
                            const MeanAndError& rate_b) {
  Comparison c;
  double chi2 = 0;
  auto add = [&](double va, double sa, double vb, double sb, const char* what, double xhat) {
    const double se = std::sqrt(sa * sa + sb * sb);
    if (!std::isfinite(va) || !std::isfinite(vb)) return;
    if (se == 0) {  // no error bars (a bin sampled once, or a deterministic scene): equal, or a real difference
      if (va != vb) ++c.exact_differences;
      return;
    }
    if (!std::isfinite(se)) return;
    const double z = (va - vb) / se;
    chi2 += z * z;
    ++c.dof;
    if (std::fabs(z) > std::fabs(c.worst_z)) {
      c.worst_z = z;
      std::ostringstream o;
      o << what << " at xhat = " << xhat;
      c.worst_bin = o.str();
    }
  };
  double dvy2 = 0, vy2 = 0, dphi2 = 0, phi2 = 0;
  int outlet_bins = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    add(a[k].vy, a[k].vy_stderr, b[k].vy, b[k].vy_stderr, "vy", a[k].xhat);
    add(a[k].phi, a[k].phi_stderr, b[k].phi, b[k].phi_stderr, "phi", a[k].xhat);
    if (std::fabs(a[k].xhat) <= 1 && std::isfinite(a[k].vy) && std::isfinite(b[k].vy) && std::isfinite(a[k].phi) &&
        std::isfinite(b[k].phi)) {
      dvy2 += (a[k].vy - b[k].vy) * (a[k].vy - b[k].vy), vy2 += a[k].vy * a[k].vy;
      dphi2 += (a[k].phi - b[k].phi) * (a[k].phi - b[k].phi), phi2 += a[k].phi * a[k].phi;
      ++outlet_bins;
    }
  }
  if (outlet_bins > 0) {
    c.vy_rms_difference = std::sqrt(dvy2 / outlet_bins);
    c.phi_rms_difference = std::sqrt(dphi2 / outlet_bins);
    c.vy_rms_relative = vy2 > 0 ? std::sqrt(dvy2 / vy2) : 0;
    c.phi_rms_relative = phi2 > 0 ? std::sqrt(dphi2 / phi2) : 0;
  }
  c.rate_relative_difference = rate_a.mean != 0 ? (rate_b.mean - rate_a.mean) / rate_a.mean : 0;
  const double se_rate = std::hypot(rate_a.stderr_, rate_b.stderr_);
  const double rate_difference = rate_a.mean - rate_b.mean;
  c.rate_z = se_rate > 0 ? rate_difference / se_rate
             : rate_difference == 0 ? 0.0
                                    : std::copysign(INFINITY, rate_difference);
  c.chi2_per_dof = c.dof > 0 ? chi2 / c.dof : 0;
  c.threshold = c.dof > 0 ? 1 + 3 * std::sqrt(2.0 / c.dof) : 0;
  c.agree = c.dof > 0 && c.chi2_per_dof < c.threshold && std::fabs(c.rate_z) < 3 && c.exact_differences == 0;
  return c;
}

nlohmann::json Comparison::to_json() const {
  return {{"degrees_of_freedom", dof},
          {"chi2_per_dof", chi2_per_dof},
          {"worst_bin", worst_bin},
          {"worst_z", worst_z},
          {"discharge_rate_z", std::isfinite(rate_z) ? nlohmann::json(rate_z) : nlohmann::json(rate_z > 0 ? "+inf" : "-inf")},
          {"bins_differing_without_error", exact_differences},
          {"criterion", "agree when chi2/dof < 1 + 3 sqrt(2/dof) (here " + std::to_string(threshold) +
                            ") and |z| of the discharge rate < 3; z = difference / combined standard error, "
                            "per outlet bin for vy and phi; a difference where both errors are 0 disagrees"},
          {"agree", agree},
          {"discharge_rate_relative_difference", rate_relative_difference},
          {"outlet_vy_rms_difference", vy_rms_difference},
          {"outlet_vy_rms_relative", vy_rms_relative},
          {"outlet_phi_rms_difference", phi_rms_difference},
          {"outlet_phi_rms_relative", phi_rms_relative}};
}

}  // namespace silo
