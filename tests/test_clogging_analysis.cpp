// The clogging analysis (src/analysis/clogging_analysis.h) on synthetic avalanche sizes with
// known parameters: geometric sizes give back their mean, their exponential tail's scale and
// the clogging probability per grain; mean sizes that follow exp(C D^2) give back C and are
// preferred to a power law, and sizes that diverge as (D_c - D)^-gamma give back D_c and gamma
// and are preferred to the exponential.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include <doctest/doctest.h>

#include "src/analysis/clogging_analysis.h"
#include "src/report/figures.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

namespace {

// Geometric avalanche sizes: each grain through the outlet clogs it with probability p.
std::vector<double> geometric_sizes(double p, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::geometric_distribution<long> draw(p);
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(static_cast<double>(draw(rng)));
  return out;
}

}  // namespace

TEST_CASE("geometric_avalanche_sizes_give_back_their_mean_tail_and_clogging_probability") {
  const double p = 0.01, mean = (1 - p) / p;
  const SizeStatistics s = size_statistics(geometric_sizes(p, 4000, 7), {3, 3.2, 3.4});
  MESSAGE("mean ", s.mean, " +- ", s.mean_error, ", tail scale ", s.tail_scale, " +- ", s.tail_scale_error, " (", mean, ")");
  CHECK(std::fabs(s.mean - mean) < 3 * s.mean_error);
  CHECK(s.mean_error == doctest::Approx(mean / std::sqrt(4000.0)).epsilon(0.1));  // SD = sqrt(1 - p) / p
  CHECK(std::fabs(s.tail_scale - mean) < 3 * s.tail_scale_error);
  CHECK(s.tail_avalanches >= 2000);
  CHECK(std::fabs(s.clog_probability - p) < 3 * s.clog_probability_error);
  CHECK(s.mean_span == doctest::Approx(3.2));
}

TEST_CASE("mean_sizes_growing_as_exp_of_D_squared_give_back_C_and_prefer_the_exponential") {
  const std::vector<double> D = {3, 3.5, 4, 4.5, 5};
  std::vector<double> m, e;
  for (const double d : D) m.push_back(2 * std::exp(0.15 * d * d)), e.push_back(0.05 * m.back());
  const MeanSizeLaws exact = fit_mean_size(D, m, e);
  CHECK(exact.exponential.at("C") == doctest::Approx(0.15).epsilon(1e-6));
  CHECK(exact.preferred == "exponential");
  // From sampled sizes: 400 geometric avalanches a width, the mean each law asks for.
  std::vector<double> means, errors;
  for (std::size_t k = 0; k < D.size(); ++k) {
    const SizeStatistics s = size_statistics(geometric_sizes(1 / (m[k] + 1), 400, 11 + static_cast<unsigned>(k)));
    means.push_back(s.mean), errors.push_back(s.mean_error);
  }
  const MeanSizeLaws sampled = fit_mean_size(D, means, errors);
  MESSAGE("C = ", sampled.exponential.at("C"), " +- ", sampled.exponential.error_of("C"), " (0.15)");
  CHECK(std::fabs(sampled.exponential.at("C") - 0.15) < 3 * sampled.exponential.error_of("C"));
}

TEST_CASE("mean_sizes_diverging_at_a_critical_width_give_back_it_and_prefer_the_power_law") {
  const std::vector<double> D = {3, 3.5, 4, 4.5, 5, 5.5};
  std::vector<double> m, e;
  for (const double d : D) m.push_back(50 * std::pow(6 - d, -2)), e.push_back(0.05 * m.back());
  const MeanSizeLaws f = fit_mean_size(D, m, e);
  REQUIRE(f.power_law.converged);
  CHECK(f.power_law.at("D_c") == doctest::Approx(6).epsilon(1e-4));
  CHECK(f.power_law.at("gamma") == doctest::Approx(2).epsilon(1e-4));
  CHECK(f.preferred == "power_law");
  // Too few widths for either law: nothing preferred.
  CHECK(fit_mean_size({3, 4}, {10, 20}, {1, 2}).preferred.empty());
}

TEST_CASE("a_clogging_sweeps_folder_is_read_each_members_first_avalanche_left_out") {
  namespace fs = std::filesystem;
  const std::string dir = test::scratch_path("clogsweep");
  const std::vector<std::pair<std::string, double>> configs = {{"D3_e0", 3}, {"D4_e0", 4}};
  nlohmann::json sweep = {{"configurations", nlohmann::json::array()}};
  for (const auto& [folder, D] : configs) {
    fs::create_directories(dir + "/" + folder);
    nlohmann::json config = nlohmann::json::object();
    config["folder"] = folder;
    sweep["configurations"].push_back(config);
    std::ofstream(dir + "/" + folder + "/summary.json")
        << nlohmann::json{{"scenario", {{"silo", {{"outlet", {{"width", D}}}}}, {"clogging", {{"avalanches", 3}}}}}}.dump();
    // Two members of three avalanches; the first of each (1000 grains) is the filling's.
    std::ofstream csv(dir + "/" + folder + "/avalanches.csv");
    csv << "member,avalanche,start,duration,grains,pulses,arch_grains,arch_span,arch_apex\n";
    for (int m = 0; m < 2; ++m)
      for (int k = 0; k < 3; ++k) csv << m << ',' << k << ",0,1," << (k == 0 ? 1000 : D * (10 + m + k)) << ',' << 1 + k * m << ",5,3.5,2\n";
  }
  std::ofstream(dir + "/sweep.json") << sweep.dump();
  REQUIRE(is_clogging_results(dir));
  const nlohmann::json a = analyze_clogging(dir);
  REQUIRE(a["configurations"].size() == 2);
  CHECK(a["configurations"][0]["avalanches"] == 4);
  CHECK(a["configurations"][0]["mean_size"]["value"].get<double>() == doctest::Approx(3 * 12.0));  // 3 x (11, 12, 12, 13)
  CHECK(a["configurations"][1]["arch_span"]["value"].get<double>() == doctest::Approx(3.5));
  CHECK(a["configurations"][1]["pulses_per_avalanche"].get<double>() == doctest::Approx(1.75));  // 1, 1, 2, 3
  CHECK(a["mean_size_against_width"]["none"]["preferred"] == "");  // two widths: no law
  CHECK(clogging_report(a).find("| D4_e0 | 4 | none | 4 | 48 +-") != std::string::npos);
  // silo plot draws the size distributions and <s> against D from fits.json.
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    std::ofstream(dir + "/fits.json") << a.dump();
    const PlotResult r = plot_results(dir);
    CHECK(r.drawn.size() == 2);
    CHECK(fs::file_size(dir + "/figures/avalanche_sizes.png") > 1000);
    CHECK(fs::file_size(dir + "/figures/mean_size.png") > 1000);
  }
}

TEST_SUITE_END();
