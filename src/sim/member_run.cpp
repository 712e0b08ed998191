#include "src/sim/member_run.h"
#include "src/sim/backends.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "src/core/atomic_file.h"
#include "src/sim/filling.h"
#include "src/core/physics_version.h"
#include "src/core/random.h"

namespace silo {
namespace {

constexpr long kChunk = 1000;              // steps between checks outside sampling
constexpr double kFieldTop = 60;           // coarse-grained fields in the snapshots reach this high
constexpr double kRelaxedOverlap = 0.02;   // of the smallest radius: an overlapping filling needs relaxing

double mean_kinetic_energy(const GrainState& s) {
  return s.size() ? kinetic_energy(s) / static_cast<double>(s.size()) : 0;
}

long steps_for(double time, double dt) { return static_cast<long>(std::llround(time / dt)); }

nlohmann::json sums_to_json(const ProfileSums& b) {
  return {{"sum_vy", b.sum_vy}, {"count", b.count}, {"sum_phi", b.sum_phi}, {"sum_mean_vy", b.sum_mean_vy},
          {"occupied", b.occupied}, {"snapshots", b.snapshots}, {"discharged", b.discharged}, {"duration", b.duration}};
}

ProfileSums sums_from_json(const nlohmann::json& j) {
  ProfileSums b;
  b.sum_vy = j.at("sum_vy").get<std::vector<double>>();
  b.count = j.at("count").get<std::vector<double>>();
  b.sum_phi = j.at("sum_phi").get<std::vector<double>>();
  b.sum_mean_vy = j.at("sum_mean_vy").get<std::vector<double>>();
  b.occupied = j.at("occupied").get<std::vector<double>>();
  b.snapshots = j.at("snapshots").get<long>();
  b.discharged = j.at("discharged").get<double>();
  b.duration = j.at("duration").get<double>();
  return b;
}

}  // namespace

ProfileSums MemberResult::total() const {
  ProfileSums t;
  for (const auto& b : blocks) t.add(b);
  return t;
}

// Doubles go through nlohmann's shortest round-trip representation: exact on reading back.
nlohmann::json to_json(const MemberResult& m) {
  nlohmann::json blocks = nlohmann::json::array();
  for (const auto& b : m.blocks) blocks.push_back(sums_to_json(b));
  nlohmann::json j = {{"member", m.member}, {"seed", m.seed}, {"relax_steps", m.relax_steps}, {"settle_steps", m.settle_steps},
          {"transient_steps", m.transient_steps}, {"sampling_steps", m.sampling_steps},
          {"settled_kinetic_energy", m.settled_kinetic_energy}, {"reinserted", m.reinserted}, {"lost", m.lost},
          {"jammed", m.jammed}, {"jam_time", m.jam_time}, {"drained", m.drained}, {"removed", m.removed}, {"wall_seconds", m.wall_seconds},
          {"settled_shared", m.settled_shared}, {"blocks", blocks},
          {"series_every", m.series_every}, {"series_centre_vy", m.series_centre_vy}, {"series_discharged", m.series_discharged},
          {"transient_series_every", m.transient_series_every},
          {"transient_centre_vy", m.transient_centre_vy}, {"transient_discharged", m.transient_discharged},
          {"field", {{"snapshots", m.field.snapshots}, {"sum_w", m.field.sum_w}, {"sum_wvx", m.field.sum_wvx},
                     {"sum_wvy", m.field.sum_wvy}, {"sum_phi", m.field.sum_phi}}}};
  if (!m.avalanches.empty() || m.avalanche_censored >= 0) {  // the clogging protocol's, only where it ran
    nlohmann::json a = nlohmann::json::array();
    for (const Avalanche& v : m.avalanches) a.push_back(to_json(v));
    j["avalanches"] = a;
    j["avalanche_censored"] = m.avalanche_censored;
    j["last_clog_grains"] = m.last_clog_grains;
  }
  return j;
}

MemberResult member_result_from_json(const nlohmann::json& j) {
  MemberResult m;
  m.member = j.at("member").get<int>();
  m.seed = j.at("seed").get<std::uint64_t>();
  m.relax_steps = j.at("relax_steps").get<long>();
  m.settle_steps = j.at("settle_steps").get<long>();
  m.transient_steps = j.at("transient_steps").get<long>();
  m.sampling_steps = j.at("sampling_steps").get<long>();
  m.settled_kinetic_energy = j.at("settled_kinetic_energy").get<double>();
  m.reinserted = j.at("reinserted").get<long>();
  m.lost = j.at("lost").get<long>();
  m.jammed = j.at("jammed").get<bool>();
  m.jam_time = j.at("jam_time").get<double>();
  m.drained = j.at("drained").get<bool>();
  m.settled_shared = j.value("settled_shared", false);
  m.series_every = j.value("series_every", 1L);
  m.series_centre_vy = j.value("series_centre_vy", std::vector<double>{});
  m.series_discharged = j.value("series_discharged", std::vector<double>{});
  m.transient_series_every = j.value("transient_series_every", 0L);
  m.transient_centre_vy = j.value("transient_centre_vy", std::vector<double>{});
  m.transient_discharged = j.value("transient_discharged", std::vector<double>{});
  if (j.contains("field")) {
    const auto& f = j.at("field");
    m.field.snapshots = f.at("snapshots").get<long>();
    m.field.sum_w = f.at("sum_w").get<std::vector<double>>(), m.field.sum_wvx = f.at("sum_wvx").get<std::vector<double>>();
    m.field.sum_wvy = f.at("sum_wvy").get<std::vector<double>>(), m.field.sum_phi = f.at("sum_phi").get<std::vector<double>>();
  }
  m.removed = j.at("removed").get<long>();
  m.wall_seconds = j.at("wall_seconds").get<double>();
  for (const auto& b : j.at("blocks")) m.blocks.push_back(sums_from_json(b));
  if (j.contains("avalanches"))
    for (const auto& a : j.at("avalanches")) m.avalanches.push_back(avalanche_from_json(a));
  m.avalanche_censored = j.value("avalanche_censored", -1L);
  m.last_clog_grains = j.value("last_clog_grains", std::vector<double>{});
  return m;
}

SiloSetup silo_around(const Scenario& s, const std::string& backend, std::uint64_t seed, GrainState grains,
                      bool outlet_closed) {
  SiloSetup silo;
  silo.geometry = silo_geometry(s);
  silo.events = std::make_unique<SceneEvents>(silo.geometry, s.reinsertion.below, s.time.dt, s.gravity, splitmix64(seed),
                                              s.effects.reinsertion);
  BackendConfig cfg{s.contact, s.walls, s.gravity, s.time.dt, s.effects, s.rigid};
  if (s.effects.species) {
    for (const auto& sp : s.species) cfg.species.first_id.push_back(sp.first_id), cfg.species.wall.push_back(sp.walls);
    cfg.species.pair = s.pair_contact;
  }
  silo.backend = make_backend(backend, std::move(grains), cfg, silo.geometry.walls(outlet_closed), silo.events.get());
  return silo;
}

SiloSetup make_silo(const Scenario& s, const std::string& backend, std::uint64_t seed) {
  Rng rng(seed);
  return silo_around(s, backend, seed, fill_silo(s, silo_geometry(s), rng), true);
}

FieldGrid field_grid(const Scenario& s) {
  FieldGrid g;
  g.w = s.sampling.bin_width;
  g.nx = static_cast<int>(std::floor(s.silo.width / g.w + 1e-9));
  g.ny = static_cast<int>(std::floor(s.sampling.field_top / g.w + 1e-9));
  g.x0 = -g.nx * g.w / 2;  // centred: the bins tile the silo when W / w is whole
  g.y0 = 0;
  return g;
}

MemberRun::MemberRun(const Scenario& s, const std::string& backend, int member)
    : s_(s),
      backend_name_(backend),
      silo_(make_silo(s, backend, member_seed(s.ensemble.seed, member))),
      profile_(s, silo_.geometry),
      field_(field_grid(s), s.sampling.field_kernel),
      monitor_(s.smallest_radius, s.gravity) {
  res_.member = member;
  res_.seed = member_seed(s.ensemble.seed, member);
  res_.blocks.resize(kTimeBlocks);
  for (auto& b : res_.blocks) b.resize(profile_.bins().size());
  if (s.effects.sampling) res_.field.resize(field_.grid().size());
  snapshots_total_ = std::max(0L, steps_for(s.time.duration, s.time.dt * s.time.sample_every));
  // A filling that overlaps is relaxed first; the monitor would (rightly) call it unstable.
  const OverlapRecord deepest = silo_.backend->take_largest_overlap();
  if (deepest.overlap > kRelaxedOverlap * s.smallest_radius) {
    phase_ = Phase::Relaxing;
    silo_.events->set_speed_limit(s.filling.relax_speed);
    monitor_.set_relaxing(true);
  }
}

std::string member_fingerprint(const Scenario& s, const std::string& backend, int member) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(fingerprint_form(s.resolved).dump())));
  return std::string("scenario ") + hash + ", backend " + backend + ", member " + std::to_string(member) +
         ", physics " + std::to_string(kPhysicsVersion) + ", sampling " + std::to_string(kSamplingVersion);
}

