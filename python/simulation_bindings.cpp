// silo_dem.Simulation's core: one member driven step by step (MemberRun's own chunks, so that
// stepping and then running on gives silo run's bits), or an explicit scene; the grains as
// read-only numpy views of the backend's arrays, the contacts as arrays.
#include <memory>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "src/cli/common.h"
#include "src/sim/backends.h"
#include "src/sim/explicit_scene.h"
#include "src/sim/member_run.h"
#include "src/sim/stability_monitor.h"

namespace silo::python {

namespace {

const char* phase_name(MemberRun::Phase p) {
  switch (p) {
    case MemberRun::Phase::Relaxing: return "relaxing";
    case MemberRun::Phase::Settling: return "settling";
    case MemberRun::Phase::Transient: return "transient";
    case MemberRun::Phase::Sampling: return "sampling";
    case MemberRun::Phase::Done: return "done";
    case MemberRun::Phase::Avalanches: return "avalanches";
  }
  return "?";
}

template <class T>
py::array view(const std::vector<T>& v, py::handle owner) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

template <class T>
py::array_t<T> array_of(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

class PySimulation {
 public:
  PySimulation(const PyScenario& p, int member, std::string backend, int threads, bool record_contacts)
      : s_(p.parse_for(backend)), backend_name_(std::move(backend)), member_(member), threads_(threads),
        record_contacts_(record_contacts) {
    make_backend(backend_name_, GrainState{}, BackendConfig{}, {}, nullptr);  // an unknown backend names the choices
    if (member < 0 || member >= s_.ensemble.members)
      throw ScenarioError("member " + std::to_string(member) + " is not one of the scenario's " +
                          std::to_string(s_.ensemble.members) + " (ensemble.members)");
    if (s_.scene.given) {
      std::vector<WallSegment> walls;
      for (const auto& w : s_.scene.walls) walls.push_back({{w.x0, w.y0}, {w.x1, w.y1}});
      const BackendConfig cfg{s_.contact, s_.walls, s_.gravity, s_.time.dt, s_.effects, s_.rigid};
      scene_ = make_backend(backend_name_, scene_grains(s_), cfg, walls, nullptr);
      scene_->set_threads(threads_);
      start_recording(*scene_);
      monitor_ = std::make_unique<StabilityMonitor>(s_.smallest_radius, s_.gravity);
      monitor_->check(*scene_, nullptr, 0);
    }
  }

  bool is_scene() const { return scene_ != nullptr; }
  bool filled() const { return scene_ || run_; }

  // The filling: the member's grains placed as silo run places them, the outlet closed.
  void fill() {
    if (filled()) return;
    run_ = std::make_unique<MemberRun>(s_, backend_name_, member_);
    start_recording(run_->backend());
  }

  // Settles (and relaxes) until the outlet opens, as silo run does.
  void open_outlet() {
    silo_only("open_outlet");
    fill();
    RunControl c;
    c.until_outlet_open = true;
    drive(c);
  }

  // At least `steps` steps: a silo member stops at the first of its chunk boundaries at or past
  // them (its checks fall there); a scene takes exactly `steps`. Returns the steps taken.
  long advance(long steps) {
    if (steps < 0) throw ScenarioError("advance: steps must be >= 0, got " + std::to_string(steps));
    fill();
    const long before = backend().steps_done();
    if (steps == 0) return 0;
    if (scene_) {
      StopSignals signals;
      py::gil_scoped_release release;
      for (long done = 0; done < steps && !cli::stop_flag().load();) {
        const long k = std::min(1000L, steps - done);
        scene_->advance(k);
        done += k;
        monitor_->check(*scene_, nullptr, scene_->steps_done());
      }
    } else {
      RunControl c;
      c.stop_at_step = before + steps;
      drive(c);
    }
    StopSignals::raise_if_stopped(0);
    return backend().steps_done() - before;
  }

  // A silo member to its end (the rest of silo run's phases); a scene to time.duration.
  void run_to_end() {
    fill();
    if (scene_) {
      const long total = std::lround(s_.time.duration / s_.time.dt);
      advance(std::max(0L, total - scene_->steps_done()));
      return;
    }
    drive(RunControl{});
  }

  std::string result_json() const {
    silo_only("result");
    if (!run_) throw ScenarioError("result: fill() and run the member first");
    return to_json(run_->result()).dump();
  }

  std::string phase() const {
    if (scene_) return "scene";
    return run_ ? phase_name(run_->phase()) : "empty";
  }

  Backend& backend() {
    if (scene_) return *scene_;
    if (!run_) throw ScenarioError("the silo is empty: call fill() first");
    return run_->backend();
  }

  long steps() { return filled() ? backend().steps_done() : 0; }
  double time() { return static_cast<double>(steps()) * s_.time.dt; }

  // The contacts of the last force evaluation (the forces the next step uses), recorded as the
  // steps go: evaluating them afresh would restart the neighbour list and so move the bits.
  py::dict contacts() {
    if (!record_contacts_)
      throw ScenarioError("contacts: make the Simulation with record_contacts=True; its steps then record their "
                          "contacts (the same bits as silo run)");
    const auto& rec = backend().recorded_contacts();
    const auto n = static_cast<py::ssize_t>(rec.size());
    py::array_t<std::uint32_t> id(n);
    py::array_t<long> partner(n), wall(n);
    py::array_t<double> overlap(n), fn(n), ft(n), nx(n), ny(n);
    for (py::ssize_t k = 0; k < n; ++k) {
      const ContactRecord& c = rec[static_cast<std::size_t>(k)];
      id.mutable_at(k) = c.grain, partner.mutable_at(k) = c.partner, wall.mutable_at(k) = c.wall;
      overlap.mutable_at(k) = c.overlap, fn.mutable_at(k) = c.normal_force, ft.mutable_at(k) = c.tangential_force;
      nx.mutable_at(k) = c.nx, ny.mutable_at(k) = c.ny;
    }
    py::dict d;
    d["id"] = id, d["partner"] = partner, d["wall"] = wall, d["overlap"] = overlap;
    d["normal_force"] = fn, d["tangential_force"] = ft, d["nx"] = nx, d["ny"] = ny;
    return d;
  }

  // The walls now in place: (x0, y0, x1, y1, radius) per segment (a disc wall, an obstacle, has a
  // radius; the outlet's opening is no wall).
  py::array_t<double> walls() {
    std::vector<WallSegment> w;
    if (scene_) {
      for (const auto& sw : s_.scene.walls) w.push_back({{sw.x0, sw.y0}, {sw.x1, sw.y1}});
    } else {
      fill();
      const bool open = run_->phase() != MemberRun::Phase::Relaxing && run_->phase() != MemberRun::Phase::Settling &&
                        s_.effects.outlet;
      w = run_->geometry().walls(!open);
    }
    py::array_t<double> a({static_cast<py::ssize_t>(w.size()), py::ssize_t{5}});
    for (std::size_t k = 0; k < w.size(); ++k) {
      const auto i = static_cast<py::ssize_t>(k);
      a.mutable_at(i, 0) = w[k].a.x, a.mutable_at(i, 1) = w[k].a.y, a.mutable_at(i, 2) = w[k].b.x, a.mutable_at(i, 3) = w[k].b.y;
      a.mutable_at(i, 4) = w[k].radius;
    }
    return a;
  }

  const GrainState& grains() {
    if (!filled()) return empty_;
    return backend().state();
  }

 private:
  // At the first step the list is fresh, so one more evaluation, recorded, gives the same forces
  // (as silo run --dump does).
  void start_recording(Backend& b) {
    if (!record_contacts_) return;
    b.set_contact_recording(true);
    b.state_changed();
  }

  void silo_only(const char* what) const {
    if (scene_) throw ScenarioError(std::string(what) + ": an explicit scene has no outlet and no member result");
  }

  void drive(RunControl c) {
    c.threads = threads_;
    c.record_contacts = record_contacts_;
    c.stop = &cli::stop_flag();
    {
      StopSignals signals;
      py::gil_scoped_release release;
      run_->run(c);
    }
    StopSignals::raise_if_stopped(0);
  }

  Scenario s_;
  std::string backend_name_;
  int member_ = 0, threads_ = 1;
  bool record_contacts_ = false;
  std::unique_ptr<MemberRun> run_;
  std::unique_ptr<Backend> scene_;
  std::unique_ptr<StabilityMonitor> monitor_;
  GrainState empty_;
};

void bind_simulation(py::module_& m) {
  using S = PySimulation;
  auto field = [](std::vector<double> GrainState::*f) {
    return [f](py::object self) { return view(self.cast<S&>().grains().*f, self); };
  };
  py::class_<S>(m, "SimulationCore")
      .def(py::init<const PyScenario&, int, std::string, int, bool>(), py::arg("scenario"), py::arg("member"),
           py::arg("backend"), py::arg("threads"), py::arg("record_contacts"))
      .def("fill", &S::fill)
      .def("open_outlet", &S::open_outlet)
      .def("advance", &S::advance, py::arg("steps"))
      .def("run", &S::run_to_end)
      .def("result_json", &S::result_json)
      .def("contacts", &S::contacts)
      .def("walls", &S::walls)
      .def_property_readonly("phase", &S::phase)
      .def_property_readonly("steps", &S::steps)
      .def_property_readonly("time", &S::time)
      .def_property_readonly("is_scene", &S::is_scene)
      .def_property_readonly("x", field(&GrainState::x))
      .def_property_readonly("y", field(&GrainState::y))
      .def_property_readonly("vx", field(&GrainState::vx))
      .def_property_readonly("vy", field(&GrainState::vy))
      .def_property_readonly("omega", field(&GrainState::omega))
      .def_property_readonly("radius", field(&GrainState::radius))
      .def_property_readonly("mass", field(&GrainState::mass))
      .def_property_readonly("id", [](py::object self) { return view(self.cast<S&>().grains().id, self); });
}

}  // namespace silo::python
