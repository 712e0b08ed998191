// The paper's fits recover known parameters from synthetic noisy profiles within their reported
// errors (and those errors are honest: about 68% of repeated fits land within one error); the
// scalings follow the paper (phi0 interpolated at the centre for odd D, the wall bins left out at
// s = 0); and the collapse metric tells a collapsing family from one that does not collapse.
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include <doctest/doctest.h>

#include "src/analysis/analysis.h"
#include "src/analysis/collapse.h"
#include "src/analysis/fit.h"
#include "src/analysis/paper_fits.h"
#include "src/core/random.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// A synthetic outlet profile over the whole silo width: bins of width 1 from the left corner,
// vbar and phibar given by the models, noise of the given standard errors.
ConfigResult synthetic(double D, double s, const std::vector<double>& vel, const std::vector<double>& sf, double phi0,
                       double sigma_v, double sigma_phi, Rng& rng) {
  ConfigResult c;
  c.D = D, c.W = 40, c.s = s, c.e = (c.W - D) / 2 - s;
  c.label = "synthetic";
  const double left = c.e - D / 2;
  for (double x = left - std::floor((left + 20) / 1); x <= 20 + 1e-9; x += 1) {
    ProfileRow r;
    r.x = x, r.xhat = 2 * (x - c.e) / D, r.samples = 100;
    const double vbar = std::fabs(r.xhat) <= 1 ? eq8_eccentric_velocity(vel, r.xhat) : 0;
    const double phibar = std::fabs(r.xhat) < 1 ? eq12_eccentric_solid_fraction(sf, r.xhat) : 0.5;
    r.vy = -(vbar + sigma_v * rng.normal()) * std::sqrt(D);
    r.vy_stderr = sigma_v * std::sqrt(D);
    r.phi = phi0 * (phibar + sigma_phi * rng.normal());
    r.phi_stderr = phi0 * sigma_phi;
    c.profile.push_back(r);
  }
  return c;
}

std::vector<const ConfigResult*> pointers(const std::vector<ConfigResult>& v) {
  std::vector<const ConfigResult*> p;
  for (const auto& c : v) p.push_back(&c);
  return p;
}

void check_recovered(const FitResult& f, const std::string& p, double truth) {
  INFO(f.name << " " << p << " = " << f.at(p) << " +- " << f.error_of(p) << ", true " << truth);
  CHECK(f.converged);
  CHECK(std::fabs(f.at(p) - truth) < 3 * f.error_of(p));
  CHECK(f.error_of(p) > 0);
}

}  // namespace

TEST_CASE("eq7_and_eq11_recover_the_centric_parameters_from_noisy_profiles") {
  Rng rng(11);
  std::vector<ConfigResult> centric;
  // Eq. (7) is Eq. (8) with alpha = 0; Eq. (11) is Eq. (12) with C = 0.
  for (double D = 9; D <= 14; D += 1)
    centric.push_back(synthetic(D, (40 - D) / 2, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.01, 0.005, rng));
  const FitResult f7 = fit_eq7(pointers(centric));
  check_recovered(f7, "alpha1", 1.88);
  check_recovered(f7, "alpha2", 0.98);
  check_recovered(f7, "nu", 0.49);
  CHECK(f7.chi2_per_dof == doctest::Approx(1).epsilon(0.4));
  CHECK(f7.r2 > 0.99);
  const FitResult f11 = fit_eq11(pointers(centric));
  check_recovered(f11, "eta", 0.083);
}

