#pragma once
// run.json: what a results folder was made by, enough to rebuild the run (silo run --resume) or
// to refuse mixing two different runs in one folder.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/core/atomic_file.h"
#include "src/sim/scenario.h"
#include "version.h"

namespace silo {

struct RunRecord {
  std::string scenario_file, scenario_text, backend;
  std::vector<std::string> overrides;

  nlohmann::json to_json() const {
    return {{"scenario_file", scenario_file}, {"scenario_text", scenario_text}, {"overrides", overrides},
            {"backend", backend}, {"program", "silo-dem"}, {"git", kGitDescribe}};
  }
  // DIR/run.json, atomically.
  void write(const std::string& dir) const {
    write_file_atomically((std::filesystem::path(dir) / "run.json").string(), to_json().dump(2) + "\n");
  }
  static RunRecord read(const std::string& dir) {
    const std::string path = (std::filesystem::path(dir) / "run.json").string();
    std::ifstream in(path);
    if (!in) throw ScenarioError("--resume " + dir + ": no run.json there (not a results folder of silo run)");
    try {
      const auto j = nlohmann::json::parse(in);
      return {j.at("scenario_file"), j.at("scenario_text"), j.at("backend"), j.at("overrides")};
    } catch (const std::exception& e) {
      throw ScenarioError(path + ": unreadable (" + std::string(e.what()) + ")");
    }
  }
};

}  // namespace silo
