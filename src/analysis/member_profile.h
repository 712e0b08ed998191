#pragma once
// A configuration's outlet profile rebuilt from its members' sums (DIR/members/*.json), read
// and weighted as the conventions say: each bin's value and standard error, and phi0 with its
// error. With no member files the profile.csv values stand.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/analysis/conventions.h"
#include "src/analysis/paper_fits.h"

namespace silo {

// Replaces c.profile's vy, phi and their errors, and sets c.phi0, c.phi0_stderr, c.errors.
void read_member_profile(const std::string& folder, ConfigResult& c, const Conventions& conv);

}  // namespace silo
