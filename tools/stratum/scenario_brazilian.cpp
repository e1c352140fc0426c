// kind = "brazilian" (issue 4; spec dem.md §7, §10.7; paper [P] §2, §4, §5).
//
//   stratum run cases/brazilian/basic.toml --out out/brazilian_basic
//   stratum run cases/default.toml --set test.seeds=[1,2,3]
//
// Genesis of the disc once per seed (spec §6.1), then for every β the joint set is rotated (not the
// platens, spec §7.1) and installed on a copy of that packing (build_rock_specimen), so one packing
// serves all angles of a seed and the FJ strengths are the same draw at every angle. Each disc is
// loaded between two frictionless platens (platen_test.hpp); σ_t = 2 F_peak/(π D) ([P] Eq. 1, t = 1
// in 2D), NFS = σ_β / max σ_β ([P] Eq. 2), mean ± sd over seeds, FJ/SJ × tension/shear crack counts
// (per element, spec §7.5), the pattern LA/NLA/MF (spec §7.6, fracture_pattern.hpp) and the trend
// I–V (nfs_trend.hpp). Specimens run in parallel (run.specimens_per_thread slots per thread, the
// DEM single-threaded per specimen while specimens share the process, run.dem_threads below); every
// result depends only on the inputs, not on the thread count (the DEM core is deterministic for
// any thread count).
#include "scenario_brazilian.hpp"

#include "fracture_pattern.hpp"
#include "json_reader.hpp"
#include "json_writer.hpp"
#include "load_curve.hpp"
#include "mpi_context.hpp"
#include "nfs_trend.hpp"
#include "specimen_packings.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace stratum::driver {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string disc_dir_name(double beta, std::int64_t seed) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "beta_%02d/seed_%lld", static_cast<int>(std::lround(beta * kDeg)),
                static_cast<long long>(seed));
  return buf;
}

} // namespace

