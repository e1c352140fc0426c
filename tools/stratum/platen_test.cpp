#include "platen_test.hpp"

#include "atomic_file.hpp"
#include "load_curve.hpp"
#include "vtk_output.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

namespace stratum::driver {

PlatenLoading read_platen_loading(Case& c, const PlatenLoading& defaults) {
  PlatenLoading L = defaults;
  L.platen_velocity = c.quantity("loading.platen_velocity", Dim::velocity, defaults.platen_velocity,
                                 Range::positive());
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
  L.balance_tolerance = c.quantity("monitor.balance_tolerance", Dim::dimensionless,
                                   defaults.balance_tolerance, Range::positive());
  L.ratio_tolerance = c.quantity("monitor.ratio_tolerance", Dim::dimensionless,
                                 defaults.ratio_tolerance, Range::positive());
  L.kinetic_tolerance = c.quantity("monitor.kinetic_tolerance", Dim::dimensionless,
                                   defaults.kinetic_tolerance, Range::positive());
  return L;
}

namespace {

StateCapture capture(const dem::RockSimulation& sim, const dem::CrackLog& log, double force,
                     double travel, const dem::StressRegion& region) {
  StateCapture c;
  c.valid = true;
  c.force = force;
  c.travel = travel;
  c.time = sim.time();
  c.step = static_cast<std::int64_t>(sim.step_count());
  c.particles = sim.particles();
  c.contacts = snapshot_contacts(sim);
  c.walls = sim.walls();
  c.n_cracks = log.n_events();
  c.centre_stress = sim.measure_stress(region);
  return c;
}

// The captures at geometric force levels (ratio kLevelRatio) between half the running maximum and
// the maximum: the one nearest to half the final peak is the 0.5 F_peak snapshot (within ±2.5 %).
constexpr double kLevelRatio = 1.05;
// Peak captures: at a new maximum, at most every kPeakCaptureSteps steps (the force changes by far
// less than the noise over so few steps near the peak) and only after a 0.2 % rise.
constexpr std::int64_t kPeakCaptureSteps = 200;

} // namespace

PlatenTestResult run_platen_test(dem::RockSimulation& sim, dem::CrackLog& log,
                                 const PlatenLoading& L, double cx, double half_width,
                                 const dem::StressRegion& region, const SampleExtra& extra,
                                 const std::function<void(const LoadSample&)>& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  PlatenTestResult r;
  auto& p = sim.particles();
  double ytop = -std::numeric_limits<double>::infinity();
  double ybot = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    ytop = std::max(ytop, p.y[i] + p.radius[i]);
    ybot = std::min(ybot, p.y[i] - p.radius[i]);
  }
  const dem::LinearModel platen{L.platen_modulus, 2.5, L.platen_friction};
  const std::size_t top =
      sim.walls().add_segment("top_platen", cx - half_width, ytop, cx + half_width, ytop, platen);
  const std::size_t bot = sim.walls().add_segment("bottom_platen", cx - half_width, ybot,
                                                  cx + half_width, ybot, platen);
  sim.request_rebuild();
  sim.settings().track_energy = L.track_energy;
  sim.batch<dem::FlatJointBatch>().crack_log = &log;
  sim.batch<dem::SmoothJointBatch>().crack_log = &log;
  r.reference = ReferencePositions::capture(p);

  PeakTracker tracker(static_cast<std::size_t>(L.filter_window), L.f_stop);
  // The same moving average of each platen's force, for the force balance (a few grains touch a
  // platen, so the raw per-step forces chatter far more than their difference means).
  PeakTracker top_filter(static_cast<std::size_t>(L.filter_window), L.f_stop);
  PeakTracker bottom_filter(static_cast<std::size_t>(L.filter_window), L.f_stop);
  const double t0 = sim.time();
  const double t_ramp = 2.0 * L.ramp_travel / L.platen_velocity;
  std::deque<StateCapture> levels;
  double next_level = 0.0, running_max = 0.0, peak_capture_force = 0.0;
  std::int64_t last_peak_capture = -kPeakCaptureSteps;
  std::int64_t below_steps = 0;
  double below_from = 0.0;
  for (std::int64_t s = 0;; ++s) {
    const double v = L.platen_velocity * std::min(1.0, (sim.time() - t0) / t_ramp);
    sim.walls()[top].vy = -v;
    sim.walls()[bot].vy = v;
    sim.step();
    const auto& wt = sim.walls()[top];
    const auto& wb = sim.walls()[bot];
    const double f_top = wt.force_y, f_bot = -wb.force_y;
    const double travel = wb.displacement_y - wt.displacement_y;
    tracker.add(travel, 0.5 * (f_top + f_bot));
    top_filter.add(travel, f_top);
    bottom_filter.add(travel, f_bot);
    const double ff = tracker.filtered();
    const bool new_max = ff > running_max;
    if (new_max)
      running_max = ff;
    if (ff > 0.0 && ff >= next_level) {
      levels.push_back(capture(sim, log, ff, travel, region));
      next_level = ff * kLevelRatio;
      while (!levels.empty() && levels.front().force < 0.5 * running_max / kLevelRatio)
        levels.pop_front();
    }
    if (new_max && ff > peak_capture_force * 1.002 && s - last_peak_capture >= kPeakCaptureSteps) {
      r.at_peak = capture(sim, log, ff, travel, region);
      peak_capture_force = ff;
      last_peak_capture = s;
    }
    const bool sample = s % L.sample_interval == 0;
    std::string stop;
    // The drop must last stop_confirm_steps: a grain under a platen that slips (e.g. on a joint
    // plane through the load point at beta = 0) drops one platen's force for a few hundred steps,
    // and the force recovers once the platen touches again.
    // and the force recovers once the platen touches the next grains, which takes a platen travel
    // of the order of the grain-height differences under the platen, so the drop is confirmed over
    // a travel too.
    const bool below = tracker.stop_reached() && tracker.peak_at() > 2.0 * L.ramp_travel;
    if (below && below_steps == 0)
      below_from = travel;
    below_steps = below ? below_steps + 1 : 0;
    if (below && below_steps >= L.stop_confirm_steps &&
        travel - below_from >= L.stop_confirm_travel)
      stop = "f_stop";
    else if (travel >= L.max_travel)
      stop = "max_travel";
    else if (s + 1 >= L.max_steps)
      stop = "max_steps";
    else if (interrupt_requested())
      stop = "interrupted";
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
    const double mean = 0.5 * (ls.force_top_filtered + ls.force_bottom_filtered);
    if (mean > 0.0)
      q.force_balance_error_max =
          std::max(q.force_balance_error_max,
                   std::abs(ls.force_top_filtered - ls.force_bottom_filtered) / mean);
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
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return r;
}

void write_platen_outputs(const std::filesystem::path& dir, const PlatenTestResult& r,
                          const dem::CrackLog& log, bool vtk, double crack_length) {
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
  std::string csv = "x_m,y_m,nx,ny,type,step,time_s\n";
  char buf[256];
  for (const auto& e : log.events()) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.6g,%.6g,%s,%lld,%.9g\n", e.x, e.y, e.nx, e.ny,
                  std::string(dem::crack_mode_name(e.mode)).c_str(), static_cast<long long>(e.step),
                  e.time);
    csv += buf;
  }
  write_file_atomically(dir / "cracks.csv", csv);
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
