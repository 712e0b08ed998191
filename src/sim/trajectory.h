#pragma once
// Trajectory files of an explicit scene, CSV, full precision (%.17g), one row per grain per
// record and one row per contact per record:
//   FILE            time,id,x,y,vx,vy,omega,contacts
//   FILE.contacts   time,id,partner,wall,overlap,normal_force,tangential_force,nx,ny
// partner is the other grain's id (-1 for a wall); wall is the wall's index (-1 for a grain);
// normal_force > 0 pushes `id` away from the partner; tangential_force is along t = z x n, n the
// unit normal from `id` to the partner. Both files are written beside their final names and
// renamed when the run ends, so an interrupted run leaves no partial file that looks complete.
#include <cstdio>
#include <string>
#include <vector>

#include "src/core/backend.h"

namespace silo {

class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(const std::string& path);  // throws std::runtime_error naming the file
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  // The state and the contacts of the last force evaluation (recorded by the backend).
  void record(double time, const GrainState& s, const std::vector<ContactRecord>& contacts);
  // Flushes, syncs and renames both files into place.
  void finish();

  static std::string contacts_path(const std::string& path) { return path + ".contacts"; }

 private:
  std::string path_;
  std::FILE* grains_ = nullptr;
  std::FILE* contacts_ = nullptr;
  std::vector<int> count_;
};

}  // namespace silo
