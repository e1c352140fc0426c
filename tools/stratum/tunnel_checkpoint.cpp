// Checkpoints of the tunnel scenario (tunnel_checkpoint.hpp): the archive mapping of the grid,
// coupling and servo states and of the registered run variables, writing, loading and checking.
#include "tunnel_checkpoint.hpp"

#include "progress.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace stratum::driver {

const char* tunnel_phase_name(TunnelPhase p) {
  switch (p) {
  case TunnelPhase::installation:
    return "installation";
  case TunnelPhase::bond_hold:
    return "bond_hold";
  case TunnelPhase::coupled_equilibrium:
    return "coupled_equilibrium";
  case TunnelPhase::excavation:
    return "excavation";
  }
  return "?";
}

// ---- registered variables ----

namespace tunnel_detail {

void put(dem::StateArchive& a, const std::string& n, bool v) {
  a.put(n, std::vector<std::uint8_t>{std::uint8_t(v ? 1 : 0)});
}
void put(dem::StateArchive& a, const std::string& n, double v) {
  a.put_scalar(n, v);
}
void put(dem::StateArchive& a, const std::string& n, const std::string& v) {
  a.put_text(n, v);
}
void put(dem::StateArchive& a, const std::string& n, const std::vector<double>& v) {
  a.put(n, v);
}
void put(dem::StateArchive& a, const std::string& n, const std::vector<char>& v) {
  a.put(n, std::vector<std::uint8_t>(v.begin(), v.end()));
}
void put_integer(dem::StateArchive& a, const std::string& n, std::int64_t v) {
  a.put_integer(n, v);
}
void get(const dem::StateArchive& a, const std::string& n, bool& v) {
  v = a.bytes(n, 1)[0] != 0;
}
void get(const dem::StateArchive& a, const std::string& n, double& v) {
  v = a.scalar(n);
}
void get(const dem::StateArchive& a, const std::string& n, std::string& v) {
  v = a.text(n);
}
void get(const dem::StateArchive& a, const std::string& n, std::vector<double>& v) {
  // A vector registered with its size (per particle) keeps it; an empty one takes the saved size.
  v = a.reals(n, v.empty() ? dem::StateArchive::any_size : v.size());
}
void get(const dem::StateArchive& a, const std::string& n, std::vector<char>& v) {
  const auto& b = a.bytes(n, v.empty() ? dem::StateArchive::any_size : v.size());
  v.assign(b.begin(), b.end());
}
std::int64_t get_integer(const dem::StateArchive& a, const std::string& n) {
  return a.integer(n);
}

} // namespace tunnel_detail