std::string settled_fingerprint(const Scenario& s, const std::string& backend, int member) {
  nlohmann::json closed = fingerprint_form(s.resolved);
  // The closed silo is the same for every outlet, but for a hopper's, whose walls meet its corners.
  if (s.silo.hopper_angle == 0) closed["silo"].erase("outlet");
  for (const char* k : {"transient", "duration", "sample_every", "jam_after"}) closed["time"].erase(k);
  for (const char* k : {"name", "description", "sampling"}) closed.erase(k);
  for (const char* k : {"outlet", "sampling"}) closed["effects"].erase(k);
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(closed.dump())));
  return std::string("settled silo ") + hash + ", backend " + backend + ", member " + std::to_string(member) +
         ", physics " + std::to_string(kPhysicsVersion);
}

std::string settled_file(const std::string& settled_dir, const Scenario& s, const std::string& backend, int member) {
  char name[48];
  std::snprintf(name, sizeof name, "member_%04d_%016llx.ckpt", member,
                static_cast<unsigned long long>(fnv1a(settled_fingerprint(s, backend, member))));
  return (std::filesystem::path(settled_dir) / name).string();
}

void MemberRun::save_settled(const std::string& path) const {
  CheckpointWriter w;
  w.i64(res_.relax_steps), w.i64(res_.settle_steps);
  silo_.events->save(w);
  silo_.backend->save(w);
  w.write_file(path, settled_fingerprint(s_, backend_name_, res_.member));
}

