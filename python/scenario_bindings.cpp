// silo_dem's Scenario core: parsing, --set, the resolved form and validation with the CLI's checks.
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "src/sim/backends.h"

namespace silo::python {

PyScenario PyScenario::from_text(std::string text, std::string origin) {
  PyScenario p{std::move(origin), std::move(text), {}, {}};
  p.parsed = parse_scenario(p.text, p.origin);
  return p;
}

void PyScenario::set(const std::string& key, const std::string& value_json) {
  // One override per key: setting a key again replaces it, as a later --set would.
  std::vector<std::string> next;
  for (const auto& o : overrides)
    if (o.substr(0, o.find('=')) != key) next.push_back(o);
  next.push_back(key + "=" + value_json);
  parsed = parse_scenario(text, origin, next);  // throws before anything changes
  overrides = std::move(next);
}

Scenario PyScenario::parse_for(const std::string& backend) const {
  return parse_scenario(text, origin, overrides, solver_of(backend));
}

namespace {

// What `silo validate` prints, as data: the contact durations, the time-step bounds, the cost.
py::dict validation(const PyScenario& p, const std::string& backend) {
  make_backend(backend, GrainState{}, BackendConfig{}, {}, nullptr);  // an unknown backend names the choices
  const Scenario s = p.parse_for(backend);
  const TimeStepBounds& b = s.step_bounds;
  py::dict d;
  d["valid"] = true;
  d["warnings"] = s.warnings;
  d["dt"] = s.time.dt;
  if (solver_of(backend) == Solver::SoftContact) {
    d["contact_duration_pair"] = b.contact_duration_pair;
    d["contact_duration_wall"] = b.contact_duration_wall;
    d["stability_bound"] = b.stability;
    d["stability_limited_by"] = b.stability_limited_by;
    d["accuracy_bound"] = b.accuracy;
  }
  d["largest_speed"] = s.largest_speed;
  if (s.scene.given) {
    d["kind"] = "explicit scene";
    d["steps"] = s.time.duration / s.time.dt;
    d["particle_steps"] = s.time.duration / s.time.dt * static_cast<double>(s.scene.grains.size());
    return d;
  }
  d["kind"] = "silo";
  const double settle = s.filling.max_settle_time / s.time.dt;
  const double flowing = (s.clogging.on() ? s.clogging.max_time : s.time.transient + s.time.duration) / s.time.dt;
  d["settling_steps_at_most"] = settle;
  d["flowing_steps"] = flowing;
  d["members"] = s.ensemble.members;
  d["particle_steps"] = (settle + flowing) * s.grains.count * s.ensemble.members;  // an upper bound, as silo validate says
  return d;
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::class_<PyScenario>(m, "ScenarioCore")
      .def_static("from_text", &PyScenario::from_text, py::arg("text"), py::arg("origin"))
      .def("set", &PyScenario::set, py::arg("key"), py::arg("value_json"))
      .def("resolved_json", [](const PyScenario& p) { return p.parsed.resolved.dump(); })
      .def("validate", &validation, py::arg("backend") = "native")
      .def_property_readonly("name", [](const PyScenario& p) { return p.parsed.name; })
      .def_property_readonly("origin", [](const PyScenario& p) { return p.origin; })
      .def_property_readonly("text", [](const PyScenario& p) { return p.text; })
      .def_property_readonly("overrides", [](const PyScenario& p) { return p.overrides; })
      .def_property_readonly("is_scene", [](const PyScenario& p) { return p.parsed.scene.given; });
}

}  // namespace silo::python