namespace {

// ---- grid state (stratum/continuum/grid_state.hpp) ----

void save_grid(const continuum::GridState& s, const std::string& p, dem::StateArchive& a) {
  a.put(p + "node_x", s.node_x);
  a.put(p + "node_y", s.node_y);
  a.put(p + "u", s.u);
  a.put(p + "v", s.v);
  a.put(p + "f", s.f);
  a.put(p + "f_ext", s.f_ext);
  a.put(p + "f_step", s.f_step);
  a.put(p + "target_u", s.target_u);
  a.put(p + "fixed", s.fixed);
  a.put(p + "added_stiffness", s.added_stiffness);
  a.put(p + "stiffness_bound", s.stiffness_bound);
  a.put(p + "mass", s.mass);
  a.put(p + "applied_force", s.applied_force);
  a.put(p + "sxx", s.sxx);
  a.put(p + "syy", s.syy);
  a.put(p + "sxy", s.sxy);
  a.put(p + "szz", s.szz);
  a.put(p + "reals", std::vector<double>{s.local_damping, s.timestep_safety, s.in_situ_xx,
                                         s.in_situ_yy, s.in_situ_xy, s.in_situ_zz, s.dt, s.dt_limit,
                                         s.ratio_mean, s.ratio_max, s.ratio_local});
  a.put(p + "integers",
        std::vector<std::int64_t>{s.n_zones, s.mass_mode, s.ratio_interval, s.total_steps,
                                  s.have_step_forces ? 1 : 0, s.timestep_dirty ? 1 : 0});
}

continuum::GridState load_grid(const std::string& p, const dem::StateArchive& a) {
  continuum::GridState s;
  s.node_x = a.reals(p + "node_x");
  s.node_y = a.reals(p + "node_y");
  s.u = a.reals(p + "u");
  s.v = a.reals(p + "v");
  s.f = a.reals(p + "f");
  s.f_ext = a.reals(p + "f_ext");
  s.f_step = a.reals(p + "f_step");
  s.target_u = a.reals(p + "target_u");
  s.fixed = a.bytes(p + "fixed");
  s.added_stiffness = a.reals(p + "added_stiffness");
  s.stiffness_bound = a.reals(p + "stiffness_bound");
  s.mass = a.reals(p + "mass");
  s.applied_force = a.reals(p + "applied_force");
  s.sxx = a.reals(p + "sxx");
  s.syy = a.reals(p + "syy");
  s.sxy = a.reals(p + "sxy");
  s.szz = a.reals(p + "szz");
  const auto& r = a.reals(p + "reals", 11);
  s.local_damping = r[0], s.timestep_safety = r[1];
  s.in_situ_xx = r[2], s.in_situ_yy = r[3], s.in_situ_xy = r[4], s.in_situ_zz = r[5];
  s.dt = r[6], s.dt_limit = r[7];
  s.ratio_mean = r[8], s.ratio_max = r[9], s.ratio_local = r[10];
  const auto& n = a.integers(p + "integers", 6);
  s.n_zones = n[0];
  s.mass_mode = static_cast<int>(n[1]);
  s.ratio_interval = static_cast<int>(n[2]);
  s.total_steps = n[3];
  s.have_step_forces = n[4] != 0;
  s.timestep_dirty = n[5] != 0;
  return s;
}

// ---- coupling and servo states (coupling_state.hpp) ----

void save_coupling(const coupling::CouplingState& s, const std::string& p, dem::StateArchive& a) {
  a.put(p + "integers", std::vector<std::int64_t>{
                            s.stiffness_interval, static_cast<std::int64_t>(s.n_cycles),
                            s.grid_governs ? 1 : 0, static_cast<std::int64_t>(s.n_mismatched),
                            s.exchange_interval, static_cast<std::int64_t>(s.exchange_cycles)});
  a.put(p + "reals",
        std::vector<double>{s.dt, s.user_dem_timestep, s.dem_timestep, s.cost_dem, s.cost_grid,
                            s.cost_coupling, s.last_power_segments, s.last_power_nodes,
                            s.segment_work, s.node_work, s.max_power_mismatch});
  a.put(p + "node_fx", s.node_fx);
  a.put(p + "node_fy", s.node_fy);
  a.put(p + "node_stiffness", s.node_stiffness);
  a.put(p + "cycle_stiffness", s.cycle_stiffness);
  a.put(p + "max_stiffness", s.max_stiffness);
}

coupling::CouplingState load_coupling(const std::string& p, const dem::StateArchive& a) {
  coupling::CouplingState s;
  const auto& n = a.integers(p + "integers", 6);
  if (n[1] < 0 || n[3] < 0 || n[5] < 0)
    throw dem::StateError("'" + p + "integers': negative cycle count");
  s.stiffness_interval = static_cast<int>(n[0]);
  s.n_cycles = static_cast<std::uint64_t>(n[1]);
  s.grid_governs = n[2] != 0;
  s.n_mismatched = static_cast<std::uint64_t>(n[3]);
  s.exchange_interval = static_cast<int>(n[4]);
  s.exchange_cycles = static_cast<std::uint64_t>(n[5]);
  const auto& r = a.reals(p + "reals", 11);
  s.dt = r[0], s.user_dem_timestep = r[1], s.dem_timestep = r[2];
  s.cost_dem = r[3], s.cost_grid = r[4], s.cost_coupling = r[5];
  s.last_power_segments = r[6], s.last_power_nodes = r[7];
  s.segment_work = r[8], s.node_work = r[9], s.max_power_mismatch = r[10];
  s.node_fx = a.reals(p + "node_fx");
  s.node_fy = a.reals(p + "node_fy");
  s.node_stiffness = a.reals(p + "node_stiffness");
  s.cycle_stiffness = a.reals(p + "cycle_stiffness");
  s.max_stiffness = a.reals(p + "max_stiffness");
  return s;
}

void save_servo(const coupling::BoxServoState& s, const std::string& p, dem::StateArchive& a) {
  std::vector<double> r(s.box.begin(), s.box.end());
  r.insert(r.end(), s.velocity.begin(), s.velocity.end());
  r.insert(r.end(), s.stress.begin(), s.stress.end());
  r.insert(r.end(), {s.sigma_x, s.sigma_y, s.gain, s.max_velocity, s.last_time});
  a.put(p + "reals", r);
  a.put(p + "started", std::vector<std::uint8_t>{std::uint8_t(s.started ? 1 : 0)});
}

coupling::BoxServoState load_servo(const std::string& p, const dem::StateArchive& a) {
  coupling::BoxServoState s;
  const auto& r = a.reals(p + "reals", 17);
  std::copy(r.begin(), r.begin() + 4, s.box.begin());
  std::copy(r.begin() + 4, r.begin() + 8, s.velocity.begin());
  std::copy(r.begin() + 8, r.begin() + 12, s.stress.begin());
  s.sigma_x = r[12], s.sigma_y = r[13], s.gain = r[14], s.max_velocity = r[15];
  s.last_time = r[16];
  s.started = a.bytes(p + "started", 1)[0] != 0;
  return s;
}

// The ring region's servo (ring_servo.hpp): "ring_reals", so a square's checkpoint (whose
// "servo/reals" holds a BoxServoState) is refused by a ring run and the other way round.
void save_ring_servo(const coupling::RingServoState& s, const std::string& p,
                     dem::StateArchive& a) {
  std::vector<double> r(s.stretch.begin(), s.stretch.end());
  r.insert(r.end(), s.velocity.begin(), s.velocity.end());
  r.insert(r.end(), s.stress.begin(), s.stress.end());
  r.insert(r.end(), {s.sigma_x, s.sigma_y, s.gain, s.max_velocity, s.last_time});
  a.put(p + "ring_reals", r);
  a.put(p + "started", std::vector<std::uint8_t>{std::uint8_t(s.started ? 1 : 0)});
}

coupling::RingServoState load_ring_servo(const std::string& p, const dem::StateArchive& a) {
  coupling::RingServoState s;
  const auto& r = a.reals(p + "ring_reals", 14);
  std::copy(r.begin(), r.begin() + 3, s.stretch.begin());
  std::copy(r.begin() + 3, r.begin() + 6, s.velocity.begin());
  std::copy(r.begin() + 6, r.begin() + 9, s.stress.begin());
  s.sigma_x = r[9], s.sigma_y = r[10], s.gain = r[11], s.max_velocity = r[12];
  s.last_time = r[13];
  s.started = a.bytes(p + "started", 1)[0] != 0;
  return s;
}

// ---- the packing ----

void save_packing(const dem::Packing& pk, const std::string& p, dem::StateArchive& a) {
  a.put(p + "x", pk.x);
  a.put(p + "y", pk.y);
  a.put(p + "radius", pk.radius);
  const dem::GenesisReport& r = pk.report;
  a.put(p + "reals",
        std::vector<double>{pk.parameters.width, pk.parameters.height, r.porosity,
                            r.mean_coordination, r.fabric_ratio, r.mean_stress, r.floater_fraction,
                            r.mean_stress_after_release, r.wall_seconds, r.cpu_seconds});
  a.put(p + "integers",
        std::vector<std::int64_t>{
            static_cast<std::int64_t>(r.n_particles), static_cast<std::int64_t>(r.n_steps),
            r.n_stress_iterations, static_cast<std::int64_t>(r.n_flat_joints),
            static_cast<std::int64_t>(r.n_bonded), static_cast<std::int64_t>(r.n_gapped),
            static_cast<std::int64_t>(r.n_slit), static_cast<std::int64_t>(r.n_smooth_joints),
            static_cast<std::int64_t>(r.n_smooth_joints_gapped)});
}

dem::Packing load_packing(const std::string& p, const dem::StateArchive& a,
                          const dem::GenesisParameters& genesis) {
  dem::Packing pk;
  pk.parameters = genesis;
  pk.x = a.reals(p + "x");
  pk.y = a.reals(p + "y", pk.x.size());
  pk.radius = a.reals(p + "radius", pk.x.size());
  const auto& v = a.reals(p + "reals", 10);
  pk.parameters.width = v[0], pk.parameters.height = v[1];
  dem::GenesisReport& r = pk.report;
  r.porosity = v[2], r.mean_coordination = v[3], r.fabric_ratio = v[4], r.mean_stress = v[5];
  r.floater_fraction = v[6], r.mean_stress_after_release = v[7];
  r.wall_seconds = v[8], r.cpu_seconds = v[9];
  const auto& n = a.integers(p + "integers", 9);
  if (std::any_of(n.begin(), n.end(), [](std::int64_t k) { return k < 0; }))
    throw dem::StateError("'" + p + "integers': negative count");
  r.n_particles = static_cast<std::size_t>(n[0]);
  r.n_steps = static_cast<std::size_t>(n[1]);
  r.n_stress_iterations = static_cast<int>(n[2]);
  r.n_flat_joints = static_cast<std::size_t>(n[3]);
  r.n_bonded = static_cast<std::size_t>(n[4]);
  r.n_gapped = static_cast<std::size_t>(n[5]);
  r.n_slit = static_cast<std::size_t>(n[6]);
  r.n_smooth_joints = static_cast<std::size_t>(n[7]);
  r.n_smooth_joints_gapped = static_cast<std::size_t>(n[8]);
  return pk;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (b < text.size()) {
    const std::size_t e = text.find('\n', b);
    out.push_back(text.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos)
      break;
    b = e + 1;
  }
  return out;
}

} // namespace