bool MemberRun::load_settled(const std::string& path) {
  if (!std::filesystem::exists(path)) return false;
  try {
    CheckpointReader r(path, settled_fingerprint(s_, backend_name_, res_.member));
    res_.relax_steps = r.i64(), res_.settle_steps = r.i64();
    silo_.events->load(r);
    silo_.backend->set_walls(silo_.geometry.walls(true));
    silo_.backend->load(r);
    r.expect_end();
  } catch (const std::runtime_error&) {
    return false;  // another scenario's or program's settled state: this member settles itself and replaces it
  }
  silo_.events->set_speed_limit(0);
  monitor_.set_relaxing(false);
  from_settled_ = true;
  res_.settled_shared = true;
  open_outlet();
  return true;
}

void MemberRun::save_checkpoint(const std::string& path) const {
  CheckpointWriter w;
  w.i64(static_cast<int>(phase_));
  w.text(to_json(res_).dump());
  w.i64(snapshots_), w.i64(outlet_open_step_), w.i64(last_discharge_step_), w.i64(discharged_seen_);
  w.i64(steps_since_check_);
  if (s_.clogging.on()) w.i64(avalanche_start_step_), w.i64(discharged_at_start_), w.i64(pulses_);
  silo_.events->save(w);
  silo_.backend->save(w);
  w.write_file(path, fingerprint());
}

