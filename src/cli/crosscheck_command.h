#pragma once
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace silo::cli {

// silo crosscheck: the scenario on two backends (or one backend with a variant), compared
// statistically (src/verify/crosscheck.h, member_test.h). Exit 0 when they agree, 4 when they
// do not, 6 when the comparison is too weak to tell (too few members, or a --detect effect
// below what it can detect).
struct CrosscheckOptions {
  std::string file, out, backends = "native,box2d";
  std::vector<std::string> sets, second_sets;
  int threads = 0;
  bool paired = false;              // the same seeds on both sides, paired statistics
  std::vector<std::string> detect;  // "Q=2%", "vy=2%", "phi=1%": effects the comparison must be able to see
};

CLI::App* add_crosscheck_command(CLI::App& app, CrosscheckOptions& o);
int crosscheck_command(const CrosscheckOptions& o);

}  // namespace silo::cli