// ---- TunnelCheckpoint ----

TunnelCheckpoint::TunnelCheckpoint(SpecimenCheckpoint ck, std::int64_t stop_at_step)
    : ck_(std::move(ck)), stop_at_step_(stop_at_step) {
  if (!(ck_.enabled && ck_.restart && std::filesystem::exists(ck_.file)))
    return;
  const Checkpoint c = Checkpoint::load(ck_.file);
  check_specimen_checkpoint(c, ck_); // specimen "tunnel", code version, case
  const std::vector<std::string> attributes = c.attribute_names();
  if (!c.has("tunnel/phase") ||
      std::find(attributes.begin(), attributes.end(), "content") == attributes.end() ||
      c.attribute("content") != "tunnel")
    throw Hdf5Error(ck_.file.string() + ": a Stratum checkpoint but not of a tunnel run");
  loaded_ = get_archive(c, "");
  try {
    const std::int64_t p = loaded_->integer("tunnel/phase");
    if (p < 0 || p > static_cast<std::int64_t>(TunnelPhase::excavation))
      throw dem::StateError("'tunnel/phase' = " + std::to_string(p) + " is not a stage");
    phase_ = static_cast<TunnelPhase>(p);
    saved_names_ = split_lines(loaded_->text("tunnel/registered"));
    wall_before_ = loaded_->scalar("tunnel/wall_s");
    resumed_step_ = loaded_->integer("state/core/step");
    if (loaded_->has("coupling/integers"))
      loaded_coupling_ = load_coupling("coupling/", *loaded_);
  } catch (const dem::StateError& e) {
    throw Hdf5Error(ck_.file.string() + ": " + e.what());
  }
}