MemberResult checkpointed_result(const Scenario& s, const std::string& backend, int member, const std::string& path) {
  CheckpointReader r(path, member_fingerprint(s, backend, member));
  r.i64();  // the phase; the result follows (MemberRun::save_checkpoint)
  return member_result_from_json(nlohmann::json::parse(r.text()));
}

void MemberRun::load_checkpoint(const std::string& path) {
  CheckpointReader r(path, fingerprint());
  phase_ = static_cast<Phase>(r.i64());
  res_ = member_result_from_json(nlohmann::json::parse(r.text()));
  snapshots_ = r.i64(), outlet_open_step_ = r.i64(), last_discharge_step_ = r.i64(), discharged_seen_ = r.i64();
  steps_since_check_ = r.i64();
  if (s_.clogging.on()) avalanche_start_step_ = r.i64(), discharged_at_start_ = r.i64(), pulses_ = static_cast<int>(r.i64());
  silo_.events->load(r);
  silo_.backend->set_walls(silo_.geometry.walls(!outlet_is_open()));  // before load(): it re-derives the forces
  silo_.backend->load(r);
  r.expect_end();
  monitor_.set_relaxing(phase_ == Phase::Relaxing);
}

double outlet_centre_vy(const Scenario& s, const GrainState& st) {
  const double e = s.silo.outlet.center, q = s.silo.outlet.width / 4, h = s.sampling.profile_height;
  double sum = 0, k = 0;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (std::fabs(st.x[i] - e) <= q && std::fabs(st.y[i] - h) <= s.sampling.bin_width / 2) sum += st.vy[i], ++k;
  return k > 0 ? sum / k : 0.0;
}

// Snapshots fall on multiples of dump_every steps: the backend advances to the step before,
// records that step's contacts (the general force loop: the same forces, bit for bit), and
// advances it. The state evolves exactly as without snapshots.
void MemberRun::advance_steps(long k) {
  Backend& b = *silo_.backend;
  if (!dump_) {
    b.advance(k);
    return;
  }
  while (k > 0) {
    const long to_next = dump_every_ - b.steps_done() % dump_every_;
    if (to_next > k) {
      b.advance(k);
      return;
    }
    if (to_next > 1) b.advance(to_next - 1);
    b.set_contact_recording(true);
    b.advance(1);
    b.set_contact_recording(keep_recording_);
    dump_snapshot();
    k -= to_next;
  }
}

void MemberRun::dump_snapshot() {
  Backend& b = *silo_.backend;
  dump_->write(b.steps_done(), static_cast<double>(b.steps_done()) * s_.time.dt, b.state(), b.recorded_contacts());
}

void MemberRun::dump_walls() {
  if (!dump_) return;
  const bool open = s_.effects.outlet && phase_ != Phase::Relaxing && phase_ != Phase::Settling;
  std::vector<WallSegment> opening;
  if (open) opening.push_back({{silo_.geometry.outlet_left, 0}, {silo_.geometry.outlet_right, 0}});
  dump_->write_walls(silo_.geometry.walls(!open), opening, 1.3 * s_.silo.fill_height + 10);
}

void MemberRun::end_relaxation_if_relaxed() {
  // Relaxed when the deepest overlap of the last chunk is no deeper than an impact at the speed
  // cap makes (heaviest grain on the softer law, delta = v sqrt(m / k)): what the springs still
  // hold is then no more than the capped motion carries, and releasing it launches nothing.
  const double m_max = s_.heaviest_grain_mass();
  // A rigid solver keeps its slop at rest whatever the stiffness.
  const double relaxed = s_.filling.relax_speed * std::sqrt(m_max / std::min(s_.contact.stiffness, s_.walls.stiffness)) +
                         2 * silo_.backend->resting_overlap();
  if (monitor_.last_deepest_overlap() < relaxed) {
    silo_.events->set_speed_limit(0);
    monitor_.set_relaxing(false);
    phase_ = Phase::Settling;
  } else if (res_.relax_steps >= steps_for(s_.filling.max_settle_time, s_.time.dt)) {
    throw InstabilityError(silo_.backend->steps_done(),
                           "the overlapping filling did not relax within filling.max_settle_time = " +
                               std::to_string(s_.filling.max_settle_time) + " (deepest overlap still " +
                               std::to_string(monitor_.last_deepest_overlap()) + "; raise filling.max_settle_time or "
                               "filling.relax_speed)");
  }
}