BrazilianInputs read_brazilian_inputs(Case& c) {
  BrazilianInputs in;
  in.rock = read_rock(c);
  auto& g = in.genesis;
  g.shape = dem::VesselShape::circle;
  g.diameter = c.quantity("specimen.diameter", Dim::length, 50e-3, Range::positive());
  in.genesis_keys =
      read_specimen_packing(c, g, in.rock.density, in.rock.particle_contact.effective_modulus);
  check_grains_fit(c, "specimen.diameter", g.diameter, g, "the disc");
  check_particle_count(c, g, "specimen.diameter");
  in.weak_planes = c.boolean("specimen.weak_planes", true);
  in.joint_offset = c.quantity("specimen.joint_offset", Dim::length, 0.0);
  in.max_release_steps =
      static_cast<int>(c.integer("specimen.max_release_steps", 3000, 0, 10'000'000));
  std::vector<double> def_angles;
  for (int b = 0; b <= 90; b += 15)
    def_angles.push_back(b / kDeg);
  // β is the angle between the loading direction and the weak planes ([P] §1): 0..90° covers all.
  in.angles = c.quantity_list("test.angles", Dim::angle, def_angles,
                              Range::closed(0.0, std::numbers::pi / 2 + 1e-12));
  if (in.angles.empty())
    c.fail("test.angles", "needs at least one angle");
  in.seeds = c.integer_list("test.seeds", std::vector<std::int64_t>{1}, 1, 1'000'000'000);
  if (in.seeds.empty())
    c.fail("test.seeds", "needs at least one seed");
  check_distinct_specimens(c, in.angles, in.seeds, "test.angles", "test.seeds");
  PlatenLoading loading_defaults;
  loading_defaults.ramp_travel = 2e-6;
  loading_defaults.platen_modulus = in.rock.particle_contact.effective_modulus;
  loading_defaults.f_stop = 0.7;
  loading_defaults.max_travel = 0.02 * g.diameter;
  // 0.05 % of D (12.5 um for 25 mm): a grain slipping under a platen at beta = 0 (a joint plane
  // through the load point) drops the force below f_stop for a few um of travel before the platen
  // reaches the next grains (measured on the 25 mm basic disc).
  loading_defaults.stop_confirm_travel = 5e-4 * g.diameter;
  loading_defaults.max_steps = 3'000'000;
  in.loading = read_platen_loading(c, loading_defaults);
  const double mean_r = 0.5 * g.min_radius * (1.0 + g.radius_ratio);
  in.stress_radius =
      c.quantity("monitor.stress_radius", Dim::length, 5.0 * mean_r, Range::positive());
  if (in.stress_radius > 0.25 * g.diameter)
    c.fail("monitor.stress_radius", "must be at most D/4 (a centre measurement, spec §7.4)");
  in.vtk = c.boolean("output.vtk", true);
  // 0 (default): every thread of the rank for a disc (or genesis) that runs alone
  // (SpecimenTask::dem_threads), and for a disc's loading also the threads of the slots that have
  // run out of discs (SpecimenTask::dem_threads_now: the last disc of a curve uses both cores).
  // Both the genesis and the loading time their steps and keep a second thread only while it is
  // faster (dem::ThreadGovernor): on a shared machine whose other core is busy, two threads spin
  // at every barrier (the 50 mm genesis took 124 s wall on 2 threads against 20 s on 1 before the
  // genesis was governed).
  in.dem_threads = static_cast<int>(c.integer("run.dem_threads", 0, 0, 256));
  // Discs in flight per thread (default 2): a 7-angle 50 mm curve on 2 cores took 139.8 s with
  // four discs at a time on one thread each, against 146.2 s with two at a time and the last disc
  // alone on both cores (back to back; with a cross-core round trip of 300-400 ns a second thread
  // gains nothing, docs/cases.md). The discs end together instead of in four rounds; the per-disc
  // wall times in the summary are then those of discs that shared a core.
  in.specimens_per_thread =
      static_cast<int>(c.integer("run.specimens_per_thread", in.specimens_per_thread, 1, 16));
  in.checkpoint_interval = read_checkpoint_interval(c);
  c.finish();
  try {
    g.validate();
  } catch (const dem::InvalidParameter& e) {
    c.fail("specimen", e.what());
  }
  return in;
}

namespace {

// One disc: the rock specimen built on the packing of seed in.seeds[is] with the joint set at
// β = in.angles[ia], loaded between the platens; outputs under out_dir/beta_XX/seed_N/. nullopt:
// stopped by a signal before its results were complete.
std::optional<DiscResult> run_disc(const BrazilianInputs& in, const dem::Packing& pk,
                                   std::size_t ia, std::size_t is,
                                   const std::filesystem::path& out_dir, int dt,
                                   const std::function<void(const LoadSample&)>& progress,
                                   const std::function<int()>& dem_threads_now) {
  const double beta = in.angles[ia];
  const std::int64_t seed = in.seeds[is];
  const double mean_r = 0.5 * in.genesis.min_radius * (1.0 + in.genesis.radius_ratio);
  // After a signal, specimens not yet started are left for the restart (no checkpoint).
  if (in.checkpoint.enabled && interrupt_requested())
    return std::nullopt;
  const SpecimenCheckpoint ck = in.checkpoint.for_specimen(disc_dir_name(beta, seed));
  dem::RockSpecimenParameters rp;
  rp.particle_contact = in.rock.particle_contact;
  rp.flat_joint = in.rock.flat_joint;
  rp.installation = in.rock.installation;
  // Same strength and slit draws at every angle of a seed (paired comparison, spec §11b).
  rp.installation.strength_seed = 1'000'003ULL * static_cast<std::uint64_t>(seed) + 2;
  rp.installation.slit_seed = 1'000'033ULL * static_cast<std::uint64_t>(seed) + 3;
  rp.smooth_joint = in.rock.smooth_joint;
  if (in.weak_planes) {
    dem::JointSet js;
    js.angle = beta;
    js.spacing = in.rock.joint_spacing;
    js.offset = in.joint_offset;
    js.origin_x = in.genesis.center_x;
    js.origin_y = in.genesis.center_y;
    rp.joint_sets.push_back(js);
  }
  rp.n_threads = dt;
  rp.max_release_steps = in.max_release_steps;
  dem::GenesisReport rep = pk.report;
  auto sim = dem::build_rock_specimen(pk, rp, rep);
  dem::CrackLog log;
  const auto region =
      dem::StressRegion::circle(in.genesis.center_x, in.genesis.center_y, in.stress_radius);
  const PlatenTestResult pr =
      run_platen_test(*sim, log, in.loading, in.genesis.center_x, 0.6 * in.genesis.diameter, region,
                      nullptr, progress, ck, dem_threads_now);
  if (ck.enabled && pr.stop_reason == "interrupted")
    return std::nullopt; // its checkpoint is written; no results until the restart finishes it
  DiscResult d;
  d.beta = beta;
  d.seed = seed;
  d.n_particles = sim->particles().size();
  d.peak_force = pr.peak_force;
  d.sigma_t = brazilian_strength(pr.peak_force, in.genesis.diameter);
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
    d.counts[m] = log.n_element_cracks(static_cast<dem::CrackMode>(m));
  d.fj_fraction = log.n_events() > 0 ? log.flat_joint_fraction(true) : 0.0;
  // Each break weighted by the grain boundary it opens (spec §7.6 "fraction of its length"):
  // 2λ min(R)/N_r for an FJ element, 2λ̄ min(R) for an SJ (fracture_pattern.hpp).
  std::vector<CrackPoint> pts;
  pts.reserve(log.n_events());
  const dem::ParticleStore& ps = sim->particles();
  const double fj_width = 2.0 * rp.flat_joint.radius_multiplier / rp.flat_joint.n_elements;
  const double sj_width = 2.0 * rp.smooth_joint.radius_multiplier;
  for (const auto& e : log.events()) {
    const bool on_sj = e.mode == dem::CrackMode::smooth_joint_tension ||
                       e.mode == dem::CrackMode::smooth_joint_shear;
    const double r_min = std::min(ps.radius[ps.index_of(dem::pair_key_lo(e.contact_id))],
                                  ps.radius[ps.index_of(dem::pair_key_hi(e.contact_id))]);
    pts.push_back({e.x, e.y, on_sj, (on_sj ? sj_width : fj_width) * r_min});
  }
  const FracturePattern fp = classify_fracture_pattern(pts, 2.0 * mean_r);
  d.pattern = fp.pattern;
  d.f_path_sj = fp.f_path_sj;
  d.steps = pr.steps;
  d.wall_s = pr.wall_s;
  d.genesis_wall_s = pk.report.wall_seconds;
  d.stop_reason = pr.stop_reason;
  static_cast<PlatenRunMeasures&>(d) = PlatenRunMeasures::of(pr);
  if (pr.half_peak.valid && pr.half_peak.force > 0.0) {
    const double st = brazilian_strength(pr.half_peak.force, in.genesis.diameter);
    const auto& s = pr.half_peak.centre_stress;
    d.centre_sxx_over_sigma_t = -s.xx / st;
    d.centre_syy_over_sxx = s.xx != 0.0 ? s.yy / s.xx : 0.0;
  }
  write_platen_outputs(out_dir / disc_dir_name(beta, seed), pr, log, in.vtk, 2.0 * mean_r,
                       ResultsMeta{in.checkpoint.resolved_case, static_cast<std::uint64_t>(seed)});
  if (ck.enabled)
    std::filesystem::remove(ck.file); // the results are complete: the checkpoint is stale
  d.n_crack_events = log.n_events();
  return d;
}

std::string disc_result_json(const DiscResult& d, const std::string& specimen,
                             const std::string& fingerprint) {
  JsonWriter j;
  j.begin_object()
      .field("specimen", specimen)
      .field("case_fingerprint", fingerprint)
      .field("beta_rad", d.beta)
      .field("beta_deg", d.beta * kDeg)
      .field("seed", d.seed)
      .field("peak_force_N_per_m", d.peak_force)
      .field("sigma_t_Pa", d.sigma_t)
      .field("n_particles", d.n_particles);
  j.key("crack_counts").begin_object();
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
    j.field(std::string(dem::crack_mode_name(static_cast<dem::CrackMode>(m))), d.counts[m]);
  j.end_object();
  j.field("n_crack_events", d.n_crack_events)
      .field("fj_crack_fraction", d.fj_fraction)
      .field("pattern", d.pattern)
      .field("f_path_sj", d.f_path_sj)
      .field("steps", d.steps)
      .field("wall_s", d.wall_s)
      .field("genesis_wall_s", d.genesis_wall_s)
      .field("stop_reason", d.stop_reason);
  write_platen_measures(j, d);
  j.field("centre_sigma_xx_over_sigma_t", d.centre_sxx_over_sigma_t)
      .field("centre_sigma_yy_over_sigma_xx", d.centre_syy_over_sxx)
      .end_object();
  return j.str() + "\n";
}

DiscResult disc_result_from_json(const JsonValue& v) {
  DiscResult d;
  d.beta = v.at("beta_rad").number();
  d.seed = v.at("seed").integer();
  d.peak_force = v.at("peak_force_N_per_m").number();
  d.sigma_t = v.at("sigma_t_Pa").number();
  d.n_particles = static_cast<std::size_t>(v.at("n_particles").integer());
  const JsonValue& counts = v.at("crack_counts");
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
    d.counts[m] = static_cast<std::size_t>(
        counts.at(dem::crack_mode_name(static_cast<dem::CrackMode>(m))).integer());
  d.n_crack_events = static_cast<std::size_t>(v.at("n_crack_events").integer());
  d.fj_fraction = v.at("fj_crack_fraction").number();
  d.pattern = v.at("pattern").text();
  d.f_path_sj = v.at("f_path_sj").number();
  d.steps = v.at("steps").integer();
  d.wall_s = v.at("wall_s").number();
  d.genesis_wall_s = v.at("genesis_wall_s").number();
  d.stop_reason = v.at("stop_reason").text();
  static_cast<PlatenRunMeasures&>(d) = read_platen_measures(v);
  d.centre_sxx_over_sigma_t = v.at("centre_sigma_xx_over_sigma_t").number();
  d.centre_syy_over_sxx = v.at("centre_sigma_yy_over_sigma_xx").number();
  return d;
}

// Per-angle statistics over the seeds, the trend and the Table 1 comparison of res.discs.
void compute_statistics(const BrazilianInputs& in, BrazilianResults& res) {
  const std::size_t n_seeds = in.seeds.size(), n_angles = in.angles.size();
  for (std::size_t ia = 0; ia < n_angles; ++ia) {
    double sum = 0.0, sum2 = 0.0, fj = 0.0;
    std::map<std::string, int> votes;
    std::string first;
    for (std::size_t is = 0; is < n_seeds; ++is) {
      const DiscResult& d = res.discs[ia * n_seeds + is];
      sum += d.sigma_t;
      sum2 += d.sigma_t * d.sigma_t;
      fj += d.fj_fraction;
      ++votes[d.pattern];
      if (is == 0)
        first = d.pattern;
      res.steps += d.steps;
    }
    const double n = static_cast<double>(n_seeds);
    const double mean = sum / n;
    res.sigma_t_mean.push_back(mean);
    res.sigma_t_sd.push_back(
        n_seeds > 1 ? std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1))) : 0.0);
    res.fj_fraction.push_back(fj / n);
    // Majority pattern over the seeds; a tie goes to the first seed's pattern.
    std::string best = first;
    for (const auto& [p, v] : votes)
      if (v > votes[best])
        best = p;
    res.pattern.push_back(best);
  }
  res.nfs = normalised_strength(res.sigma_t_mean);
  std::vector<double> deg;
  for (double b : in.angles)
    deg.push_back(b * kDeg);
  try {
    res.trend = classify_nfs_trend(deg, res.sigma_t_mean);
  } catch (const std::invalid_argument&) {
    res.trend = "n/a"; // fewer than 4 angles or not spanning 0-90 deg
  }
  const auto& t1a = in.rock.lab.table1_angles;
  const auto& t1s = in.rock.lab.table1_strengths;
  if (!t1s.empty()) {
    const double m = *std::max_element(t1s.begin(), t1s.end());
    double s2 = 0.0;
    int nm = 0;
    for (std::size_t ia = 0; ia < n_angles; ++ia)
      for (std::size_t j = 0; j < t1a.size(); ++j)
        if (std::abs(t1a[j] - in.angles[ia]) < 1e-3) {
          s2 += std::pow(res.nfs[ia] - t1s[j] / m, 2);
          ++nm;
        }
    if (nm >= 3)
      res.nfs_rms_vs_table1 = std::sqrt(s2 / nm);
  }
}

} // namespace