template <class F> void TunnelCheckpoint::restoring_(const char* what, F&& f) const {
  try {
    f();
  } catch (const dem::StateError& e) {
    throw Hdf5Error(ck_.file.string() + ": " + what + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    // The libraries' own checks (grid, coupling, servo): the state does not fit what this case
    // built (possible only with --allow-changed-case or a damaged file of a valid hash).
    throw Hdf5Error(ck_.file.string() + ": " + what + ": " + e.what() +
                    " (the checkpoint does not fit the simulation this case builds)");
  }
}

void TunnelCheckpoint::advance(TunnelPhase p) {
  phase_ = std::max(phase_, p);
}

dem::Packing TunnelCheckpoint::packing(const dem::GenesisParameters& genesis) const {
  if (!loaded_)
    throw std::logic_error("TunnelCheckpoint::packing: no checkpoint loaded");
  dem::Packing pk;
  restoring_("packing", [&] { pk = load_packing("packing/", *loaded_, genesis); });
  return pk;
}

void TunnelCheckpoint::add_(Tracked t) {
  for (const Tracked& o : tracked_)
    if (o.name == t.name)
      throw std::logic_error("TunnelCheckpoint: '" + t.name + "' registered twice");
  const std::string full = "tunnel/" + t.name;
  if (loaded_ && std::find(saved_names_.begin(), saved_names_.end(), t.name) != saved_names_.end())
    restoring_("run state", [&] { t.load(*loaded_, full); });
  tracked_.push_back(std::move(t));
}

void TunnelCheckpoint::attach(dem::RockSimulation& sim, dem::CrackLog& log, Servo servo) {
  if ((servo.box == nullptr) == (servo.ring == nullptr))
    throw std::logic_error("TunnelCheckpoint::attach: exactly one servo");
  sim_ = &sim, log_ = &log, servo_ = servo;
  if (!loaded_)
    return;
  restoring_("DEM state", [&] {
    // The archive's "state/" entries, prefix removed.
    dem::StateArchive st;
    const std::string pre = "state/";
    for (const auto& [n, v] : loaded_->all_reals())
      if (n.compare(0, pre.size(), pre) == 0)
        st.put(n.substr(pre.size()), v);
    for (const auto& [n, v] : loaded_->all_integers())
      if (n.compare(0, pre.size(), pre) == 0)
        st.put(n.substr(pre.size()), v);
    for (const auto& [n, v] : loaded_->all_bytes())
      if (n.compare(0, pre.size(), pre) == 0)
        st.put(n.substr(pre.size()), v);
    for (const auto& [n, v] : loaded_->all_texts())
      if (n.compare(0, pre.size(), pre) == 0)
        st.put_text(n.substr(pre.size()), v);
    sim.load_state(st);
  });
  restoring_("crack log", [&] { dem::load_crack_log(log, "cracks/", *loaded_); });
  restoring_("servo", [&] {
    if (servo.box)
      servo.box->restore(load_servo("servo/", *loaded_));
    else
      servo.ring->restore(load_ring_servo("servo/", *loaded_));
  });
}

void TunnelCheckpoint::attach_grid(continuum::ContinuumModel& grid) {
  grid_ = &grid;
  if (!loaded_ || !loaded_->has("grid/integers"))
    return;
  restoring_("grid state", [&] { grid.restore(load_grid("grid/", *loaded_)); });
}

const coupling::CouplingState* TunnelCheckpoint::coupling_state() const {
  return loaded_coupling_ ? &*loaded_coupling_ : nullptr;
}

void TunnelCheckpoint::attach_system(coupling::CoupledSystem& system) {
  system_ = &system;
}

double TunnelCheckpoint::wall_now_() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool TunnelCheckpoint::point() {
  if (!ck_.enabled || !sim_)
    return false;
  const bool stop =
      interrupt_requested() ||
      (stop_at_step_ >= 0 && static_cast<std::int64_t>(sim_->step_count()) >= stop_at_step_);
  // The wall clock every 64 cycles only (a cycle takes ~0.1-10 ms).
  const bool due = ck_.interval_s > 0.0 && (n_points_++ & 63) == 0 &&
                   wall_now_() - last_write_ >= ck_.interval_s;
  if (!stop && !due)
    return false;
  write_();
  last_write_ = wall_now_();
  return stop;
}

void TunnelCheckpoint::write_() {
  Checkpoint c;
  {
    dem::StateArchive state;
    sim_->save_state(state);
    put_archive(c, state, "state/");
  }
  dem::StateArchive a;
  dem::save_crack_log(*log_, "cracks/", a);
  if (packing_)
    save_packing(*packing_, "packing/", a);
  if (servo_.box)
    save_servo(servo_.box->state(), "servo/", a);
  else
    save_ring_servo(servo_.ring->state(), "servo/", a);
  if (grid_)
    save_grid(grid_->state(), "grid/", a);
  if (system_)
    save_coupling(system_->state(), "coupling/", a);
  a.put_integer("tunnel/phase", static_cast<std::int64_t>(phase_));
  a.put_scalar("tunnel/wall_s", wall_before_ + wall_now_());
  std::string names;
  for (const Tracked& t : tracked_) {
    t.save(a, "tunnel/" + t.name);
    names += t.name + "\n";
  }
  a.put_text("tunnel/registered", names);
  put_archive(c, a, "");
  c.set_attribute("content", "tunnel");
  c.set_attribute("phase", tunnel_phase_name(phase_));
  c.set_attribute("specimen", ck_.specimen);
  c.set_attribute("resolved_case", ck_.resolved_case);
  std::filesystem::create_directories(ck_.file.parent_path());
  c.save(ck_.file);
}

void TunnelCheckpoint::finish() {
  if (ck_.enabled)
    std::filesystem::remove(ck_.file); // the results are complete: the checkpoint is stale
}

} // namespace stratum::driver
