#pragma once
// silo study accuracy SCENARIO [--members M] [--only GROUPS] [--out DIR] [--threads T]:
// the accuracy-against-cost study of src/accuracy_study.h. Writes DIR/accuracy.csv, accuracy.md
// (the tables of docs/ACCURACY.md) and accuracy.json (with what produced it); prints the tables.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace silo::cli {

struct StudyCommandOptions {
  std::string kind, file, out;
  std::vector<std::string> sets, only;
  int threads = 0;
  bool plan = false;
};

CLI::App* add_study_command(CLI::App& app, StudyCommandOptions& o);
int study_command(const StudyCommandOptions& o);

}  // namespace silo::cli