bool BrazilianSetOutcome::complete() const {
  return failures.empty() && !interrupted;
}

BrazilianSetOutcome run_brazilian_set(const std::vector<BrazilianRun>& runs,
                                      const BrazilianRunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  // Only rank 0 talks: the other ranks' specimens are logged when their results arrive there.
  const bool quiet = options.quiet || !mpi::is_root();
  // The jobs: every disc of every run, run-major, then angle, then seed (the summaries' order).
  struct Disc {
    std::size_t run, ia, is;
  };
  std::vector<Disc> discs;
  // Per run and seed, its packing job. Runs whose genesis is the same (a sweep over bond, joint or
  // loading parameters) share one job per seed, as the angles of a run do (spec §7.1): the genesis
  // is deterministic, so each gets the packing its own genesis would have made.
  std::vector<std::vector<std::size_t>> packing_of;
  std::map<std::string, std::size_t> job_of_key;
  std::vector<PackingJob> packing_jobs;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const BrazilianInputs& in = *runs[r].inputs;
    packing_of.emplace_back();
    for (std::int64_t seed : in.seeds) {
      PackingJob pj;
      pj.parameters = in.genesis;
      pj.parameters.seed = static_cast<std::uint64_t>(seed);
      pj.keys = in.genesis_keys;
      pj.label = runs[r].label + "seed_" + std::to_string(seed);
      pj.dem_threads = in.dem_threads;
      pj.needed = false;
      const auto [it, fresh] =
          job_of_key.emplace(packing_parameters_text(pj.parameters), packing_jobs.size());
      if (fresh)
        packing_jobs.push_back(pj);
      packing_of.back().push_back(it->second);
    }
    for (std::size_t ia = 0; ia < in.angles.size(); ++ia)
      for (std::size_t is = 0; is < in.seeds.size(); ++is)
        discs.push_back({r, ia, is});
  }
  auto dir_of = [&](std::size_t k) {
    const Disc& d = discs[k];
    const BrazilianInputs& in = *runs[d.run].inputs;
    return disc_dir_name(in.angles[d.ia], in.seeds[d.is]);
  };
  auto label = [&](std::size_t k) {
    const std::string& what = runs[discs[k].run].description;
    return runs[discs[k].run].label + dir_of(k) + (what.empty() ? "" : " (" + what + ")");
  };
  auto result_file = [&](std::size_t k) {
    return runs[discs[k].run].out_dir / dir_of(k) / "disc_result.json";
  };
  std::vector<std::string> fingerprints;
  fingerprints.reserve(runs.size());
  for (const auto& r : runs)
    fingerprints.push_back(text_fingerprint(r.resolved_case));

  // 1. Resume: discs whose result file holds this case's result are not run again.
  std::vector<std::optional<std::string>> known;
  if (options.resume) {
    known = find_finished_specimens(
        discs.size(), result_file, [&](std::size_t k, const std::string& text) {
          try {
            const JsonValue v = JsonValue::parse(text, result_file(k).string());
            (void)disc_result_from_json(v);
            if (v.at("case_fingerprint").text() == fingerprints[discs[k].run] &&
                v.at("specimen").text() == label(k))
              return true;
            std::fprintf(stderr,
                         "resume: %s holds the result of another case; the disc runs again\n",
                         result_file(k).string().c_str());
            return false;
          } catch (const std::exception& e) {
            std::fprintf(stderr, "resume: %s is not used (%s); the disc runs again\n",
                         result_file(k).string().c_str(), e.what());
            return false;
          }
        });
    if (!quiet) {
      const auto n_known = static_cast<std::size_t>(
          std::count_if(known.begin(), known.end(), [](const auto& t) { return t.has_value(); }));
      std::fprintf(stderr,
                   "resume: %zu of %zu disc(s) already have results (disc_result.json of this "
                   "case), skipping them\n",
                   n_known, discs.size());
    }
  }
  for (std::size_t k = 0; k < discs.size(); ++k)
    if (known.empty() || !known[k])
      packing_jobs[packing_of[discs[k].run][discs[k].is]].needed = true;

  // 2. Genesis once per seed (spec §7.1), over the ranks; every rank gets every packing.
  const PackingSet packings = pack_specimens(packing_jobs, quiet, options.packing_cache);
  BrazilianSetOutcome out;
  if (packings.interrupted) {
    out.interrupted = true;
    return out;
  }

  // 3. One disc per (run, angle, seed), over the ranks.
  ProgressReporter reporter = ProgressReporter::for_stderr(quiet);
  std::mutex reporter_mutex;
  std::atomic<std::size_t> n_done{0};
  SpecimenSchedule s;
  s.n_jobs = discs.size();
  // The runs of a sweep share one schedule: the first run's value (scheduling only; the results
  // do not depend on it).
  s.specimens_per_thread = runs.empty() ? 1 : runs.front().inputs->specimens_per_thread;
  s.known = known;
  s.label = label;
  s.result_file = result_file;
  s.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
    const Disc& d = discs[t.index];
    const BrazilianInputs& in = *runs[d.run].inputs;
    const std::size_t pj = packing_of[d.run][d.is];
    if (!packings.packings[pj])
      throw std::runtime_error(packings.errors[pj].empty() ? "no packing" : packings.errors[pj]);
    auto progress = [&](const LoadSample& ls) {
      if (quiet)
        return;
      std::lock_guard lock(reporter_mutex);
      ProgressSample ps;
      ps.step = ls.step;
      ps.time = ls.time;
      ps.unbalanced_ratio = ls.unbalanced_ratio;
      ps.kinetic_energy = ls.kinetic;
      ps.n_cracks = static_cast<std::int64_t>(ls.n_cracks);
      ps.fraction_done = static_cast<double>(n_done.load()) / static_cast<double>(discs.size());
      reporter.update(ps);
    };
    // One DEM thread when specimens share the process (see the top of this file).
    const int dt = t.dem_threads(in.dem_threads);
    const int requested = in.dem_threads;
    const std::optional<DiscResult> r =
        run_disc(in, *packings.packings[pj], d.ia, d.is, runs[d.run].out_dir, dt, progress,
                 [t, requested] { return t.dem_threads_now(requested); });
    if (!r || r->stop_reason == "interrupted")
      return std::nullopt; // incomplete: no result file, so a resume runs it again
    return disc_result_json(*r, label(t.index), fingerprints[d.run]);
  };
  s.on_result = [&](std::size_t k, const std::string& text, int rank) {
    ++n_done;
    if (quiet)
      return;
    const DiscResult d = disc_result_from_json(JsonValue::parse(text, label(k)));
    std::lock_guard lock(reporter_mutex);
    std::fprintf(stderr,
                 "disc %s (rank %d): sigma_t = %.3f MPa, %lld steps, %.1f s, stop: %s, cracks %zu, "
                 "FJ %.2f, %s\n",
                 label(k).c_str(), rank, d.sigma_t * 1e-6, static_cast<long long>(d.steps),
                 d.wall_s, d.stop_reason.c_str(), d.n_crack_events, d.fj_fraction,
                 d.pattern.c_str());
    for (const auto& w : d.quasi_static.warnings)
      std::fprintf(stderr, "  warning (%s): %s\n", label(k).c_str(), w.c_str());
  };
  const ScheduleOutcome o = run_specimens(s);
  out.failures = o.failures;
  out.interrupted = o.interrupted;
  if (!mpi::is_root() || !out.complete())
    return out;

  // 4. Statistics per run (rank 0 holds every result).
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.results.resize(runs.size());
  for (std::size_t k = 0; k < discs.size(); ++k)
    out.results[discs[k].run].discs.push_back(
        disc_result_from_json(JsonValue::parse(*o.results[k], result_file(k).string())));
  std::int64_t steps = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    compute_statistics(*runs[r].inputs, out.results[r]);
    out.results[r].wall_s = wall;
    steps += out.results[r].steps;
  }
  ProgressSample fin;
  fin.step = steps;
  fin.fraction_done = 1.0;
  reporter.finish(fin);
  return out;
}