void MemberRun::open_outlet() {
  if (!settled_path_.empty() && !from_settled_) save_settled(settled_path_);
  res_.settled_kinetic_energy = mean_kinetic_energy(silo_.backend->state());
  if (s_.effects.outlet) silo_.backend->set_walls(silo_.geometry.walls(false));  // off: it stays closed
  silo_.events->reinserted = 0;
  outlet_open_step_ = last_discharge_step_ = silo_.backend->steps_done();
  discharged_seen_ = silo_.events->discharged;
  phase_ = s_.clogging.on() ? Phase::Avalanches : s_.time.transient > 0 ? Phase::Transient : Phase::Sampling;
  avalanche_start_step_ = outlet_open_step_, discharged_at_start_ = discharged_seen_, pulses_ = 0;
  dump_walls();
}

bool MemberRun::outlet_is_open() const {
  return s_.effects.outlet && (phase_ == Phase::Transient || phase_ == Phase::Sampling || phase_ == Phase::Avalanches ||
                               phase_ == Phase::Done);
}

void MemberRun::check_for_clog() {
  Backend& b = *silo_.backend;
  const Scenario::Clogging& c = s_.clogging;
  const double dt = s_.time.dt;
  const long now = b.steps_done();
  if (silo_.events->discharged > discharged_seen_) {
    discharged_seen_ = silo_.events->discharged;
    last_discharge_step_ = now;
  } else if (static_cast<double>(now - last_discharge_step_) * dt >= c.detect_time &&
             at_rest_near_outlet(b.state(), silo_.geometry, c.rest_speed)) {
    // A clog. Its arch from one force evaluation's contacts (the same forces, now recorded).
    b.set_contact_recording(true);
    b.state_changed();
    b.set_contact_recording(keep_recording_);
    const Arch arch = find_arch(b.state(), b.recorded_contacts(), silo_.geometry, 2 * s_.silo.outlet.width);
    const long grains = discharged_seen_ - discharged_at_start_;
    if (grains > 0) {  // else the last pulse left the clog standing: the same avalanche goes on waiting
      res_.avalanches.push_back({static_cast<double>(avalanche_start_step_ - outlet_open_step_) * dt,
                                 static_cast<double>(last_discharge_step_ - avalanche_start_step_) * dt, grains, pulses_, arch});
      res_.last_clog_grains = grains_near_outlet(b.state(), silo_.geometry);
      pulses_ = 0;
    }
    if (static_cast<long>(res_.avalanches.size()) >= c.avalanches) {
      finish();
      return;
    }
    GrainState& st = b.state();
    const double kinetic_before = kinetic_energy(st);
    apply_pulse(st, silo_.geometry, c.pulse_height, c.pulse_speed);
    silo_.events->energy_added += kinetic_energy(st) - kinetic_before;  // the stability monitor's budget
    b.state_changed();
    ++pulses_;
    avalanche_start_step_ = last_discharge_step_ = now;
    discharged_at_start_ = discharged_seen_;
  }
  if (static_cast<double>(now - outlet_open_step_) * dt >= c.max_time) {
    res_.avalanche_censored = discharged_seen_ - discharged_at_start_;
    finish();
  }
}

void MemberRun::finish() {
  // The series in points of kSeriesBlock snapshots (the last point may hold fewer).
  if (res_.series_every == 1) {
    std::vector<double> vy, q;
    for (std::size_t i = 0; i < res_.series_centre_vy.size(); i += kSeriesBlock) {
      const std::size_t end = std::min(res_.series_centre_vy.size(), i + kSeriesBlock);
      double sv = 0, sq = 0;
      for (std::size_t k = i; k < end; ++k) sv += res_.series_centre_vy[k], sq += res_.series_discharged[k];
      vy.push_back(sv / static_cast<double>(end - i)), q.push_back(sq);
    }
    res_.series_centre_vy = std::move(vy), res_.series_discharged = std::move(q);
    res_.series_every = kSeriesBlock;
  }
  res_.reinserted = silo_.events->reinserted;
  res_.removed = silo_.events->removed;
  res_.lost = silo_.events->lost;
  phase_ = Phase::Done;
}

