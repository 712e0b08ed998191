#pragma once
// silo analyze: the paper's fits, the Beverloo law and the collapse metric over the results of a
// sweep (or of a single run), written as fits.json and a Markdown report.
//
// A sweep folder holds sweep.json (written by silo sweep) naming each configuration's folder
// and the family it belongs to: eccentricity given by e, or by s. A single run's folder is one
// configuration of the e family.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/analysis/paper_fits.h"

namespace silo {

struct FamilyMember {
  ConfigResult result;
  char by = 'e';     // 'e' or 's': which family it was run for
  double value = 0;  // its e or s
};

// Reads DIR/sweep.json and every configuration it lists, or DIR as one run. Configurations
// without results yet are skipped and named in `missing`.
// Each profile is read as `conv` says (from the members' sums where DIR/<config>/members/ holds them).
std::vector<FamilyMember> read_results(const std::string& dir, std::vector<std::string>* missing = nullptr,
                                       const Conventions& conv = {});

// A JSON file; std::runtime_error naming the file when it is missing or malformed.
nlohmann::json read_json_file(const std::string& path);

// A results folder's profile.csv and summary.json.
ConfigResult read_config_result(const std::string& folder, const std::string& label, const Conventions& conv = {});

nlohmann::json analyze(const std::vector<FamilyMember>& members);
// Each parameter's systematic spread over the readings the paper leaves open: per reading the
// largest shift of its value under that reading's variants, added in quadrature (fits.json's
// parameters gain "systematic"). `variants` are convention_variants() with their fits.json.
void add_systematics(nlohmann::json& fits, const std::vector<std::pair<ConventionVariant, nlohmann::json>>& variants);
std::string analysis_report(const nlohmann::json& fits);
// The published parameters under each variant of the conventions (label, its fits.json), side by side.
std::string conventions_report(const std::vector<std::pair<ConventionVariant, nlohmann::json>>& variants);

}  // namespace silo
