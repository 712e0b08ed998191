#pragma once
// ParaView-ready output (VTK XML, binary: raw appended data, UInt64 headers, little-endian):
//   DIR/dump/grains_NNNNNNNNN.vtp   grains as vertices: radius, velocity, angular_velocity,
//                                   contacts, id (stable through reinsertion)
//   DIR/dump/fields_NNNNNNNNN.vti   Heaviside coarse-grained fields on a w x w grid up to
//                                   y = field_height: velocity, solid_fraction, grains (per cell)
//   DIR/dump/walls.vtp              the walls as lines (cell data kind: 0 wall, 1 outlet opening)
//   DIR/dump/grains.pvd, fields.pvd time indices (ParaView opens these)
// Each file is written atomically; the .pvd indices are rewritten after every snapshot, so an
// interrupted run still opens, and a resumed one continues the same series.
#include <string>
#include <vector>

#include "src/core/backend.h"
#include "src/core/grain_state.h"
#include "src/core/silo_geometry.h"

namespace silo {

class VtkDump {
 public:
  // `field_width`: w of the field grid; fields span the walls' x range and y from `field_bottom`
  // to `field_top`.
  VtkDump(std::string dir, double field_width, double field_bottom, double field_top);

  // Walls are cut at `top` (the silo's reach far above any grain).
  void write_walls(const std::vector<WallSegment>& walls, const std::vector<WallSegment>& openings, double top);
  // One snapshot: the grains (contacts: the backend's recorded contacts of this step).
  void write(long step, double time, const GrainState& s, const std::vector<ContactRecord>& contacts);
  // Snapshots already on disk (a resumed run): re-read the index up to `step`, where the run
  // continues (later ones are rewritten, identically, as the run replays them).
  void adopt_existing(long step);

  const std::string& dir() const { return dir_; }
  std::size_t snapshots() const { return times_.size(); }

 private:
  void write_index(const std::string& name, const std::string& prefix) const;

  std::string dir_;
  double w_, y0_, y1_;
  double x0_ = -20, x1_ = 20;
  std::vector<long> steps_;
  std::vector<double> times_;
};

// What `silo movie` needs from a snapshot: positions, radii, speeds (read back from a .vtp).
struct DumpFrame {
  double time = 0;
  std::vector<double> x, y, radius, speed;
};
// A regular grid of nx x ny square cells (side `spacing`, lower-left corner at x0, y0) as VTK
// ImageData (.vti): each array holds components x nx x ny values, x fastest, then y.
struct CellArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
};
std::string image_data_vti(int nx, int ny, double x0, double y0, double spacing, const std::vector<CellArray>& arrays);

// The time series of DIR/dump/grains.pvd, in order.
std::vector<std::pair<double, std::string>> read_dump_index(const std::string& dir);
DumpFrame read_dump_frame(const std::string& vtp_path);
std::vector<WallSegment> read_dump_walls(const std::string& dir);

}  // namespace silo
