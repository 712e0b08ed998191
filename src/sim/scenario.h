#pragma once
// A scenario: everything a run needs, read from JSON with the paper's values as defaults.
//
// The key names below are a contract with scripts and other tools (docs/SCENARIO_KEYS.md).
// Parsing is strict: unknown keys are errors with a "did you mean" hint, wrong types and
// out-of-range values are errors naming the key path. Everything is nondimensional in d, rho, g.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "contact/linear_spring_dashpot.h"
#include "contact/mixing_rules.h"
#include "src/core/effects.h"
#include "src/core/rigid_solver.h"
#include "src/core/silo_geometry.h"
#include "src/core/time_step.h"
#include "src/sim/size_distribution.h"

namespace silo {

// Thrown for any bad input; the message names the file, the key path and the reason.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An explicit scene (verification experiments, custom tests): grains placed by hand between
// given walls, instead of a filled silo. Walls are segments; a box is four of them.
struct SceneGrain {
  double x = 0, y = 0, vx = 0, vy = 0, omega = 0;
  double diameter = 1;
  std::uint32_t id = 0;
};
struct SceneWall {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
struct Scene {
  bool given = false;  // a "scene" section makes the scenario an explicit scene
  std::vector<SceneGrain> grains;
  std::vector<SceneWall> walls;  // scene.walls, then the box's four sides
};

struct Scenario {
  std::string name;  // file stem unless "name" is given
  Scene scene;

  struct Outlet {
    double width = 10;              // D
    double center = 0;              // e, from the base centre (x = 0) to the outlet centre
    double gap_to_right_wall = 15;  // s = (W - D)/2 - e
  };
  struct Silo {
    double width = 40;  // W; side walls at x = -W/2 and x = +W/2, base at y = 0
    Outlet outlet;
    double fill_height = 305;  // H, estimated from the grain count (or given instead of it)
    double base_grain_diameter = 0;  // 0: flat base; > 0: a row of fixed discs on it (rough base)
    std::vector<SiloGeometry::Obstacle> obstacles;  // silo.obstacles: fixed discs and plates
    double hopper_angle = 0;  // silo.hopper.angle in radians from the vertical; 0: a flat base
  } silo;

  struct Grains {
    int count = 13200;
    double diameter = 1;         // mean diameter d
    double polydispersity = 0.1; // diameters uniform in d (1 +- polydispersity)
    double density = 1;          // rho; 2D discs: m = rho pi r^2
    SizeDistribution size_distribution = SizeDistribution::UniformDiameter;
  } grains;

  ContactParams contact;  // grain-grain
  ContactParams walls;    // grain-wall (defaults to contact)

  // The grains' species (grains.species): one, from grains.* and contact.*, unless several are
  // given. Grain ids [first_id, first_id + count) are a species' (ids survive reordering and
  // reinsertion, so a grain's species is a function of its id).
  struct Species {
    std::string name;
    double fraction = 1;
    int count = 0;
    std::uint32_t first_id = 0;
    double diameter = 1, polydispersity = 0.1, density = 1;
    SizeDistribution size_distribution = SizeDistribution::UniformDiameter;
    SpeciesMaterial material;  // its contact with its own kind
    ContactParams walls;       // its contact with the walls
    double largest_diameter() const { return diameter * (1 + polydispersity); }
    double smallest_diameter() const { return diameter * (1 - polydispersity); }
  };
  std::vector<Species> species;
  std::vector<ContactParams> pair_contact;  // species a with b at a * species.size() + b
  bool several_species() const { return species.size() > 1; }
  // Whether two species' contacts differ (then the engine looks each pair's law up).
  bool species_materials_differ() const;
  double largest_diameter() const;   // of any grain
  double smallest_diameter() const;
  double heaviest_grain_mass() const;
  double lightest_grain_mass() const;
  double mean_disc_area() const;     // over the grains, species weighted by their fractions
  RigidSolverParams rigid;  // the box2d_rigid backend's solver (no meaning for soft spheres)

  double gravity = 1;

  struct Time {
    double dt = 1e-4;
    double transient = 50;   // after the outlet opens, before sampling
    double duration = 100;   // sampling window (paper: 10000 snapshots x 100 steps x 1e-4)
    int sample_every = 100;  // steps between snapshots
    double jam_after = 5;    // no grain through the open outlet for this long: jammed, the member ends
  } time;

  // The clogging protocol (src/sim/clogging.h); off at avalanches = 0.
  struct Clogging {
    int avalanches = 0;
    double detect_time = 2, rest_speed = 0.05, max_time = 1000;
    double pulse_speed = 2, pulse_height = 0;  // pulse_height resolved to 3 D when not given
    bool on() const { return avalanches > 0; }
  } clogging;

