#pragma once
// Small builders for explicit test scenes: a few grains, a few walls, the native backend.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "native_backend/native_backend.h"
#include "src/sim/filling.h"

namespace silo::test {

struct Disc {
  double x, y, vx, vy, omega, radius;
};

inline GrainState grains(const std::vector<Disc>& discs, double density = 1) {
  GrainState s;
  s.reset(discs.size());
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Disc& d = discs[i];
    s.x[i] = d.x, s.y[i] = d.y, s.vx[i] = d.vx, s.vy[i] = d.vy, s.omega[i] = d.omega, s.radius[i] = d.radius;
    s.mass[i] = disc_mass(density, d.radius);
    s.id[i] = static_cast<std::uint32_t>(i);
  }
  return s;
}

inline std::unique_ptr<NativeBackend> native(const std::vector<Disc>& discs, const ContactParams& law, double gravity,
                                             double dt, const std::vector<WallSegment>& walls = {}) {
  return std::make_unique<NativeBackend>(grains(discs), BackendConfig{law, law, gravity, dt, Effects{}, {}}, walls, nullptr);
}

// Index of the grain with a given id (the backend reorders grains).
inline std::size_t index_of(const GrainState& s, std::uint32_t id) {
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.id[i] == id) return i;
  return s.size();
}

// A path of this test process's own: ctest runs each test case as its own process, several at
// once in one working directory, so a fixed file name there is shared by concurrent cases.
inline std::string scratch_path(const std::string& name) {
  struct Dir {  // removed with everything in it when the test process exits
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("silo_test_" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Dir dir;
  return (dir.path / name).string();
}

}  // namespace silo::test