TEST_CASE("eq8_and_eq12_recover_the_eccentric_parameters_and_leave_out_the_wall_bins_at_s0") {
  Rng rng(12);
  for (double s : {0.0, 3.0}) {
    std::vector<ConfigResult> family;
    for (double D = 9; D <= 14; D += 1)
      family.push_back(synthetic(D, s, {0.3, 1.86, 0.98, 0.35}, {0.09, -0.04}, 0.8, 0.01, 0.005, rng));
    if (s == 0) {
      // A wall bin spoiled on purpose: at s = 0 the fit must not see it.
      for (auto& c : family)
        for (auto& r : c.profile)
          if (r.x >= 19) r.vy *= 3, r.phi *= 3;
      for (const auto& c : family)
        for (double x : scaled_velocity(c).x) CHECK(x * c.D / 2 + c.e < 19 - 1e-9);
    }
    const FitResult f8 = fit_eq8(pointers(family), "Eq. (8)");
    for (auto [p, v] : {std::pair{"alpha", 0.3}, {"beta", 1.86}, {"gamma", 0.98}, {"mu", 0.35}}) check_recovered(f8, p, v);
    const FitResult f12 = fit_eq12(pointers(family), "Eq. (12)");
    check_recovered(f12, "xi", 0.09);
    check_recovered(f12, "C", -0.04);
  }
}

TEST_CASE("the_s0_wall_rule_leaves_out_the_bins_up_to_1d_or_only_those_nearer") {
  Rng rng(21);
  ConfigResult c = synthetic(10, 0, {0.3, 1.86, 0.98, 0.35}, {0.09, -0.04}, 0.8, 0.01, 0.005, rng);
  auto largest_x = [](const ConfigResult& k) {
    double m = -1e9;
    for (double xb : scaled_velocity(k).x) m = std::max(m, xb * k.D / 2 + k.e);
    return m;
  };
  CHECK(largest_x(c) == doctest::Approx(18));  // the paper's: the bins at 20 and 19 left out
  c.conventions.wall_rule = Conventions::WallRule::nearer_than_1d;
  CHECK(largest_x(c) == doctest::Approx(19));  // the bin centred 1 d from the wall kept
  c.s = 3, c.e = (c.W - c.D) / 2 - 3;          // away from the wall nothing is left out
  for (auto rule : {Conventions::WallRule::up_to_1d, Conventions::WallRule::nearer_than_1d}) {
    c.conventions.wall_rule = rule;
    CHECK(scaled_velocity(c).x.size() == 11);
  }
}

TEST_CASE("the_covariance_is_not_shrunk_below_the_error_bars_and_an_unweighted_fit_scales_by_its_residuals") {
  Rng rng(22);
  std::vector<ConfigResult> centric;
  // Error bars 10x the noise: chi2/dof ~ 0.01.
  for (double D = 9; D <= 14; D += 1) {
    centric.push_back(synthetic(D, (40 - D) / 2, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.001, 0.0005, rng));
    for (auto& r : centric.back().profile) r.vy_stderr *= 10;
  }
  const FitResult kept = fit_eq7(pointers(centric));
  for (auto& c : centric) c.conventions.shrink_covariance = true;
  const FitResult shrunk = fit_eq7(pointers(centric));
  INFO("chi2/dof " << kept.chi2_per_dof << ", nu error " << kept.error_of("nu") << " against " << shrunk.error_of("nu"));
  CHECK(kept.chi2_per_dof < 0.05);
  CHECK(kept.error_of("nu") == doctest::Approx(shrunk.error_of("nu") / std::sqrt(kept.chi2_per_dof)).epsilon(1e-6));
  for (auto& c : centric) c.conventions.weights = Conventions::Weights::unweighted;
  const FitResult unweighted = fit_eq7(pointers(centric));
  // No error bars: the scatter sets the errors, near the shrunk weighted ones (noise 0.001).
  check_recovered(unweighted, "nu", 0.49);
  CHECK(unweighted.error_of("nu") < kept.error_of("nu"));
}