BrazilianResults run_brazilian(const BrazilianInputs& in, const std::filesystem::path& out_dir,
                               bool quiet) {
  BrazilianRun r;
  r.inputs = &in;
  r.out_dir = out_dir;
  r.resolved_case = in.checkpoint.resolved_case;
  BrazilianRunOptions options;
  options.quiet = quiet;
  BrazilianSetOutcome o = run_brazilian_set({r}, options);
  if (!o.failures.empty())
    throw std::runtime_error(describe_failures(o.failures));
  if (o.results.empty())
    return {}; // interrupted, or not rank 0
  return std::move(o.results.front());
}

void write_brazilian_summary(const std::filesystem::path& file, const BrazilianInputs& in,
                             const BrazilianResults& r) {
  std::vector<double> deg;
  for (double b : in.angles)
    deg.push_back(b * kDeg);
  const std::size_t n_seeds = in.seeds.size();
  auto per_angle = [&](auto&& f) {
    std::vector<double> v;
    for (std::size_t ia = 0; ia < in.angles.size(); ++ia) {
      double s = 0.0;
      for (std::size_t is = 0; is < n_seeds; ++is)
        s += f(r.discs[ia * n_seeds + is]);
      v.push_back(s / static_cast<double>(n_seeds));
    }
    return v;
  };
  double bal = 0.0, ratio = 0.0, ke = 0.0, disc_wall_max = 0.0;
  std::vector<std::string> warnings;
  for (const auto& d : r.discs) {
    bal = std::max(bal, d.quasi_static.force_balance_error_max);
    ratio = std::max(ratio, d.quasi_static.unbalanced_ratio_mean);
    ke = std::max(ke, d.quasi_static.kinetic_to_strain_max);
    disc_wall_max = std::max(disc_wall_max, d.wall_s);
    for (const auto& w : d.quasi_static.warnings) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "beta %.0f deg, seed %lld: ", d.beta * kDeg,
                    static_cast<long long>(d.seed));
      warnings.push_back(buf + w);
    }
  }
  JsonWriter j;
  j.begin_object()
      .field("kind", "brazilian")
      .field("rock", in.rock.name)
      .field("rock_description", in.rock.description)
      .field("diameter_m", in.genesis.diameter)
      .field("min_radius_m", in.genesis.min_radius)
      .field("weak_planes", in.weak_planes)
      .field("platen_velocity_m_per_s", in.loading.platen_velocity)
      .field("platen_speed_control", in.loading.adaptive_speed ? "adaptive" : "constant")
      .field("f_stop", in.loading.f_stop)
      .field("timestep_safety", in.loading.timestep_safety)
      .field("angles_deg", deg)
      .field("seeds", in.seeds)
      .field("sigma_t_Pa", r.sigma_t_mean)
      .field("sigma_t_sd_Pa", r.sigma_t_sd)
      .field("nfs", r.nfs)
      .field("pattern", r.pattern)
      .field("fj_crack_fraction", r.fj_fraction)
      .field("trend", r.trend)
      .field("paper_trend", in.rock.lab.trend);
  if (r.nfs_rms_vs_table1 >= 0.0)
    j.field("nfs_rms_vs_table1", r.nfs_rms_vs_table1);
  j.key("crack_counts").begin_object();
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m) {
    j.field(std::string(dem::crack_mode_name(static_cast<dem::CrackMode>(m))),
            per_angle([m](const DiscResult& d) { return static_cast<double>(d.counts[m]); }));
  }
  j.field("counting", "per flat-joint element (spec dem.md §7.5)");
  j.end_object();
  j.field("steps", r.steps)
      .field("steps_per_angle",
             per_angle([](const DiscResult& d) { return static_cast<double>(d.steps); }))
      .field("wall_s", r.wall_s)
      .field("disc_wall_s_max", disc_wall_max);
  j.key("quasi_static")
      .begin_object()
      .field("force_balance_error_max", bal)
      .field("unbalanced_ratio_mean_max", ratio)
      .field("kinetic_to_strain_max", ke)
      .field("balance_tolerance", in.loading.balance_tolerance)
      .field("ratio_tolerance", in.loading.ratio_tolerance)
      .field("kinetic_tolerance", in.loading.kinetic_tolerance)
      .field("warnings", warnings)
      .end_object();
  j.key("specimens").begin_array();
  for (const auto& d : r.discs) {
    j.begin_object()
        .field("beta_deg", d.beta * kDeg)
        .field("seed", d.seed)
        .field("n_particles", d.n_particles)
        .field("peak_force_N_per_m", d.peak_force)
        .field("sigma_t_Pa", d.sigma_t)
        .field("pattern", d.pattern)
        .field("f_path_sj", d.f_path_sj)
        .field("fj_crack_fraction", d.fj_fraction)
        .field("steps", d.steps)
        .field("wall_s", d.wall_s)
        .field("genesis_wall_s", d.genesis_wall_s)
        .field("stop_reason", d.stop_reason)
        .field("force_balance_error_max", d.quasi_static.force_balance_error_max)
        .field("unbalanced_ratio_mean", d.quasi_static.unbalanced_ratio_mean)
        .field("kinetic_to_strain_max", d.quasi_static.kinetic_to_strain_max)
        .field("centre_sigma_xx_over_sigma_t", d.centre_sxx_over_sigma_t)
        .field("centre_sigma_yy_over_sigma_xx", d.centre_syy_over_sxx)
        .field("output_dir", disc_dir_name(d.beta, d.seed))
        .end_object();
  }
  j.end_array();
  j.end_object();
  j.save(file);
}

