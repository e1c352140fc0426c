#include "platen_test.hpp"

#include "atomic_file.hpp"
#include "crack_table.hpp"
#include "hdf5_output.hpp"
#include "load_curve.hpp"
#include "platen_test_speed.hpp"
#include "scenario.hpp"
#include "vtk_output.hpp"

#include "stratum/dem/thread_governor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <utility>

namespace stratum::driver {

PlatenLoading read_platen_loading(Case& c, const PlatenLoading& defaults) {
  PlatenLoading L = defaults;
  // Above 100 m/s (a few % of the P-wave speed of rock, ~3 km/s) a platen impacts the specimen:
  // that is no loading test, and a huge value is a typo (issue 9 "huge numbers").
  L.platen_velocity = c.quantity("loading.platen_velocity", Dim::velocity, defaults.platen_velocity,
                                 Range::left_open(0.0, 100.0));
  const std::string control =
      c.string("loading.platen_speed_control", std::string("constant"), {"constant", "adaptive"});
  L.adaptive_speed = control == "adaptive";
  // A cap only: the rule of platen_test_speed.hpp sets the speed; 10 v leaves it room on the
  // elastic branch and stays far below the 100 m/s impact bound.
  if (L.adaptive_speed)
    L.platen_velocity_max =
        c.quantity("loading.platen_velocity_max", Dim::velocity, 10.0 * L.platen_velocity,
                   Range::closed(L.platen_velocity, 100.0));
  else if (c.has("loading.platen_velocity_max"))
    c.fail("loading.platen_velocity_max",
           "is used only with loading.platen_speed_control = \"adaptive\"");
  L.ramp_travel =
      c.quantity("loading.ramp_travel", Dim::length, defaults.ramp_travel, Range::positive());
  L.platen_modulus =
      c.quantity("loading.platen_modulus", Dim::stress, defaults.platen_modulus, Range::positive());
  L.f_stop = c.quantity("loading.f_stop", Dim::dimensionless, defaults.f_stop,
                        Range{0.0, 1.0, true, true});
  L.max_travel =
      c.quantity("loading.max_travel", Dim::length, defaults.max_travel, Range::positive());
  L.filter_window =
      static_cast<int>(c.integer("loading.filter_window", defaults.filter_window, 1, 1'000'000));
  L.sample_interval = static_cast<int>(
      c.integer("loading.sample_interval", defaults.sample_interval, 1, 1'000'000));
  L.stop_confirm_steps =
      c.integer("loading.stop_confirm_steps", 5 * L.filter_window, 1, 100'000'000);
  L.stop_confirm_travel = c.quantity("loading.stop_confirm_travel", Dim::length,
                                     defaults.stop_confirm_travel, Range::non_negative());
  L.max_steps = c.integer("loading.max_steps", defaults.max_steps, 1);
  L.track_energy = c.boolean("monitor.energy", defaults.track_energy);
  L.timestep_safety = read_timestep_safety(c, defaults.timestep_safety);
  L.balance_tolerance = c.quantity("monitor.balance_tolerance", Dim::dimensionless,
                                   defaults.balance_tolerance, Range::positive());
  L.ratio_tolerance = c.quantity("monitor.ratio_tolerance", Dim::dimensionless,
                                 defaults.ratio_tolerance, Range::positive());
  L.kinetic_tolerance = c.quantity("monitor.kinetic_tolerance", Dim::dimensionless,
                                   defaults.kinetic_tolerance, Range::positive());
  return L;
}

namespace {

// Copies the state into `c`, replacing what it held; the copies are assignments, so c's vectors
// keep their storage (a disc makes ~470 captures of ~3 MB each: in fresh vectors, allocation and
// first-touch page faults were most of their 0.4 s).
void capture_into(StateCapture& c, const dem::RockSimulation& sim, const dem::CrackLog& log,
                  double force, double travel, const dem::StressRegion& region) {
  c.valid = true;
  c.force = force;
  c.travel = travel;
  c.time = sim.time();
  c.step = static_cast<std::int64_t>(sim.step_count());
  c.particles = sim.particles();
  snapshot_contacts_into(sim, c.contacts);
  c.walls = sim.walls();
  c.n_cracks = log.n_events();
  c.centre_stress = sim.measure_stress(region);
}

StateCapture capture(const dem::RockSimulation& sim, const dem::CrackLog& log, double force,
                     double travel, const dem::StressRegion& region) {
  StateCapture c;
  capture_into(c, sim, log, force, travel, region);
  return c;
}

// The captures at geometric force levels (ratio kLevelRatio) between half the running maximum and
// the maximum: the one nearest to half the final peak is the 0.5 F_peak snapshot (within ±2.5 %).
constexpr double kLevelRatio = 1.05;
// Peak captures: at a new maximum, at most every kPeakCaptureSteps steps (the force changes by far
// less than the noise over so few steps near the peak) and only after a 0.2 % rise.
constexpr std::int64_t kPeakCaptureSteps = 200;

} // namespace

namespace {

// ---- checkpoint of the loading loop (checkpoint_state.hpp) ----

// Everything the loop changes besides the simulation and the crack log.
struct LoopState {
  std::int64_t s = 0; // loop step
  double t0 = 0.0;    // simulated time at the start of the loading
  std::size_t top = 0, bot = 0;
  std::deque<StateCapture> levels;
  double next_level = 0.0, running_max = 0.0, peak_capture_force = 0.0;
  std::int64_t last_peak_capture = -kPeakCaptureSteps;
  std::int64_t below_steps = 0;
  double below_from = 0.0;
  double wall_before = 0.0; // wall seconds of the loading before this (re)start
};

void save_tracker(const PeakTracker& t, const std::string& prefix, dem::StateArchive& a) {
  const PeakTracker::State st = t.state();
  a.put(prefix + "ring", st.ring);
  a.put(prefix + "position", std::vector<std::int64_t>{static_cast<std::int64_t>(st.next),
                                                       static_cast<std::int64_t>(st.count)});
  a.put(prefix + "values", std::vector<double>{st.sum, st.filtered, st.peak, st.peak_at});
}

void load_tracker(PeakTracker& t, const std::string& prefix, const dem::StateArchive& a) {
  PeakTracker::State st;
  st.ring = a.reals(prefix + "ring");
  const auto& pos = a.integers(prefix + "position", 2);
  const auto& v = a.reals(prefix + "values", 4);
  st.next = static_cast<std::size_t>(std::max<std::int64_t>(0, pos[0]));
  st.count = static_cast<std::size_t>(std::max<std::int64_t>(0, pos[1]));
  st.sum = v[0], st.filtered = v[1], st.peak = v[2], st.peak_at = v[3];
  try {
    t.restore(st);
  } catch (const std::invalid_argument& e) {
    throw dem::StateError(prefix + ": " + e.what() + " (loading.filter_window changed?)");
  }
}

void save_capture(const StateCapture& c, const std::string& prefix, dem::StateArchive& a) {
  a.put(prefix + "values",
        std::vector<double>{c.valid ? 1.0 : 0.0, c.force, c.travel, c.time, c.centre_stress.xx,
                            c.centre_stress.xy, c.centre_stress.yx, c.centre_stress.yy});
  a.put(prefix + "counts",
        std::vector<std::int64_t>{c.step, static_cast<std::int64_t>(c.n_cracks)});
  if (!c.valid)
    return;
  c.particles.save_state(prefix + "particles/", a);
  dem::save_walls(c.walls, prefix + "walls/", a);
  const ContactSnapshot& k = c.contacts;
  a.put(prefix + "contacts/i1", std::vector<std::int64_t>(k.i1.begin(), k.i1.end()));
  a.put(prefix + "contacts/i2", std::vector<std::int64_t>(k.i2.begin(), k.i2.end()));
  a.put(prefix + "contacts/id1", k.id1);
  a.put(prefix + "contacts/id2", k.id2);
  a.put(prefix + "contacts/fx", k.fx);
  a.put(prefix + "contacts/fy", k.fy);
  a.put(prefix + "contacts/model", k.model);
  a.put(prefix + "contacts/bond_state", k.bond_state);
  a.put(prefix + "contacts/forces_valid",
        std::vector<std::uint8_t>{std::uint8_t(k.forces_valid ? 1 : 0)});
}

StateCapture load_capture(const std::string& prefix, const dem::StateArchive& a) {
  StateCapture c;
  const auto& v = a.reals(prefix + "values", 8);
  const auto& n = a.integers(prefix + "counts", 2);
  c.valid = v[0] != 0.0;
  c.force = v[1], c.travel = v[2], c.time = v[3];
  c.centre_stress = dem::Stress2D{v[4], v[5], v[6], v[7]};
  c.step = n[0];
  c.n_cracks = static_cast<std::size_t>(std::max<std::int64_t>(0, n[1]));
  if (!c.valid)
    return c;
  c.particles.load_state(prefix + "particles/", a);
  dem::load_walls(c.walls, prefix + "walls/", a);
  ContactSnapshot& k = c.contacts;
  const auto& i1 = a.integers(prefix + "contacts/i1");
  const std::size_t m = i1.size();
  const auto& i2 = a.integers(prefix + "contacts/i2", m);
  for (std::size_t j = 0; j < m; ++j) {
    if (i1[j] < 0 || i2[j] < 0 ||
        static_cast<std::size_t>(std::max(i1[j], i2[j])) >= c.particles.size())
      throw dem::StateError(prefix + "contacts: contact " + std::to_string(j) +
                            " names a particle outside the capture");
    k.i1.push_back(static_cast<std::uint32_t>(i1[j]));
    k.i2.push_back(static_cast<std::uint32_t>(i2[j]));
  }
  k.id1 = a.integers(prefix + "contacts/id1", m);
  k.id2 = a.integers(prefix + "contacts/id2", m);
  k.fx = a.reals(prefix + "contacts/fx", m);
  k.fy = a.reals(prefix + "contacts/fy", m);
  k.model = a.bytes(prefix + "contacts/model", m);
  k.bond_state = a.bytes(prefix + "contacts/bond_state", m);
  k.forces_valid = a.bytes(prefix + "contacts/forces_valid", 1)[0] != 0;
  return c;
}

void save_curve_state(const std::vector<LoadSample>& curve, const std::string& prefix,
                      dem::StateArchive& a) {
  constexpr std::size_t n_reals = 11;
  std::vector<double> r;
  std::vector<std::int64_t> ints;
  r.reserve(n_reals * curve.size());
  for (const LoadSample& x : curve) {
    const double v[n_reals] = {x.time,
                               x.travel,
                               x.force_top,
                               x.force_bottom,
                               x.force_filtered,
                               x.force_top_filtered,
                               x.force_bottom_filtered,
                               x.unbalanced_ratio,
                               x.kinetic,
                               x.strain,
                               x.lateral};
    r.insert(r.end(), v, v + n_reals);
    ints.push_back(x.step);
    ints.push_back(static_cast<std::int64_t>(x.n_cracks));
  }
  a.put(prefix + "reals", r);
  a.put(prefix + "integers", ints);
}

std::vector<LoadSample> load_curve_state(const std::string& prefix, const dem::StateArchive& a) {
  constexpr std::size_t n_reals = 11;
  const auto& ints = a.integers(prefix + "integers");
  const std::size_t n = ints.size() / 2;
  const auto& r = a.reals(prefix + "reals", n_reals * n);
  std::vector<LoadSample> curve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double* v = r.data() + n_reals * k;
    LoadSample& x = curve[k];
    x.time = v[0], x.travel = v[1], x.force_top = v[2], x.force_bottom = v[3];
    x.force_filtered = v[4], x.force_top_filtered = v[5], x.force_bottom_filtered = v[6];
    x.unbalanced_ratio = v[7], x.kinetic = v[8], x.strain = v[9], x.lateral = v[10];
    x.step = ints[2 * k];
    x.n_cracks = static_cast<std::size_t>(std::max<std::int64_t>(0, ints[2 * k + 1]));
  }
  return curve;
}

// The specimen checkpoint: the simulation, the crack log and the loop (prefixes state/, cracks/,
// platen/).
void write_checkpoint(const SpecimenCheckpoint& ck, const dem::RockSimulation& sim,
                      const dem::CrackLog& log, const LoopState& st, const PeakTracker& tracker,
                      const PeakTracker& top_filter, const PeakTracker& bottom_filter,
                      const PlatenSpeedControl& speed, const PlatenTestResult& r, double wall_now) {
  Checkpoint c;
  {
    dem::StateArchive state;
    sim.save_state(state);
    put_archive(c, state, "state/");
  }
  dem::StateArchive a;
  dem::save_crack_log(log, "cracks/", a);
  a.put("platen/integers",
        std::vector<std::int64_t>{st.s, static_cast<std::int64_t>(st.top),
                                  static_cast<std::int64_t>(st.bot), st.last_peak_capture,
                                  st.below_steps, static_cast<std::int64_t>(st.levels.size())});
  a.put("platen/reals", std::vector<double>{st.t0, st.next_level, st.running_max,
                                            st.peak_capture_force, st.below_from, wall_now});
  const PlatenSpeedControl::State sp = speed.state();
  a.put("platen/speed",
        std::vector<double>{sp.v, sp.v_peak, sp.latched_travel, sp.latched ? 1.0 : 0.0});
  save_tracker(tracker, "platen/tracker/", a);
  save_tracker(top_filter, "platen/top_filter/", a);
  save_tracker(bottom_filter, "platen/bottom_filter/", a);
  for (std::size_t k = 0; k < st.levels.size(); ++k)
    save_capture(st.levels[k], "platen/levels/" + std::to_string(k) + "/", a);
  save_capture(r.at_peak, "platen/at_peak/", a);
  save_curve_state(r.curve, "platen/curve/", a);
  a.put("platen/reference/x", r.reference.x);
  a.put("platen/reference/y", r.reference.y);
  put_archive(c, a, "");
  c.set_attribute("content", "specimen");
  c.set_attribute("specimen", ck.specimen);
  c.set_attribute("resolved_case", ck.resolved_case);
  std::filesystem::create_directories(ck.file.parent_path());
  c.save(ck.file);
}

void read_checkpoint(const SpecimenCheckpoint& ck, dem::RockSimulation& sim, dem::CrackLog& log,
                     LoopState& st, PeakTracker& tracker, PeakTracker& top_filter,
                     PeakTracker& bottom_filter, PlatenSpeedControl& speed, PlatenTestResult& r) {
  const Checkpoint c = Checkpoint::load(ck.file);
  check_specimen_checkpoint(c, ck);
  const dem::StateArchive a = get_archive(c, "");
  try {
    sim.load_state(get_archive(c, "state/"));
    dem::load_crack_log(log, "cracks/", a);
    const auto& n = a.integers("platen/integers", 6);
    const auto& v = a.reals("platen/reals", 6);
    st.s = n[0];
    st.top = static_cast<std::size_t>(n[1]);
    st.bot = static_cast<std::size_t>(n[2]);
    if (st.top >= sim.walls().size() || st.bot >= sim.walls().size())
      throw dem::StateError("platen/integers: platen wall index outside the wall set");
    st.last_peak_capture = n[3];
    st.below_steps = n[4];
    st.t0 = v[0], st.next_level = v[1], st.running_max = v[2], st.peak_capture_force = v[3];
    st.below_from = v[4], st.wall_before = v[5];
    // A checkpoint written before the adaptive speed has no platen/speed; its run was at the
    // constant speed, which the control recomputes from the time alone.
    if (a.has("platen/speed")) {
      const auto& sp = a.reals("platen/speed", 4);
      speed.restore({sp[0], sp[1], sp[2], sp[3] != 0.0});
    }
    load_tracker(tracker, "platen/tracker/", a);
    load_tracker(top_filter, "platen/top_filter/", a);
    load_tracker(bottom_filter, "platen/bottom_filter/", a);
    st.levels.clear();
    for (std::int64_t k = 0; k < n[5]; ++k)
      st.levels.push_back(load_capture("platen/levels/" + std::to_string(k) + "/", a));
    r.at_peak = load_capture("platen/at_peak/", a);
    r.curve = load_curve_state("platen/curve/", a);
    r.reference.x = a.reals("platen/reference/x", sim.particles().size());
    r.reference.y = a.reals("platen/reference/y", sim.particles().size());
  } catch (const dem::StateError& e) {
    throw Hdf5Error(ck.file.string() + ": " + e.what());
  }
}

} // namespace