TEST_CASE("phi0s_error_widens_the_solid_fraction_parameters_and_is_reported") {
  Rng rng(23);
  std::vector<ConfigResult> centric;
  for (double D = 9; D <= 14; D += 1) {
    centric.push_back(synthetic(D, (40 - D) / 2, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.01, 0.005, rng));
    centric.back().phi0_stderr = 0.004;  // phi0 0.8 +- 0.5%: every phibar of the configuration moves with it
  }
  for (auto& c : centric) c.conventions.phi0_error = false;
  const FitResult exact = fit_eq11(pointers(centric));
  for (auto& c : centric) c.conventions.phi0_error = true;
  const FitResult carried = fit_eq11(pointers(centric));
  INFO("eta " << exact.error_of("eta") << " -> " << carried.error_of("eta"));
  CHECK(carried.at("eta") == exact.at("eta"));
  REQUIRE(carried.error_from_phi0.size() == 1);
  CHECK(carried.error_from_phi0[0] > 0);
  CHECK(carried.error_of("eta") == doctest::Approx(std::hypot(exact.error_of("eta"), carried.error_from_phi0[0])));
}

TEST_CASE("the_fits_across_s_and_beverloo_recover_their_parameters") {
  Rng rng(13);
  std::vector<double> s, alpha, mu, C, xi, err_a, err_m, err_c, err_x;
  for (int k = 0; k <= 12; ++k) {
    s.push_back(k);
    alpha.push_back(eq9_alpha_of_s({0.42, 1.07, 0.046}, k) + 0.002 * rng.normal()), err_a.push_back(0.002);
    mu.push_back(0.49 - 0.17 * std::exp(-0.59 * k) + 0.003 * rng.normal()), err_m.push_back(0.003);
  }
  for (int k = 1; k <= 12; ++k) {
    C.push_back(power_law_decrease({0.025, 0.0005, 1.5}, k) + 0.0002 * rng.normal()), err_c.push_back(0.0002);
    xi.push_back(power_law_decrease({0.17, 0.053, 0.2}, k) + 0.0005 * rng.normal()), err_x.push_back(0.0005);
  }
  const FitResult f9 = fit({"Eq. (9)", {"a", "b", "c"}, {0.4, 1, 0.05}, eq9_alpha_of_s, s, alpha, err_a});
  check_recovered(f9, "a", 0.42), check_recovered(f9, "b", 1.07), check_recovered(f9, "c", 0.046);
  const FitResult f10 = fit_eq10(s, mu, err_m, 0.49);
  check_recovered(f10, "A", 0.17), check_recovered(f10, "B", 0.59);
  const std::vector<double> s1(s.begin() + 1, s.end());
  const FitResult f13 = fit({"Eq. (13)", {"c1", "d1", "lambda1"}, {0.02, 0.001, 1.3}, power_law_decrease, s1, C, err_c});
  check_recovered(f13, "c1", 0.025), check_recovered(f13, "d1", 0.0005), check_recovered(f13, "lambda1", 1.5);
  const FitResult f14 = fit({"Eq. (14)", {"c2", "d2", "lambda2"}, {0.15, 0.05, 0.3}, power_law_decrease, s1, xi, err_x});
  check_recovered(f14, "c2", 0.17), check_recovered(f14, "d2", 0.053), check_recovered(f14, "lambda2", 0.2);

  std::vector<ConfigResult> centric;
  for (double D = 9; D <= 14; D += 1) {
    ConfigResult c;
    c.D = D;
    c.rate.mean = beverloo_2d({1.1, 1.4}, D) * (1 + 0.01 * rng.normal());
    c.rate.stderr_ = 0.01 * beverloo_2d({1.1, 1.4}, D);
    centric.push_back(c);
  }
  const FitResult fb = fit_beverloo(pointers(centric));
  check_recovered(fb, "C", 1.1), check_recovered(fb, "k", 1.4);
}