namespace {

int run(Case& c, const RunOptions& options) {
  BrazilianInputs in = read_brazilian_inputs(c);
  {
    std::vector<std::string> specimens;
    for (double beta : in.angles)
      for (std::int64_t seed : in.seeds)
        specimens.push_back(disc_dir_name(beta, seed));
    in.checkpoint =
        prepare_run_checkpoint(c, options, "brazilian", in.checkpoint_interval, specimens);
  }
  if (mpi::is_root())
    prepare_output_dir(c, options);
  install_interrupt_handlers();
  BrazilianRun br;
  br.inputs = &in;
  br.out_dir = options.out_dir;
  br.resolved_case = c.resolved_toml();
  BrazilianRunOptions ro;
  ro.quiet = options.quiet;
  ro.resume = options.resume || options.restart.has_value();
  ro.packing_cache = options.packing_cache;
  const BrazilianSetOutcome o = run_brazilian_set({br}, ro);
  if (const int code = incomplete_set_status(o.interrupted, o.failures, options); code >= 0)
    return code;
  if (!mpi::is_root())
    return 0; // rank 0 writes the summary and prints
  const BrazilianResults& r = o.results.front();
  write_brazilian_summary(options.out_dir / "summary.json", in, r);
  std::printf("Brazilian test, rock %s, D = %.1f mm, %zu seed(s)\n", in.rock.name.c_str(),
              in.genesis.diameter * 1e3, in.seeds.size());
  std::printf("%8s %12s %10s %7s %8s %6s\n", "beta", "sigma_t MPa", "sd MPa", "NFS", "pattern",
              "FJ");
  for (std::size_t ia = 0; ia < in.angles.size(); ++ia)
    std::printf("%8.1f %12.3f %10.3f %7.3f %8s %6.2f\n", in.angles[ia] * kDeg,
                r.sigma_t_mean[ia] * 1e-6, r.sigma_t_sd[ia] * 1e-6, r.nfs[ia],
                r.pattern[ia].c_str(), r.fj_fraction[ia]);
  std::printf("trend %s (paper: %s); %lld steps, %.1f s; summary %s\n", r.trend.c_str(),
              in.rock.lab.trend.empty() ? "-" : in.rock.lab.trend.c_str(),
              static_cast<long long>(r.steps), r.wall_s,
              (options.out_dir / "summary.json").string().c_str());
  return 0;
}

} // namespace

Scenario make_brazilian_scenario() {
  return {"brazilian", "Brazilian discs of one rock at weak-plane angles beta (issue 4)",
          [](Case& c) { (void)read_brazilian_inputs(c); }, run, true};
}

} // namespace stratum::driver
