#include "src/cli/common.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>
#include <vector>
#include "src/core/console.h"
#include "src/core/edit_distance.h"

namespace silo::cli {
namespace {

std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}

}  // namespace

void catch_stop_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

const std::atomic<bool>& stop_flag() { return g_stop; }

void reset_stop() {
  g_stop.store(false);
  g_signal = 0;
}

void request_stop() { g_stop.store(true); }

int stop_exit_code(int rc) { return rc == 130 && g_signal == SIGTERM ? 143 : rc; }

CLI::Validator in_range(double lo, double hi) {
  std::ostringstream name;
  name << "in [" << lo << ", " << hi << "]";
  return CLI::Validator(
      [lo, hi, what = name.str()](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(x >= lo && x <= hi)) return "must be " + what + ", got " + v;
        return "";
      },
      name.str());
}

CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(x > 0) || !std::isfinite(x)) return "must be a number > 0, got " + v;
        return "";
      },
      "> 0");
}

CLI::Validator thread_count() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (end == v.c_str() || *end != '\0' || n < 1 || n > 4096) return "must be a whole number in [1, 4096], got " + v;
        const unsigned cores = std::thread::hardware_concurrency();
        if (cores > 0 && static_cast<unsigned long>(n) > 4ul * cores)
          console::warning("--threads %ld is more than 4x this machine's %u cores: they will share them\n", n,
                       cores);
        return "";
      },
      "THREADS");
}

std::string installed_data_folder() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "silo-dem";
  return std::filesystem::is_directory(share / "scenarios", ec) ? share.string() : "";
}

namespace {
std::vector<std::string>& found_installed() {
  static std::vector<std::string> notes;
  return notes;
}
}  // namespace

void say_which_installed_scenarios() {
  for (const auto& n : found_installed()) console::progress("%s\n", n.c_str());
}

CLI::Validator installed_scenario() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (path.empty() || fs::exists(path, ec) || fs::path(path).is_absolute()) return "";
        const std::string share = installed_data_folder();
        if (share.empty()) return "";
        for (const fs::path& candidate : {fs::path(share) / path, fs::path(share) / "scenarios" / path})
          if (fs::is_regular_file(candidate, ec)) {
            found_installed().push_back(path + ": not here; using the installed " + candidate.string());
            path = candidate.string();
            return "";
          }
        return "";  // the command then names the missing file
      },
      "");
}

void add_quiet_flag(CLI::App* command) {
  const bool writes_a_folder = command->get_name() != "validate";
  command->add_flag_callback("-q,--quiet", [] { console::set_quiet(true); },
                             writes_a_folder ? "print nothing but errors (run.log in the results folder still records everything)"
                                             : "print nothing but errors");
}

namespace {

std::string nearest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t d = std::string::npos;
  for (const auto& n : names)
    if (edit_distance(word, n) < d) d = edit_distance(word, n), best = n;
  return d <= std::max<std::size_t>(2, word.size() / 3) ? best : "";
}

}  // namespace

std::string usage_hint(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> subcommands;
  for (const auto* s : app.get_subcommands([](const CLI::App*) { return true; })) subcommands.push_back(s->get_name());
  const CLI::App* chosen = nullptr;
  for (const auto* s : app.get_subcommands([](const CLI::App*) { return true; }))
    if (s->parsed()) chosen = s;
  if (!chosen) {
    for (int k = 1; k < argc; ++k) {
      const std::string a = argv[k];
      if (a.empty() || a[0] == '-') continue;
      const std::string near = nearest(a, subcommands);
      return "unknown subcommand '" + a + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
             "; silo --help lists them";
    }
    return "";
  }
  std::vector<std::string> options;
  for (const auto* o : chosen->get_options())
    for (const auto& l : o->get_lnames()) options.push_back("--" + l);
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind("--", 0) != 0) continue;
    const std::string name = a.substr(0, a.find('='));
    if (std::find(options.begin(), options.end(), name) != options.end()) continue;
    const std::string near = nearest(name, options);
    return "silo " + chosen->get_name() + ": unknown option '" + name + "'" +
           (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; silo " + chosen->get_name() + " --help lists them";
  }
  return "";
}

std::string read_text(const std::string& path) { return read_input_file(path, "scenario file"); }

void print_warnings(const Scenario& s) {
  for (const auto& w : s.warnings) console::warning("%s\n", w.c_str());
}

}  // namespace silo::cli