TEST_CASE("fit_errors_are_honest_about_68_percent_of_fits_fall_within_one_error") {
  Rng rng(14);
  int within = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::vector<ConfigResult> centric;
    for (double D : {10.0, 12.0})
      centric.push_back(synthetic(D, (40 - D) / 2, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.02, 0.01, rng));
    const FitResult f = fit_eq7(pointers(centric));
    if (std::fabs(f.at("nu") - 0.49) < f.error_of("nu")) ++within;
  }
  const double fraction = static_cast<double>(within) / trials;
  INFO("fraction within one error: " << fraction);
  CHECK(fraction > 0.58);  // binomial(200, 0.683): 0.683 +- 0.033, so 3 sigma each side
  CHECK(fraction < 0.78);
}

TEST_CASE("the_test_of_a_published_set_rejects_the_truth_at_its_rate_and_a_shifted_set_always") {
  // Profiles drawn from (1.88, 0.98, 0.49): the true set as reference has p uniform, so z > 2
  // about 4.6% of the time; a set with nu off by 0.05 (about 5 of its errors here) is rejected.
  Rng rng(15);
  int true_rejected = 0, shifted_rejected = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::vector<ConfigResult> centric;
    for (double D : {10.0, 12.0})
      centric.push_back(synthetic(D, (40 - D) / 2, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.02, 0.01, rng));
    const FitResult truth = fit_eq7(pointers(centric), {1.88, 0.98, 0.49});
    const FitResult shifted = fit_eq7(pointers(centric), {1.88, 0.98, 0.44});
    REQUIRE(truth.reference.value.size() == 3);
    CHECK(truth.reference.delta_chi2 >= -1e-9);  // the fit's minimum is no worse than any fixed set
    if (truth.reference.z > 2) ++true_rejected;
    if (shifted.reference.z > 3) ++shifted_rejected;
  }
  INFO("true set rejected at z > 2: " << true_rejected << ", shifted at z > 3: " << shifted_rejected << " of " << trials);
  CHECK(true_rejected <= 20);  // binomial(200, 0.0455): 9.1 +- 2.9
  CHECK(true_rejected >= 1);
  CHECK(shifted_rejected >= 190);
  // Without a reference there is no test, and the JSON says nothing of one.
  std::vector<ConfigResult> centric{synthetic(10, 15, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.02, 0.01, rng)};
  CHECK(fit_eq7(pointers(centric)).reference.value.empty());
  CHECK_FALSE(fit_eq7(pointers(centric)).to_json().contains("reference"));
  CHECK(fit_eq7(pointers(centric), {1.88, 0.98, 0.49}).to_json()["reference"]["parameters"]["nu"] == 0.49);
}

TEST_CASE("the_published_profile_at_s_follows_eqs_9_10_13_and_14") {
  const auto v = published_eq8_at(2);
  CHECK(v[0] == doctest::Approx(0.42 / (1 + 1.07 * 2) * std::exp(-0.046 * 2)));
  CHECK(v[1] == 1.86);
  CHECK(v[2] == 0.98);
  CHECK(v[3] == doctest::Approx(0.49 - 0.17 * std::exp(-0.59 * 2)));
  const auto p1 = published_eq12_at(4), p0 = published_eq12_at(0);
  CHECK(p1[0] == doctest::Approx(0.17 - 0.053 * std::pow(4.0, 0.2)));
  CHECK(p1[1] == doctest::Approx(0.025 - 0.0005 * 8));
  CHECK(p0[0] == 0.089);
  CHECK(p0[1] == -0.0425);
}