  struct Filling {
    double max_settle_time = 60;           // settling with the outlet closed stops here at the latest
    double settled_kinetic_energy = 1e-3;  // ... or once the mean kinetic energy per grain drops below this
    double lattice_spacing = 1.02;         // initial lattice spacing / largest diameter (< 1: overlapping)
    double relax_speed = 1;                // speed cap while an overlapping filling relaxes
    bool poured = false;                   // random places at kPouredSolidFraction instead of the lattice
  } filling;

  struct Reinsertion {
    double below = 6;  // h_e: grains below y = -h_e re-enter at the top
  } reinsertion;

  struct Sampling {
    double bin_width = 1;       // w, Heaviside bins
    double profile_height = 0;  // y of the outlet profile
    double field_top = 60;      // the 2D field spans the silo from y = 0 to here (0: no field)
    std::string field_kernel = "heaviside";  // or "lucy" (src/sim/coarse_graining.h)
    bool phi_by_area = false;  // the outlet's phi from each disc's area inside the bin, not Eq. (6)'s centre rule
  } sampling;

  struct Ensemble {
    int members = 50;
    std::uint64_t seed = 1;
  } ensemble;

  // Derived at load: free fall from the top of the initial filling to the reinsertion depth,
  // the fastest a grain moves in this scene (checked against dt and the wall stiffness).
  double largest_speed = 0;
  double smallest_radius = 0;  // of any grain: sets the time-step bounds and the overlap limit
  TimeStepBounds step_bounds;  // for the soft-contact backends: every law and species pair of the scene
  Effects effects;  // what runs: inferred from the parameters or stated, checked against them

  std::vector<std::string> warnings;  // accepted, but worth saying (printed, and kept in summary.json)
  nlohmann::json resolved;  // the full scenario with every default filled in, as written to results
};

// Paper's packing: 13200 grains fill a 40-wide silo to H ~ 305, i.e. solid fraction ~0.85.
inline constexpr double kSettledSolidFraction = 0.85;

// The most grains a scenario may ask for (grains.count, or what silo.fill_height holds): grain
// indices and counts are ints and 32-bit ids.
inline constexpr double kMaxGrains = 1e9;

// The widest silo a scenario may ask for, in grain diameters: 25000 times the paper's, far beyond
// any 1e9 grains' worth of study, and small enough that a silo's coordinates keep grain-sized steps
// exact in double precision (the filling lattice, the cell grid).
inline constexpr double kMaxSiloWidth = 1e6;

// The most steps any time key may take (time.duration / time.dt and the others).
inline constexpr double kMaxSteps = 1e13;

// The text of an input file (a scenario, a sweep): a directory, a FIFO or anything but a regular
// file is refused without opening it (a FIFO would block), and an unreadable one with the
// system's reason. `what` names it in the message ("scenario file").
std::string read_input_file(const std::string& path, const std::string& what);

// Reads a scenario file, applies "key=value" overrides (the CLI's --set), validates everything.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
// Same from JSON text (tests, and scenarios built in code); `origin` names it in messages.
// `solver` picks the time-step rule: the soft-contact bounds, or a rigid solver's (box2d_rigid).
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides, Solver solver);
Scenario parse_scenario(const std::string& text, const std::string& origin,
                        const std::vector<std::string>& overrides = {}, Solver solver = Solver::SoftContact);

// Every key the parser accepts, with its default and a one-line description (for --help and docs).
struct KeyInfo {
  std::string path;
  nlohmann::json default_value;
  std::string help;
};
const std::vector<KeyInfo>& scenario_keys();

// The resolved scenario as fingerprints hash it: keys added since studies were shipped are left
// out where they hold their default, so a new key changes no finished member's fingerprint.
nlohmann::json fingerprint_form(const nlohmann::json& resolved);

// The command line's --set list: the same key twice is refused (ScenarioError), as a duplicate key
// in a file is, since which one was meant is unclear. (Overrides applied later, a sweep group's
// after its sweep's, replace earlier ones on purpose; parse_scenario takes the last.)
void refuse_repeated_keys(const std::vector<std::string>& overrides, const std::string& option = "--set");

// The silo's walls and outlet as the scenario places them (x = 0 at the base centre).
SiloGeometry silo_geometry(const Scenario& s);

// The effects that ran, for summary.json and the resolved scenario.
nlohmann::json effects_json(const Effects& e);

}  // namespace silo