// One chunk of the current phase; returns the steps taken. Phase changes happen here.
long MemberRun::advance_chunk() {
  Backend& b = *silo_.backend;
  const double dt = s_.time.dt;
  switch (phase_) {
    case Phase::Relaxing: {
      const long k = 100;  // run() checks after each chunk whether the filling has relaxed
      advance_steps(k);
      res_.relax_steps += k;
      return k;
    }
    case Phase::Settling: {
      const long settle_max = steps_for(s_.filling.max_settle_time, dt);
      const long k = std::min(kChunk, settle_max - res_.settle_steps);
      if (k > 0) advance_steps(k);
      res_.settle_steps += std::max(k, 0L);
      if (res_.settle_steps >= settle_max || mean_kinetic_energy(b.state()) < s_.filling.settled_kinetic_energy)
        open_outlet();
      return std::max(k, 0L);
    }
    case Phase::Transient: {
      const long total = steps_for(s_.time.transient, dt);
      const long k = std::min(kChunk, total - res_.transient_steps);
      const long discharged_before = silo_.events->discharged;
      advance_steps(k);
      res_.transient_steps += k;
      if (s_.effects.sampling && k == kChunk) {  // the transient's series, for a stationarity test
        res_.transient_series_every = kChunk;
        res_.transient_centre_vy.push_back(outlet_centre_vy(s_, b.state()));
        res_.transient_discharged.push_back(static_cast<double>(silo_.events->discharged - discharged_before));
      }
      if (res_.transient_steps >= total) phase_ = Phase::Sampling;
      return k;
    }
    case Phase::Sampling: {
      if (snapshots_ >= snapshots_total_) {
        finish();
        return 0;
      }
      ProfileSums& block = res_.blocks[static_cast<std::size_t>(snapshots_ * kTimeBlocks / snapshots_total_)];
      const long discharged_before = silo_.events->discharged;
      advance_steps(s_.time.sample_every);
      if (s_.effects.sampling) profile_.sample(b.state(), block);
      if (!res_.field.sum_w.empty()) field_.sample(b.state(), res_.field);
      if (s_.effects.sampling) {
        res_.series_centre_vy.push_back(outlet_centre_vy(s_, b.state()));
        res_.series_discharged.push_back(static_cast<double>(silo_.events->discharged - discharged_before));
      }
      block.discharged += static_cast<double>(silo_.events->discharged - discharged_before);
      block.duration += s_.time.sample_every * dt;
      res_.sampling_steps += s_.time.sample_every;
      if (++snapshots_ >= snapshots_total_) finish();
      return s_.time.sample_every;
    }
    case Phase::Avalanches: {  // the clogging protocol's steps count as sampling steps
      advance_steps(kChunk);
      res_.sampling_steps += kChunk;
      return kChunk;
    }
    case Phase::Done:
      return 0;
  }
  return 0;
}