TEST_CASE("the_lambda_profile_finds_a_power_law_and_stays_flat_on_a_constant") {
  // xi = 0.17 - 0.053 s^0.2 (the published Eq. 14) at s = 1..12 with errors 0.001: the profile's
  // lowest chi2 sits near lambda = 0.2, far below the constant's. The same s with a constant
  // and errors 0.01: chi2 hardly changes over lambda, and the constant is as good as any.
  Rng rng(16);
  std::vector<double> s, y, flat, sigma(12, 0.001), wide(12, 0.01);
  for (int k = 1; k <= 12; ++k) {
    s.push_back(k);
    y.push_back(0.17 - 0.053 * std::pow(k, 0.2) + 0.001 * rng.normal());
    flat.push_back(0.083 + 0.01 * rng.normal());
  }
  const LambdaProfile p = power_law_lambda_profile(s, y, sigma);
  REQUIRE(p.lambda.size() == 21);
  const auto lo = std::min_element(p.chi2.begin(), p.chi2.end()) - p.chi2.begin();
  INFO("lowest chi2 " << p.chi2[lo] << " at lambda " << p.lambda[lo] << ", constant " << p.constant_chi2);
  CHECK(p.lambda[lo] > 0.1);
  CHECK(p.lambda[lo] < 0.4);
  CHECK(p.chi2[lo] < 30);                 // 10 degrees of freedom
  CHECK(p.constant_chi2 > 10 * p.chi2[lo]);
  const LambdaProfile q = power_law_lambda_profile(s, flat, wide);
  const auto [qlo, qhi] = std::minmax_element(q.chi2.begin(), q.chi2.end());
  CHECK(*qhi - *qlo < 4);
  CHECK(q.constant_chi2 - *qlo < 6);
  CHECK(q.constant == doctest::Approx(0.083).epsilon(0.1));
  CHECK(q.constant_error >= 0.01 / std::sqrt(12.0) * 0.999);  // never below the error bars' own
  CHECK(q.constant_error < 0.01);
  CHECK(std::fabs(q.constant - 0.083) < 3 * q.constant_error);
}

TEST_CASE("phi0_is_interpolated_at_the_centre_when_no_bin_sits_on_it") {
  Rng rng(15);
  // D = 9: bins at xhat = +-1/9, +-3/9, ...; a linear phi makes the interpolation exact.
  ConfigResult c = synthetic(9, 15.5, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.01, 0.0, rng);
  for (auto& r : c.profile) r.phi = 0.7 + 0.01 * r.xhat;
  CHECK(centre_solid_fraction(c) == doctest::Approx(0.7).epsilon(1e-12));
}

TEST_CASE("eq7_per_width_shows_a_drift_of_nu_with_D_that_the_joint_fit_averages_away") {
  Rng rng(17);
  std::vector<FamilyMember> members;
  for (double D = 9; D <= 14; D += 1) {
    const double nu = 0.40 + 0.03 * (D - 9);  // the profile's shape changes with D
    ConfigResult c = synthetic(D, (40 - D) / 2, {0, 1.88, 0.98, nu}, {0.083, 0}, 0.8, 0.005, 0.005, rng);
    c.label = "D" + std::to_string(static_cast<int>(D)) + "_e0";
    c.rate = {10 * D, 0.1};
    members.push_back({c, 'e', 0.0});
  }
  const nlohmann::json fits = analyze(members);
  const nlohmann::json& per = fits["fits"]["eq7_per_width"];
  REQUIRE(per.size() == 6);
  for (double D = 9; D <= 14; D += 1) {
    char key[16];
    std::snprintf(key, sizeof key, "D=%g", D);
    const nlohmann::json& nu = per[key]["parameters"]["nu"];
    INFO(key << ": nu " << nu["value"] << " +- " << nu["error"]);
    CHECK(std::fabs(nu["value"].get<double>() - (0.40 + 0.03 * (D - 9))) < 3 * nu["error"].get<double>());
  }
  // The joint fit gives one nu between the widths' and a chi^2 that says it fits none of them.
  CHECK(fits["fits"]["eq7"]["chi2_per_dof"].get<double>() > 3);
  CHECK(analysis_report(fits).find("Eq. (7) for each outlet width alone") != std::string::npos);
}

