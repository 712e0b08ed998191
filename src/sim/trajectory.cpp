#include "src/sim/trajectory.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>

#include <unistd.h>

namespace silo {
namespace {

std::FILE* open_tmp(const std::string& path) {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  std::FILE* f = std::fopen((path + ".tmp").c_str(), "w");
  if (!f) throw std::runtime_error("--trajectory " + path + ": cannot write (" + std::strerror(errno) + ")");
  return f;
}

void close_into_place(std::FILE*& f, const std::string& path) {
  if (!f) return;
  const bool ok = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  std::fclose(f);
  f = nullptr;
  if (!ok || std::rename((path + ".tmp").c_str(), path.c_str()) != 0)
    throw std::runtime_error("--trajectory " + path + ": cannot finish writing (" + std::strerror(errno) + ")");
}

}  // namespace

TrajectoryWriter::TrajectoryWriter(const std::string& path) : path_(path) {
  grains_ = open_tmp(path);
  contacts_ = open_tmp(contacts_path(path));
  std::fputs("time,id,x,y,vx,vy,omega,contacts\n", grains_);
  std::fputs("time,id,partner,wall,overlap,normal_force,tangential_force,nx,ny\n", contacts_);
}

TrajectoryWriter::~TrajectoryWriter() {
  // Not finished (an exception): drop the temporary files, keep nothing that looks complete.
  for (auto* f : {&grains_, &contacts_})
    if (*f) std::fclose(*f);
  if (grains_) std::remove((path_ + ".tmp").c_str());
  if (contacts_) std::remove((contacts_path(path_) + ".tmp").c_str());
}

void TrajectoryWriter::record(double time, const GrainState& s, const std::vector<ContactRecord>& contacts) {
  std::unordered_map<std::uint32_t, int> count;
  for (const auto& c : contacts) {
    ++count[c.grain];
    if (c.partner >= 0) ++count[static_cast<std::uint32_t>(c.partner)];
    std::fprintf(contacts_, "%.17g,%u,%ld,%ld,%.17g,%.17g,%.17g,%.17g,%.17g\n", time, c.grain, c.partner, c.wall, c.overlap,
                 c.normal_force, c.tangential_force, c.nx, c.ny);
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto it = count.find(s.id[i]);
    std::fprintf(grains_, "%.17g,%u,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", time, s.id[i], s.x[i], s.y[i], s.vx[i], s.vy[i],
                 s.omega[i], it == count.end() ? 0 : it->second);
  }
}

void TrajectoryWriter::finish() {
  close_into_place(grains_, path_);
  close_into_place(contacts_, contacts_path(path_));
}

}  // namespace silo
