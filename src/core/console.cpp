#include "src/core/console.h"

#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace silo::console {
namespace {

struct State {
  std::mutex lock;
  bool quiet = false;
  std::string command_line;
  std::FILE* log = nullptr;
  std::string log_path;
  std::string before_log;  // printed before a log was opened
};

State& state() {
  static State s;
  return s;
}

std::string format_text(const char* format, std::va_list args) {
  std::va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  if (n <= 0) return {};
  std::vector<char> buf(static_cast<std::size_t>(n) + 1);
  std::vsnprintf(buf.data(), buf.size(), format, args);
  return std::string(buf.data(), static_cast<std::size_t>(n));
}

// A line always ends in a newline on stderr, whatever the caller wrote.
void emit(std::FILE* terminal, bool silenced, const std::string& prefix, std::string text) {
  if (terminal == stderr && (text.empty() || text.back() != '\n')) text += '\n';
  State& s = state();
  std::lock_guard<std::mutex> g(s.lock);
  const std::string line = prefix + text;
  if (!silenced) {
    if (terminal == stderr) std::fflush(stdout);
    std::fputs(line.c_str(), terminal);
    std::fflush(terminal);
  }
  if (s.log) {
    std::fputs(line.c_str(), s.log);
    std::fflush(s.log);
  } else {
    s.before_log += line;
  }
}

}  // namespace

void set_quiet(bool quiet) { state().quiet = quiet; }
bool quiet() { return state().quiet; }

void set_command_line(int argc, char** argv) {
  std::string c;
  for (int i = 0; i < argc; ++i) {
    if (i) c += ' ';
    c += argv[i];
  }
  state().command_line = c;
}

void open_log(const std::string& path) {
  State& s = state();
  std::lock_guard<std::mutex> g(s.lock);
  if (s.log && s.log_path == path) return;
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) throw std::runtime_error("cannot append to " + path);
  if (s.log) std::fclose(s.log);
  s.log = f;
  s.log_path = path;
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::fprintf(f, "== %s  %s\n%s", when, s.command_line.c_str(), s.before_log.c_str());
  std::fflush(f);
  s.before_log.clear();
}

void close_log() {
  State& s = state();
  std::lock_guard<std::mutex> g(s.lock);
  if (s.log) std::fclose(s.log);
  s.log = nullptr;
  s.log_path.clear();
}

void out(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  emit(stdout, quiet(), "", format_text(format, args));
  va_end(args);
}

void progress(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  emit(stderr, quiet(), "[silo] ", format_text(format, args));
  va_end(args);
}

void warning(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  emit(stderr, quiet(), "silo: warning: ", format_text(format, args));
  va_end(args);
}

void error(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  emit(stderr, false, "silo: error: ", format_text(format, args));
  va_end(args);
}

}  // namespace silo::console
