#pragma once
// silo analyze DIR: the paper's fits (Eqs. 7-14), Beverloo and the collapse metric over a sweep's
// folder (or one run's): DIR/fits.json and DIR/report.md. silo plot DIR: the figures, into
// DIR/figures (analyzing first when fits.json is missing). silo movie DIR: a run's VTK dump as
// DIR/movie.mp4 and DIR/last_frame.png. silo export DIR: DIR/export/profiles.csv and field_*.vti.
#include <string>

#include <CLI/CLI.hpp>

#include "src/analysis/conventions.h"
#include "src/report/movie.h"

namespace silo::cli {

struct AnalyzeOptions {
  std::string dir;
  Conventions conventions;  // the paper's reading unless an option says otherwise
  bool compare = false;
  bool print_report = true;  // false: write fits.json and report.md only (silo plot's own analysis)
};
CLI::App* add_analyze_command(CLI::App& app, AnalyzeOptions& o);
int analyze_command(const AnalyzeOptions& o);
CLI::App* add_plot_command(CLI::App& app, std::string& dir);
int plot_command(const std::string& dir);
CLI::App* add_export_command(CLI::App& app, std::string& dir);
int export_command(const std::string& dir);

struct MovieCommandOptions {
  std::string dir;
  MovieOptions movie;
};
CLI::App* add_movie_command(CLI::App& app, MovieCommandOptions& o);
int movie_command(const MovieCommandOptions& o);

}  // namespace silo::cli