bool MemberRun::run(const RunControl& control) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_checkpoint = t0;
  long steps_since_checkpoint = 0;
  const double wall_before = res_.wall_seconds;
  const auto n = static_cast<long>(silo_.backend->state().size());
  Backend& b = *silo_.backend;
  b.set_threads(control.threads);
  keep_recording_ = control.record_contacts;
  b.set_contact_recording(keep_recording_);
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
  if (control.until_settled && control.settled_dir.empty())
    throw std::logic_error("RunControl::until_settled needs a settled_dir to save the settled silo in");
  if (!control.settled_dir.empty()) {
    // A member resumed while settling still shares its settled silo when it gets there.
    settled_path_ = settled_file(control.settled_dir, s_, backend_name_, res_.member);
    if (b.steps_done() == 0) load_settled(settled_path_);
  }
  auto settled = [&] { return phase_ != Phase::Relaxing && phase_ != Phase::Settling; };
  if (monitor_.last_good_step() < 0) monitor_.check(b, silo_.events.get(), b.steps_done());  // the start is the first good state
  if (!control.dump_dir.empty() && control.dump_every > 0 && !dump_) {
    dump_ = std::make_unique<VtkDump>(control.dump_dir, s_.sampling.bin_width, -s_.reinsertion.below, kFieldTop);
    dump_every_ = control.dump_every;
    dump_walls();
    if (b.steps_done() == 0) {
      b.set_contact_recording(true);
      b.state_changed();  // the same forces as at construction, now recorded
      b.set_contact_recording(keep_recording_);
      dump_snapshot();
    } else {
      dump_->adopt_existing(b.steps_done());  // a resumed run continues the series
    }
  }

  while (phase_ != Phase::Done && !(control.until_settled && settled()) &&
         !(control.until_flowing && phase_ == Phase::Sampling) && !(control.until_outlet_open && settled())) {
    const long k = advance_chunk();
    if (control.particle_steps) *control.particle_steps += k * n;
    steps_since_check_ += k, steps_since_checkpoint += k;

    // Drained (no reinsertion): no grain left in the silo; the member ends.
    const bool open = outlet_is_open();
    if (open && !s_.effects.reinsertion && phase_ != Phase::Done) {
      const GrainState& st = b.state();
      if (std::none_of(st.y.begin(), st.y.end(), [](double y) { return y > 0; })) {
        res_.drained = true;
        finish();
      }
    }
    // Clogs: recorded and broken by the protocol; or a jam, which ends the member: the outlet is
    // open and nothing has come through it for time.jam_after.
    if (phase_ == Phase::Avalanches && k > 0) {
      check_for_clog();
    } else if (open && k > 0 && !res_.drained) {
      if (silo_.events->discharged > discharged_seen_) {
        discharged_seen_ = silo_.events->discharged;
        last_discharge_step_ = b.steps_done();
      } else if (static_cast<double>(b.steps_done() - last_discharge_step_) * s_.time.dt >= s_.time.jam_after &&
                 phase_ != Phase::Done) {
        res_.jammed = true;
        res_.jam_time = static_cast<double>(last_discharge_step_ - outlet_open_step_) * s_.time.dt;
        finish();
      }
    }

    if (steps_since_check_ >= kChunk || phase_ == Phase::Done || phase_ == Phase::Relaxing) {
      steps_since_check_ = 0;
      try {
        monitor_.check(b, silo_.events.get(), b.steps_done());
      } catch (const InstabilityError& e) {
        if (!control.failure_path.empty()) {
          write_file_atomically(control.failure_path,
                                "# last state that passed the stability checks, step " +
                                    std::to_string(monitor_.last_good_step()) + "; failure: " + e.what() + "\n" +
                                    grains_csv(monitor_.last_good_state()));
          throw InstabilityError(e.step, std::string(e.what()) + "; the last good state (step " +
                                             std::to_string(monitor_.last_good_step()) + ") is in " +
                                             control.failure_path);
        }
        throw;
      }
    }
    if (phase_ == Phase::Relaxing) end_relaxation_if_relaxed();  // uses this chunk's deepest overlap
    if (phase_ == Phase::Done) break;

    const bool stop = control.stop && control.stop->load();
    const bool due = (control.checkpoint_steps > 0 && steps_since_checkpoint >= control.checkpoint_steps) ||
                     (control.checkpoint_minutes > 0 &&
                      std::chrono::duration<double>(clock::now() - last_checkpoint).count() >= 60 * control.checkpoint_minutes);
    if (!control.checkpoint_path.empty() && (stop || due)) {
      res_.wall_seconds = wall_before + elapsed();
      save_checkpoint(control.checkpoint_path);
      last_checkpoint = clock::now();
      steps_since_checkpoint = 0;
    }
    if (stop) return false;
    if (control.stop_at_step >= 0 && b.steps_done() >= control.stop_at_step) break;
  }
  res_.wall_seconds = wall_before + elapsed();
  return true;
}

}  // namespace silo