PlatenTestResult run_platen_test(dem::RockSimulation& sim, dem::CrackLog& log,
                                 const PlatenLoading& L, double cx, double half_width,
                                 const dem::StressRegion& region, const SampleExtra& extra,
                                 const std::function<void(const LoadSample&)>& progress,
                                 const SpecimenCheckpoint& ck,
                                 const std::function<int()>& dem_threads_now) {
  const auto t_start = std::chrono::steady_clock::now();
  auto wall_since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  PlatenTestResult r;
  PeakTracker tracker(static_cast<std::size_t>(L.filter_window), L.f_stop);
  // The same moving average of each platen's force, for the force balance (a few grains touch a
  // platen, so the raw per-step forces chatter far more than their difference means).
  PeakTracker top_filter(static_cast<std::size_t>(L.filter_window), L.f_stop);
  PeakTracker bottom_filter(static_cast<std::size_t>(L.filter_window), L.f_stop);
  PlatenSpeedControl speed(PlatenSpeedRule{L.adaptive_speed, L.platen_velocity,
                                           L.platen_velocity_max, L.ramp_travel,
                                           L.balance_tolerance});
  LoopState st;
  if (ck.enabled && ck.restart && std::filesystem::exists(ck.file)) {
    // Continue a checkpointed run (the simulation was built from the same case, so models,
    // settings and the new-pair policy are those of the run that wrote the checkpoint).
    read_checkpoint(ck, sim, log, st, tracker, top_filter, bottom_filter, speed, r);
    r.resumed_at_step = st.s;
  } else {
    auto& p = sim.particles();
    double ytop = -std::numeric_limits<double>::infinity();
    double ybot = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i) {
      ytop = std::max(ytop, p.y[i] + p.radius[i]);
      ybot = std::min(ybot, p.y[i] - p.radius[i]);
    }
    const dem::LinearModel platen{L.platen_modulus, 2.5, L.platen_friction};
    st.top =
        sim.walls().add_segment("top_platen", cx - half_width, ytop, cx + half_width, ytop, platen);
    st.bot = sim.walls().add_segment("bottom_platen", cx - half_width, ybot, cx + half_width, ybot,
                                     platen);
    sim.request_rebuild();
    r.reference = ReferencePositions::capture(p);
    st.t0 = sim.time();
  }
  sim.settings().track_energy = L.track_energy;
  sim.settings().safety_factor = L.timestep_safety;
  sim.batch<dem::FlatJointBatch>().crack_log = &log;
  sim.batch<dem::SmoothJointBatch>().crack_log = &log;
  const std::size_t top = st.top, bot = st.bot;
  const double t0 = st.t0;
  std::deque<StateCapture>& levels = st.levels;
  StateCapture spare;           // the storage of the last dropped level capture (capture_into)
  double last_checkpoint = 0.0; // wall seconds since t_start
  // More than one DEM thread (run.dem_threads > 1, or 0 for a disc that runs alone or outlives
  // the run's other specimens, dem_threads_now): kept only while it is measured to be faster
  // (dem/thread_governor.hpp; the steps are the same bitwise).
  dem::ThreadGovernor threads(dem_threads_now ? dem_threads_now() : sim.settings().n_threads);
  for (std::int64_t& s = st.s;; ++s) {
    if (ck.enabled) {
      // At the start of a step the loop state is complete: a checkpoint here continues bitwise.
      // The wall clock is read every 256 steps only (a step takes ~0.1-10 ms).
      const bool stop_now = interrupt_requested() || s == ck.stop_at_step;
      const bool due = ck.interval_s > 0.0 && (s & 255) == 0 &&
                       wall_since_start() - last_checkpoint >= ck.interval_s;
      if (stop_now || due) {
        write_checkpoint(ck, sim, log, st, tracker, top_filter, bottom_filter, speed, r,
                         st.wall_before + wall_since_start());
        last_checkpoint = wall_since_start();
        r.checkpoint_step = s;
      }
      if (stop_now) {
        r.stop_reason = "interrupted";
        r.steps = s;
        r.wall_s = st.wall_before + wall_since_start();
        return r;
      }
    }
    // The speed rule (platen_test_speed.hpp) reads the state after the previous step: the
    // moving-average force imbalance and whether a bond has broken during the loading.
    const double imbalance = platen_imbalance(top_filter.filtered(), bottom_filter.filtered());
    const double travel_before = sim.walls()[bot].displacement_y - sim.walls()[top].displacement_y;
    // `log` records the cracks of this loading only (the batches write to it from here on).
    const double v =
        speed.next(sim.time() - t0, sim.timestep(), travel_before, imbalance, log.n_events() > 0);
    sim.walls()[top].vy = -v;
    sim.walls()[bot].vy = v;
    // The state energies (kinetic, strain) are read only by the sample rows, so they are evaluated
    // on the steps that write one (Simulation::step(bool)) instead of summing the strain of every
    // FJ element on every step (the snapshot kernel was half the CPU of a 50 mm disc, perf). The
    // forces are the same bitwise; a row written at the stop between two samples carries the
    // energies of the last sample (it is post-peak: no quasi-static check reads it).
    const bool sample = s % L.sample_interval == 0;
    // The path integrals of the energy budget (damping, friction, boundary work) are read by
    // nobody here, so the energy bookkeeping runs on the sample steps only: the other steps take
    // the kernels without it (8 % of a flat-joint step, `stratum bench dem`), whose forces,
    // histories and breaks are the same bitwise.
    sim.settings().track_energy = L.track_energy && sample;
    if (dem_threads_now && (s & 1023) == 0)
      threads.set_max_threads(dem_threads_now());
    threads.timed_step(sim.settings().n_threads, [&] { sim.step(sample); });
    const auto& wt = sim.walls()[top];
    const auto& wb = sim.walls()[bot];
    const double f_top = wt.force_y, f_bot = -wb.force_y;
    const double travel = wb.displacement_y - wt.displacement_y;
    tracker.add(travel, 0.5 * (f_top + f_bot));
    top_filter.add(travel, f_top);
    bottom_filter.add(travel, f_bot);
    const double ff = tracker.filtered();
    const bool new_max = ff > st.running_max;
    if (new_max)
      st.running_max = ff;
    if (ff > 0.0 && ff >= st.next_level) {
      // A level dropped below half the running maximum lends its storage to the next one (one
      // level is added per step at most, so one spare is enough).
      levels.push_back(std::exchange(spare, StateCapture{}));
      capture_into(levels.back(), sim, log, ff, travel, region);
      st.next_level = ff * kLevelRatio;
      while (!levels.empty() && levels.front().force < 0.5 * st.running_max / kLevelRatio) {
        spare = std::move(levels.front());
        levels.pop_front();
      }
    }
    if (new_max && ff > st.peak_capture_force * 1.002 &&
        s - st.last_peak_capture >= kPeakCaptureSteps) {
      capture_into(r.at_peak, sim, log, ff, travel, region);
      st.peak_capture_force = ff;
      st.last_peak_capture = s;
    }
    std::string stop;
    // The drop must last stop_confirm_steps: a grain under a platen that slips (e.g. on a joint
    // plane through the load point at beta = 0) drops one platen's force for a few hundred steps,
    // and the force recovers once the platen touches the next grains, which takes a platen travel
    // of the order of the grain-height differences under the platen, so the drop is confirmed over
    // a travel too.
    const bool below = tracker.stop_reached() && tracker.peak_at() > 2.0 * L.ramp_travel;
    if (below && st.below_steps == 0)
      st.below_from = travel;
    st.below_steps = below ? st.below_steps + 1 : 0;
    if (below && st.below_steps >= L.stop_confirm_steps &&
        travel - st.below_from >= L.stop_confirm_travel)
      stop = "f_stop";
    else if (travel >= L.max_travel)
      stop = "max_travel";
    else if (s + 1 >= L.max_steps)
      stop = "max_steps";
    else if (!ck.enabled && interrupt_requested())
      stop = "interrupted"; // without checkpoints: stop here, with the results so far
    if (sample || !stop.empty()) {
      LoadSample ls;
      ls.step = static_cast<std::int64_t>(sim.step_count());
      ls.time = sim.time() - t0;
      ls.travel = travel;
      ls.force_top = f_top;
      ls.force_bottom = f_bot;
      ls.force_filtered = ff;
      ls.force_top_filtered = top_filter.filtered();
      ls.force_bottom_filtered = bottom_filter.filtered();
      ls.unbalanced_ratio = sim.unbalanced_force_ratio();
      ls.kinetic = sim.energy().kinetic;
      ls.strain = sim.energy().strain;
      ls.n_cracks = log.n_events();
      ls.lateral = extra ? extra(sim) : 0.0;
      r.curve.push_back(ls);
      if (progress && (s % 1000 == 0 || !stop.empty()))
        progress(ls);
    }
    if (!stop.empty()) {
      r.stop_reason = stop;
      r.steps = s + 1;
      r.at_stop = capture(sim, log, ff, travel, region);
      break;
    }
  }
  r.peak_force = tracker.peak();
  r.peak_travel = tracker.peak_at();
  r.platen_velocity_peak = speed.velocity_peak();
  r.quasi_static_from_travel = speed.latched_at_travel();
  // The level capture nearest to half the peak, on the pre-peak branch.
  double best = std::numeric_limits<double>::infinity();
  for (auto& c : levels) {
    if (c.travel <= r.peak_travel && std::abs(c.force - 0.5 * r.peak_force) < best) {
      best = std::abs(c.force - 0.5 * r.peak_force);
      r.half_peak = std::move(c);
    }
  }
  // Quasi-static measures (spec §1.6) on the pre-peak samples above half the peak.
  auto& q = r.quasi_static;
  std::size_t n = 0;
  for (const auto& ls : r.curve) {
    if (ls.travel > r.peak_travel)
      break;
    if (ls.force_filtered < 0.5 * r.peak_force)
      continue;
    q.force_balance_error_max =
        std::max(q.force_balance_error_max,
                 platen_imbalance(ls.force_top_filtered, ls.force_bottom_filtered));
    q.unbalanced_ratio_mean += ls.unbalanced_ratio;
    if (ls.strain > 0.0)
      q.kinetic_to_strain_max = std::max(q.kinetic_to_strain_max, ls.kinetic / ls.strain);
    ++n;
  }
  if (n > 0)
    q.unbalanced_ratio_mean /= static_cast<double>(n);
  char buf[256];
  if (q.force_balance_error_max > L.balance_tolerance) {
    std::snprintf(buf, sizeof buf,
                  "platen force imbalance %.3g > %.3g before the peak: loading is not quasi-static "
                  "(lower loading.platen_velocity)",
                  q.force_balance_error_max, L.balance_tolerance);
    q.warnings.emplace_back(buf);
  }
  if (q.unbalanced_ratio_mean > L.ratio_tolerance) {
    std::snprintf(buf, sizeof buf, "mean unbalanced-force ratio %.3g > %.3g before the peak",
                  q.unbalanced_ratio_mean, L.ratio_tolerance);
    q.warnings.emplace_back(buf);
  }
  if (L.track_energy && q.kinetic_to_strain_max > L.kinetic_tolerance) {
    std::snprintf(buf, sizeof buf, "kinetic/strain energy %.3g > %.3g before the peak",
                  q.kinetic_to_strain_max, L.kinetic_tolerance);
    q.warnings.emplace_back(buf);
  }
  if (r.stop_reason != "f_stop") {
    q.warnings.push_back("stopped by " + r.stop_reason + " before the force fell to f_stop·F_peak");
  }
  r.wall_s = st.wall_before + wall_since_start();
  return r;
}

