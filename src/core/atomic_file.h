#pragma once
// Results and checkpoints are written to a temporary file beside the target, flushed to disk
// (fsync), then renamed over it: a reader sees the old file or the new one, never a torn one,
// whether the run is killed, interrupted or the machine stops.
#include <string>

namespace silo {

// Throws std::runtime_error naming the path and the reason (errno) on failure.
void write_file_atomically(const std::string& path, const std::string& content);

// Checks, before any work is done, that `dir` exists or can be created and that a file can be
// written in it. Throws std::runtime_error naming the folder and the reason.
void require_writable_folder(const std::string& dir);

}  // namespace silo