TEST_CASE("eq8_near_the_centre_finds_the_shape_not_the_local_minimum_with_gamma_above_1") {
  // The shipped study's six widths at s = 12: alpha ~ 0, so gamma and mu carry the shape. From
  // the start (0.1, 1.9, 0.95, 0.45) alone the fit ends at gamma = 1.10, mu = 0.38, chi2/dof 92,
  // the profile pinned to 0 before the corners; the lowest of several starts is the shape.
  std::vector<const ConfigResult*> s12;
  const std::vector<FamilyMember> shipped = read_results(std::string(SILO_SOURCE_DIR) + "/docs/reproduction/study");
  for (const auto& m : shipped)
    if (m.by == 's' && m.value == 12) s12.push_back(&m.result);
  REQUIRE(s12.size() == 6);
  const FitResult f8 = fit_eq8(s12, "Eq. (8), s=12");
  INFO("gamma " << f8.at("gamma") << ", mu " << f8.at("mu") << ", chi2/dof " << f8.chi2_per_dof);
  CHECK(f8.converged);
  CHECK(f8.at("gamma") < 1);
  CHECK(f8.chi2_per_dof < 10);
}

TEST_CASE("the_collapse_metric_ranks_a_collapsing_family_above_a_non_collapsing_one") {
  Rng rng(16);
  auto family = [&](bool collapsing) {
    std::vector<Curve> curves;
    for (double D = 9; D <= 14; D += 1) {
      Curve c;
      const double nu = collapsing ? 0.49 : 0.3 + 0.05 * (D - 9);  // the shape changes with D
      for (double x = -1; x <= 1 + 1e-9; x += 2 / D) {
        c.x.push_back(x);
        c.y.push_back(eq7_centric_velocity({1.88, 0.98, nu}, x) + 0.01 * rng.normal());
        c.sigma.push_back(0.01);
      }
      curves.push_back(c);
    }
    return collapse_score(curves, 0.8);
  };
  const CollapseScore good = family(true), bad = family(false);
  INFO("collapsing " << good.chi2_per_dof << ", not collapsing " << bad.chi2_per_dof);
  CHECK(good.chi2_per_dof < 1 + 3 * std::sqrt(2.0 / good.dof) + 0.5);  // noise, plus a little interpolation error
  CHECK(bad.chi2_per_dof > 10 * good.chi2_per_dof);
  CHECK(good.curves == 6);
}

TEST_CASE("corner_bins_left_out_are_the_bins_that_straddle_an_outlet_corner") {
  Rng rng(23);
  // Bins centred on the corners (xhat = +-1) straddle them; moved by half a bin, the corners fall
  // on bin edges and no bin straddles one.
  for (const double shift : {0.0, 0.5}) {
    ConfigResult c = synthetic(10, 15, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.01, 0.005, rng);
    for (auto& r : c.profile) r.x += shift;
    const std::size_t kept = scaled_velocity(c).x.size(), kept_phi = scaled_solid_fraction(c).x.size();
    c.conventions.corner_bins = Conventions::CornerBins::drop;
    CAPTURE(shift);
    CHECK(scaled_velocity(c).x.size() == kept - (shift == 0 ? 2 : 0));
    CHECK(scaled_solid_fraction(c).x.size() == kept_phi);  // phi never uses |xhat| = 1
    for (double xb : scaled_velocity(c).x) CHECK(std::fabs(xb) < 1 - 1e-9);
  }
}

TEST_CASE("phi0_by_the_peak_reading_is_the_highest_bin_in_the_outlet") {
  Rng rng(29);
  ConfigResult c = synthetic(10, 15, {0, 1.88, 0.98, 0.49}, {0.083, 0}, 0.8, 0.01, 0.0, rng);
  for (auto& r : c.profile) r.phi = 0.7 - 0.01 * (r.xhat - 0.4) * (r.xhat - 0.4);  // highest at xhat = 0.4
  const double centre = centre_solid_fraction(c);
  c.conventions.phi0 = Conventions::Phi0::peak;
  CHECK(centre_solid_fraction(c) == doctest::Approx(0.7));  // the bin at x = 2, xhat = 0.4
  CHECK(centre_solid_fraction(c) > centre);
}