namespace {

// results.h5 (docs/output.md "HDF5 results"): the histories of load_curve.csv / history.csv with
// units, and the final state (the capture at the stop, the crack log, the peak).
void write_results_h5(const std::filesystem::path& file, const PlatenTestResult& r,
                      const dem::CrackLog& log, const ResultsMeta& meta) {
  ResultsFile rf(file);
  rf.set_meta(meta.resolved_case, meta.seed);
  rf.define_history({{"step", "1"},
                     {"time", "s"},
                     {"travel", "m"},
                     {"force_top", "N/m"},
                     {"force_bottom", "N/m"},
                     {"force_filtered", "N/m"},
                     {"force_top_filtered", "N/m"},
                     {"force_bottom_filtered", "N/m"},
                     {"unbalanced_ratio", "1"},
                     {"kinetic_energy", "J/m"},
                     {"strain_energy", "J/m"},
                     {"n_cracks", "1"},
                     {"lateral_strain", "1"}});
  for (const auto& s : r.curve) {
    const double row[] = {static_cast<double>(s.step),
                          s.time,
                          s.travel,
                          s.force_top,
                          s.force_bottom,
                          s.force_filtered,
                          s.force_top_filtered,
                          s.force_bottom_filtered,
                          s.unbalanced_ratio,
                          s.kinetic,
                          s.strain,
                          static_cast<double>(s.n_cracks),
                          s.lateral};
    rf.append_history(row);
  }
  const std::int64_t counts[] = {r.steps, static_cast<std::int64_t>(log.n_events())};
  rf.set_final("steps", std::span<const std::int64_t>(counts, 1));
  rf.set_final("n_cracks", std::span<const std::int64_t>(counts + 1, 1));
  std::vector<std::int64_t> per_mode;
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
    per_mode.push_back(
        static_cast<std::int64_t>(log.n_element_cracks(static_cast<dem::CrackMode>(m))));
  rf.set_final("crack_counts", per_mode); // fj_tension, fj_shear, sj_tension, sj_shear
  const double peak[] = {r.peak_force, r.peak_travel};
  rf.set_final("peak_force", std::span<const double>(peak, 1), "N/m");
  rf.set_final("peak_travel", std::span<const double>(peak + 1, 1), "m");
  const StateCapture& c = r.at_stop;
  if (c.valid) {
    const double t[] = {c.time, c.force, c.travel};
    rf.set_final("time", std::span<const double>(t, 1), "s");
    rf.set_final("force_filtered", std::span<const double>(t + 1, 1), "N/m");
    rf.set_final("travel", std::span<const double>(t + 2, 1), "m");
    const dem::ParticleStore& p = c.particles;
    const std::size_t n = p.size();
    std::vector<double> pos(2 * n), vel(2 * n), force(2 * n), disp(2 * n);
    std::vector<std::int64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) {
      pos[2 * i] = p.x[i], pos[2 * i + 1] = p.y[i];
      vel[2 * i] = p.vx[i], vel[2 * i + 1] = p.vy[i];
      force[2 * i] = p.fx[i], force[2 * i + 1] = p.fy[i];
      const bool ref = p.id[i] < r.reference.x.size();
      disp[2 * i] = ref ? p.x[i] - r.reference.x[p.id[i]] : 0.0;
      disp[2 * i + 1] = ref ? p.y[i] - r.reference.y[p.id[i]] : 0.0;
      ids[i] = p.id[i];
    }
    rf.set_final("particles/id", ids);
    rf.set_final("particles/position", pos, "m", 2);
    rf.set_final("particles/radius", p.radius, "m");
    rf.set_final("particles/velocity", vel, "m/s", 2);
    rf.set_final("particles/displacement", disp, "m", 2);
    rf.set_final("particles/angular_velocity", p.omega, "rad/s");
    rf.set_final("particles/force", force, "N/m", 2);
    const ContactSnapshot& k = c.contacts;
    std::vector<double> fn(k.i1.size()), fs(k.i1.size());
    for (std::size_t j = 0; j < k.i1.size(); ++j) {
      // normal_force = F2.n (compression positive), shear_force = F2.t, as in contacts.vtp.
      const double dx = p.x[k.i2[j]] - p.x[k.i1[j]], dy = p.y[k.i2[j]] - p.y[k.i1[j]];
      const double d = std::hypot(dx, dy);
      const double nx = d > 0.0 ? dx / d : 1.0, ny = d > 0.0 ? dy / d : 0.0;
      fn[j] = k.fx[j] * nx + k.fy[j] * ny;
      fs[j] = -k.fx[j] * ny + k.fy[j] * nx;
    }
    rf.set_final("contacts/id1", k.id1);
    rf.set_final("contacts/id2", k.id2);
    rf.set_final("contacts/normal_force", fn, "N/m");
    rf.set_final("contacts/shear_force", fs, "N/m");
    rf.set_final("contacts/model", std::vector<std::int64_t>(k.model.begin(), k.model.end()));
    rf.set_final("contacts/bond_state",
                 std::vector<std::int64_t>(k.bond_state.begin(), k.bond_state.end()));
    std::vector<double> wf, wd;
    for (std::size_t w = 0; w < c.walls.size(); ++w) {
      wf.push_back(c.walls[w].force_x), wf.push_back(c.walls[w].force_y);
      wd.push_back(c.walls[w].displacement_x), wd.push_back(c.walls[w].displacement_y);
    }
    rf.set_final("walls/force", wf, "N/m", 2);
    rf.set_final("walls/displacement", wd, "m", 2);
  }
  const auto& ev = log.events();
  std::vector<double> cp, cn, ct;
  std::vector<std::int64_t> cm, ce, cs, cid;
  for (const auto& e : ev) {
    cp.push_back(e.x), cp.push_back(e.y);
    cn.push_back(e.nx), cn.push_back(e.ny);
    ct.push_back(e.time);
    cm.push_back(static_cast<std::int64_t>(e.mode));
    ce.push_back(e.element);
    cs.push_back(e.step);
    cid.push_back(static_cast<std::int64_t>(e.contact_id));
  }
  rf.set_final("cracks/position", cp, "m", 2);
  rf.set_final("cracks/normal", cn, "1", 2);
  rf.set_final("cracks/time", ct, "s");
  rf.set_final("cracks/type", cm);
  rf.set_final("cracks/element", ce);
  rf.set_final("cracks/step", cs);
  rf.set_final("cracks/contact_id", cid);
  rf.write();
}

} // namespace

