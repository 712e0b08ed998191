#pragma once
// silo verify SCENE: the oblique impact of one grain on a wall over the angle of incidence,
// DEM against the analytic answer (src/verify/impact_theory.h); a table and a figure.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace silo::cli {

struct VerifyOptions {
  std::string file, backend = "native", out;
  std::vector<std::string> sets;
  double step = 5;  // degrees
};

CLI::App* add_verify_command(CLI::App& app, VerifyOptions& o);
int verify_command(const VerifyOptions& o);

}  // namespace silo::cli
