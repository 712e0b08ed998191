#pragma once
// The paper's fits (Bhateja & Jain 2021, Eqs. 7-14) and the 2D Beverloo law, on outlet profiles.
//
// Scalings: vbar = -v_y / sqrt(g D) (downward positive), against xhat = xbar = 2 (x - e) / D;
// phibar = phi / phi0 with phi0 the solid fraction at the outlet centre (linearly interpolated
// between the two central bins when no bin sits on it, odd D / w). Points used: the bins within
// the outlet, |xbar| <= 1 for the velocity and |xbar| < 1 for the solid fraction (Eqs. 11 and 12
// vanish at the corners, where the measured phi does not); for s = 0 the bins next to the wall
// are left out as the conventions' wall rule says (the paper's: up to one mean diameter).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/analysis/conventions.h"
#include "src/analysis/fit.h"
#include "src/analysis/stationarity.h"
#include "src/sim/results.h"

namespace silo {

// One configuration's ensemble result, as `silo analyze` reads it from a results folder.
struct ConfigResult {
  std::string label;  // folder name, e.g. "D10_e0"
  double D = 10, e = 0, s = 15, W = 40, gravity = 1, diameter = 1;
  std::vector<ProfileRow> profile;
  MeanAndError rate;  // discharge rate, grains per unit time
  Conventions conventions;               // how the profile was read and is fitted
  double phi0 = NAN, phi0_stderr = NAN;  // the solid fraction at the outlet centre (NAN: from the profile)
  double tau = NAN;                      // the outlet velocity's autocorrelation time, when known
  std::string errors;                    // what the error bars are taken over
  double dt = 1e-4;
  int grains = 0;             // grains.count
  bool papers_law = false;    // W = 40, d = 1 +- 10%, the paper's k_n, e_n, mu, gamma_t and dt
  double hopper_angle = 0;    // silo.hopper.angle in degrees (0: a flat base)

  std::vector<MemberStationarity> stationarity;  // per member, when its series are known
  std::vector<int> jammed;  // members that jammed: left out of the profile and the fits
  bool all_jammed = false;  // every member jammed: no flowing profile, the configuration is left out
};

// Points of one configuration, scaled as above.
struct ScaledPoints {
  std::vector<double> x, y, sigma;
};
// Whether a bin is one of the points the velocity fits (Eqs. 7, 8) and the solid-fraction fits
// (Eqs. 11, 12) use, by the rules above.
bool in_velocity_fit(const ConfigResult& c, const ProfileRow& r);
bool in_solid_fraction_fit(const ConfigResult& c, const ProfileRow& r);
ScaledPoints scaled_velocity(const ConfigResult& c);
ScaledPoints scaled_solid_fraction(const ConfigResult& c);
double centre_solid_fraction(const ConfigResult& c);  // phi0, from the profile
// phi0 as a weighted sum of bins: (bin index, weight), one or two of them.
std::vector<std::pair<std::size_t, double>> centre_weights(const ConfigResult& c);

// The models, p in the order of the names.
double eq7_centric_velocity(const std::vector<double>& p, double xhat);     // alpha1, alpha2, nu
double eq8_eccentric_velocity(const std::vector<double>& p, double xbar);   // alpha, beta, gamma, mu
double eq9_alpha_of_s(const std::vector<double>& p, double s);              // a, b, c
double eq11_centric_solid_fraction(const std::vector<double>& p, double xhat);  // eta
double eq12_eccentric_solid_fraction(const std::vector<double>& p, double xbar);  // xi, C
double power_law_decrease(const std::vector<double>& p, double s);          // Eqs. 13, 14: c - d s^lambda
double beverloo_2d(const std::vector<double>& p, double D);                 // C, k: Q = C sqrt(g) (D - k)^(3/2)

// Each fit tests `published` (a parameter set in the fit's order; empty: none) against the
// same points and errors (FitResult::reference).
FitResult fit_eq7(const std::vector<const ConfigResult*>& centric, const std::vector<double>& published = {});
FitResult fit_eq11(const std::vector<const ConfigResult*>& centric, const std::vector<double>& published = {});
FitResult fit_eq8(const std::vector<const ConfigResult*>& same_s, const std::string& name, const std::vector<double>& published = {});
FitResult fit_eq12(const std::vector<const ConfigResult*>& same_s, const std::string& name, const std::vector<double>& published = {});
FitResult fit_beverloo(const std::vector<const ConfigResult*>& centric);
// Eq. (10): mu(s) = nu - A exp(-B s), with nu from Eq. (7) held fixed.
FitResult fit_eq10(const std::vector<double>& s, const std::vector<double>& mu, const std::vector<double>& mu_err, double nu,
                   const Conventions& conv = {}, const std::vector<double>& published = {});

// Eqs. (13) and (14), c - d s^lambda, with lambda held at each value of a grid (0.05 to 10,
// logarithmic): c and d are then a linear least-squares fit, so chi^2(lambda) is exact, without
// a start or a local minimum. A flat chi^2(lambda) says that the data determine neither lambda
// nor d; the constant (d = 0) is the comparison.
struct LambdaProfile {
  std::vector<double> lambda, chi2, c, d;
  double constant = NAN, constant_error = NAN, constant_chi2 = NAN;  // error scaled up by chi2/dof when above 1
  int points = 0;
  nlohmann::json to_json() const;
};
LambdaProfile power_law_lambda_profile(const std::vector<double>& s, const std::vector<double>& y, const std::vector<double>& sigma);

// The published values (Bhateja & Jain 2021, Eqs. 7-14), by the paper's names.
struct Published {
  std::string name, equation;
  double value;
  double half_unit;  // half a unit of the last digit quoted: the value is known to +- this
};
const std::vector<Published>& published_values();
// The published values of the named parameters, in that order.
std::vector<double> published(const std::vector<std::string>& names);
// The published profile parameters at one s: Eq. (8)'s (alpha, beta, gamma, mu) from Eqs. (9)
// and (10) and the means of beta and gamma; Eq. (12)'s (xi, C) from Eqs. (13) and (14), or the
// published s = 0 values.
std::vector<double> published_eq8_at(double s);
std::vector<double> published_eq12_at(double s);

}  // namespace silo
