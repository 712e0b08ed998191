#pragma once
// Everything a command prints goes through here, so that --quiet silences all of it but the
// errors, and a results folder's run.log records all of it, --quiet or not.
//   out:      the command's answer, on stdout;
//   progress: what it is doing, on stderr, "[silo] ...";
//   warning:  "silo: warning: ..." on stderr;
//   error:    "silo: error: ..." on stderr, never silenced.
// Lines printed before a log is opened are kept and written when it opens. Thread-safe.
#include <string>

namespace silo::console {

void set_quiet(bool quiet);
bool quiet();

// The invocation, written as the header of each run.log entry.
void set_command_line(int argc, char** argv);
// Appends to the file from now on (a results folder's run.log); the folder must exist.
void open_log(const std::string& path);
// Stops appending to it: a command that ends in a process that goes on (the Python module's).
void close_log();

void out(const char* format, ...) __attribute__((format(printf, 1, 2)));
void progress(const char* format, ...) __attribute__((format(printf, 1, 2)));
void warning(const char* format, ...) __attribute__((format(printf, 1, 2)));
void error(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace silo::console