TEST_CASE("a_median_of_an_even_count_is_the_mean_of_the_middle_two") {
  CHECK(median({29.04, 7.3}) == doctest::Approx(18.17));
  CHECK(median({5.0, 1.0, 3.0}) == 3.0);
  CHECK(median({4.0, 1.0, 3.0, 2.0}) == 2.5);
  CHECK(std::isnan(median({})));
}

TEST_CASE("the_verdict_measures_the_distance_outside_the_published_rounding_interval_in_stat_and_sys") {
  // gamma 0.9832 lies inside [0.975, 0.985]: distance 0 however small its error; alpha2 0.9869
  // +- 0.0013 lies 0.0019 above 0.985: 1.5 errors, where the raw distance is 5.3; a systematic
  // spread of 0.0013 beside it divides that by sqrt(2).
  nlohmann::json fits = {{"configurations", 1}, {"git", "test"}, {"collapse", nlohmann::json::object()},
                         {"collapse_criterion", "c"},
                         {"parameters", {{"gamma", {{"value", 0.9832}, {"error", 0.00064}}},
                                         {"alpha2", {{"value", 0.9869}, {"error", 0.0013}}},
                                         {"nu", {{"value", 0.4568}, {"error", nullptr}}}}}};
  const std::string r = analysis_report(fits);
  auto row = [&](const std::string& name) {
    const auto at = r.find("| " + name + " |");
    REQUIRE(at != std::string::npos);
    return r.substr(at, r.find('\n', at) - at);
  };
  CHECK(row("gamma").find("| 0 | 0 | yes |") != std::string::npos);
  CHECK(row("alpha2").find("| 5.3 | 1.5 | 1.5 | yes |") != std::string::npos);
  CHECK(row("nu").find("undetermined") != std::string::npos);
  CHECK(r.find("distance <= 3") != std::string::npos);
  CHECK(r.find("**Not the paper's silo**") == std::string::npos);  // nothing said: no papers_silo record
  fits["papers_silo"] = {{"law", true}, {"size", false}};
  CHECK(analysis_report(fits).find("**The paper's law, not its size**") != std::string::npos);
  fits["papers_silo"] = {{"law", false}, {"size", false}};
  CHECK(analysis_report(fits).find("**Not the paper's silo**") != std::string::npos);
  fits.erase("papers_silo");
  // With the conventions' variants: a reading that moves alpha2 by 0.0013 is its systematic spread.
  nlohmann::json shifted = fits;
  shifted["parameters"]["alpha2"]["value"] = 0.9869 + 0.0013;
  ConventionVariant reading{"corner bins left out", Conventions{}, "corner bins"};
  ConventionVariant other{"covariance shrunk", Conventions{}, ""};  // an error convention: no spread
  nlohmann::json far = fits;
  far["parameters"]["alpha2"]["value"] = 2.0;
  add_systematics(fits, {{reading, shifted}, {other, far}});
  CHECK(fits["parameters"]["alpha2"]["systematic"]["value"].get<double>() == doctest::Approx(0.0013));
  CHECK(row("alpha2").find("| 5.3 | 1.5 |") != std::string::npos);  // the old report
  const std::string with_sys = analysis_report(fits);
  const auto at = with_sys.find("| alpha2 |");
  CHECK(with_sys.substr(at, with_sys.find('\n', at) - at).find("| 0.0013 | 5.3 | 1.5 | 1 | yes |") != std::string::npos);
}