void write_platen_outputs(const std::filesystem::path& dir, const PlatenTestResult& r,
                          const dem::CrackLog& log, bool vtk, double crack_length,
                          const ResultsMeta& meta) {
  std::filesystem::create_directories(dir);
  {
    HistoryCsv lc(dir / "load_curve.csv", {"step", "time_s", "travel_m", "force_top_N_per_m",
                                           "force_bottom_N_per_m", "force_filtered_N_per_m"});
    HistoryCsv h(dir / "history.csv",
                 {"step", "time_s", "travel_m", "force_top_N_per_m", "force_bottom_N_per_m",
                  "force_filtered_N_per_m", "unbalanced_ratio", "kinetic_J_per_m", "strain_J_per_m",
                  "n_cracks", "lateral_strain"});
    for (const auto& s : r.curve) {
      const double a[] = {static_cast<double>(s.step),
                          s.time,
                          s.travel,
                          s.force_top,
                          s.force_bottom,
                          s.force_filtered};
      lc.append(a);
      const double b[] = {static_cast<double>(s.step),
                          s.time,
                          s.travel,
                          s.force_top,
                          s.force_bottom,
                          s.force_filtered,
                          s.unbalanced_ratio,
                          s.kinetic,
                          s.strain,
                          static_cast<double>(s.n_cracks),
                          s.lateral};
      h.append(b);
    }
  }
  write_file_atomically(dir / "cracks.csv", crack_table_csv(log));
  write_results_h5(dir / "results.h5", r, log, meta);
  if (!vtk)
    return;
  const std::filesystem::path vdir = dir / "vtk";
  std::filesystem::create_directories(vdir);
  PvdSeries pp(dir / "particles.pvd"), pc(dir / "contacts.pvd"), pk(dir / "cracks.pvd"),
      pw(dir / "walls.pvd");
  const StateCapture* caps[] = {&r.half_peak, &r.at_peak, &r.at_stop};
  std::int64_t k = 0;
  for (const StateCapture* c : caps) {
    if (!c->valid)
      continue;
    dem::CrackLog part;
    for (std::size_t i = 0; i < c->n_cracks && i < log.events().size(); ++i)
      part.record(log.events()[i]);
    const auto fp = vdir / numbered_file_name("particles", k, "vtp");
    const auto fc = vdir / numbered_file_name("contacts", k, "vtp");
    const auto fk = vdir / numbered_file_name("cracks", k, "vtp");
    const auto fw = vdir / numbered_file_name("walls", k, "vtp");
    write_particles_vtp(fp, c->particles, c->time, &c->contacts, &r.reference);
    write_contacts_vtp(fc, c->particles, c->contacts, c->time);
    write_cracks_vtp(fk, part, crack_length, c->time);
    write_walls_vtp(fw, c->walls, c->time);
    pp.add(c->time, fp);
    pc.add(c->time, fc);
    pk.add(c->time, fk);
    pw.add(c->time, fw);
    ++k;
  }
}

} // namespace stratum::driver
