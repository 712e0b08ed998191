#pragma once
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace silo::cli {

// silo crosscheck: the scenario on two backends (or one backend with a variant), compared
// statistically (src/verify/crosscheck.h). Exit 0 when they agree, 4 when they do not.
struct CrosscheckOptions {
  std::string file, out, backends = "native,box2d";
  std::vector<std::string> sets, second_sets;
  int threads = 0;
};

CLI::App* add_crosscheck_command(CLI::App& app, CrosscheckOptions& o);
int crosscheck_command(const CrosscheckOptions& o);

}  // namespace silo::cli
