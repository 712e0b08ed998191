#include "src/cli/common.h"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>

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

int stop_exit_code(int rc) { return rc == 130 && g_signal == SIGTERM ? 143 : rc; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

void print_warnings(const Scenario& s) {
  for (const auto& w : s.warnings) std::fprintf(stderr, "silo: warning: %s\n", w.c_str());
}

}  // namespace silo::cli
