#pragma once
// The folders a command writes into or reads from. Either is checked before any work is done
// (bad input, exit 2, otherwise), and then keeps the command's run.log (src/core/console.h).
#include <filesystem>
#include <initializer_list>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/sim/scenario.h"

namespace silo::cli {

// A folder to write results into: created when missing, refused when not writable.
inline void require_output_folder(const std::string& dir) {
  try {
    require_writable_folder(dir);
  } catch (const std::exception& e) {
    throw ScenarioError(std::string("--out: ") + e.what());
  }
  console::open_log(dir + "/run.log");
}

// One writer per results folder: a second `silo run` (or crosscheck) into a folder another one is
// writing is refused, naming it, instead of computing everything twice. The lock is the kernel's
// (flock on DIR/.lock): held while the returned FolderLock lives, the command's scope (the Python
// module runs commands one after another in one process), and gone with the process however that ends.
class FolderLock {
 public:
  explicit FolderLock(int fd) : fd_(fd) {}
  FolderLock(FolderLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock& operator=(FolderLock&&) = delete;
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  int fd_;
};

[[nodiscard]] inline FolderLock lock_output_folder(const std::string& dir, const std::string& what) {
  const std::string path = (std::filesystem::path(dir) / ".lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw ScenarioError("--out " + dir + ": cannot create " + path);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char holder[256] = {0};
    const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : std::string("another process");
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    ::close(fd);
    throw ScenarioError("--out " + dir + " is being written by " + who + "; wait for it to finish (or stop it: it checkpoints) "
                        "and rerun, or choose another folder");
  }
  const std::string me = "silo " + what + " (pid " + std::to_string(::getpid()) + ")\n";
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, me.data(), me.size(), 0) < 0) {
  }  // the holder's name is a courtesy; the lock is what counts
  return FolderLock(fd);
}

// A results folder a command reads (analyze, plot, movie, export): it must hold one of `markers`;
// `kind` says what such a folder is ("a sweep's or a run's results").
inline void require_results_folder(const std::string& dir, std::initializer_list<const char*> markers, const std::string& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw ScenarioError(dir + ": no such folder");
  bool found = false;
  std::string names;
  for (const char* m : markers) {
    found = found || fs::exists(fs::path(dir) / m, ec);
    names += std::string(names.empty() ? "" : " or ") + m;
  }
  if (!found) throw ScenarioError(dir + ": not " + kind + " (it has no " + names + ")");
  require_output_folder(dir);
}

}  // namespace silo::cli