TEST_CASE("a_published_set_is_tested_with_the_error_bars_as_they_are_and_scaled_by_a_misfit") {
  // A straight line through a parabola: chi2/dof far above 1. The unscaled Delta chi2 takes the
  // error bars as they are; the scaled one divides by chi2/dof, and its z is the smaller.
  FitProblem f{"line", {"c", "m"}, {0, 1}, [](const std::vector<double>& p, double x) { return p[0] + p[1] * x; }, {}, {}, {}};
  for (int k = 0; k <= 20; ++k) f.x.push_back(k / 10.0), f.y.push_back(k * k / 100.0), f.sigma.push_back(0.01);
  f.covariance = CovarianceScaling::up_only;
  f.reference = {-0.2, 2.05};
  const FitResult r = fit(f);
  REQUIRE(r.chi2_per_dof > 10);
  CHECK(r.reference.delta_chi2 == doctest::Approx(r.reference.delta_chi2_scaled * r.chi2_per_dof));
  CHECK(r.reference.z_unscaled > r.reference.z);
  CHECK(r.to_json()["reference"].contains("z_unscaled"));
}

TEST_CASE("the_error_of_beta_and_gamma_a_mean_over_s_holds_their_scatter_over_s") {
  // On the shipped study: the per-s values of Eq. (8) scatter more than their own errors say,
  // and the mean's error is their standard error, not sqrt(sum sigma^2) / n.
  const nlohmann::json fits = read_json_file(std::string(SILO_SOURCE_DIR) + "/docs/reproduction/study/fits.json");
  for (const char* p : {"beta", "gamma"}) {
    std::vector<double> v, e;
    for (const auto& [s, f] : fits["fits"]["per_s"].items())
      v.push_back(f["eq8"]["parameters"][p]["value"].get<double>()), e.push_back(f["eq8"]["parameters"][p]["error"].get<double>());
    const double n = static_cast<double>(v.size());
    double m = 0, ss = 0, var = 0;
    for (double x : v) m += x / n;
    for (std::size_t i = 0; i < v.size(); ++i) ss += (v[i] - m) * (v[i] - m), var += e[i] * e[i];
    const double scatter = std::sqrt(ss / (n - 1) / n), propagated = std::sqrt(var) / n;
    CAPTURE(p);
    CHECK(fits["parameters"][p]["value"].get<double>() == doctest::Approx(m).epsilon(1e-12));
    CHECK(fits["parameters"][p]["error"].get<double>() == doctest::Approx(std::max(scatter, propagated)).epsilon(1e-12));
    CHECK(scatter > 2 * propagated);  // the study's case: the scatter dominates
  }
}

TEST_CASE("eq7_refitted_from_profile_csvs_own_errors_gets_the_fits_chi2") {
  // A user who refits the shipped centric profiles from profile.csv alone (no member files) uses
  // its primary error columns; they are the fits' errors, so chi^2 comes out as fits.json's.
  namespace fs = std::filesystem;
  const fs::path study = fs::path(SILO_SOURCE_DIR) / "docs/reproduction/study";
  const nlohmann::json fits = read_json_file((study / "fits.json").string());
  const fs::path tmp = fs::temp_directory_path() / ("silo_refit_" + std::to_string(::getpid()));
  std::vector<ConfigResult> centric;
  for (const int D : {9, 10, 11, 12, 13, 14}) {
    const std::string name = "D" + std::to_string(D) + "_e0";
    fs::create_directories(tmp / name);
    for (const char* f : {"profile.csv", "summary.json"})
      fs::copy_file(study / name / f, tmp / name / f, fs::copy_options::overwrite_existing);
    centric.push_back(read_config_result((tmp / name).string(), name));
  }
  fs::remove_all(tmp);
  const FitResult f = fit_eq7(pointers(centric));
  const double shipped = fits["fits"]["eq7"]["chi2"].get<double>();
  CAPTURE(f.chi2);
  CAPTURE(shipped);
  CHECK(std::fabs(f.chi2 / shipped - 1) < 0.2);
  CHECK(f.at("nu") == doctest::Approx(fits["parameters"]["nu"]["value"].get<double>()).epsilon(0.01));
}

TEST_SUITE_END();
