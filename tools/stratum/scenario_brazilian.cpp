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
// I–V (nfs_trend.hpp). Specimens run in parallel (OpenMP over specimens, the DEM single-threaded
// per specimen when there are at least as many specimens as threads); every result depends only on
// the inputs, not on the thread count (the DEM core is deterministic for any thread count).
#include "scenario_brazilian.hpp"

#include "fracture_pattern.hpp"
#include "json_writer.hpp"
#include "load_curve.hpp"
#include "nfs_trend.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <numbers>

namespace stratum::driver {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Runs f(0..n-1), on n_outer threads when n_outer > 1 (dynamic schedule: specimens differ in cost).
template <class F> void for_specimens(std::size_t n, int n_outer, F&& f) {
  if (n_outer <= 1) {
    for (std::size_t k = 0; k < n; ++k)
      f(k);
    return;
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(n_outer)
  for (std::size_t k = 0; k < n; ++k)
    f(k);
}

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
  g.min_radius = c.quantity("specimen.min_radius", Dim::length, 0.2e-3, Range::positive());
  g.radius_ratio =
      c.quantity("specimen.radius_ratio", Dim::dimensionless, 1.66, Range::closed(1.0, 10.0));
  g.porosity = c.quantity("specimen.porosity", Dim::dimensionless, 0.16, Range::closed(0.1, 0.5));
  g.porosity_tolerance =
      c.quantity("specimen.porosity_tolerance", Dim::dimensionless, 0.01, Range::positive());
  g.locked_in_stress =
      c.quantity("specimen.locked_in_stress", Dim::stress, 0.1e6, Range::positive());
  g.density = in.rock.density;
  g.effective_modulus = in.rock.particle_contact.effective_modulus;
  if (g.diameter < 10.0 * g.max_radius())
    c.fail("specimen.diameter",
           "must be at least 10 R_max = " + std::to_string(10.0 * g.max_radius()) +
               " m so that the disc holds more than a few particles");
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
  in.dem_threads = static_cast<int>(c.integer("run.dem_threads", 1, 1, 256));
  c.finish();
  try {
    g.validate();
  } catch (const dem::InvalidParameter& e) {
    c.fail("specimen", e.what());
  }
  return in;
}

BrazilianResults run_brazilian(const BrazilianInputs& in, const std::filesystem::path& out_dir,
                               bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n_seeds = in.seeds.size(), n_angles = in.angles.size();
  const std::size_t n_tasks = n_seeds * n_angles;
  const int n_threads = std::max(1, omp_get_max_threads());
  // Threads go to specimens first (one single-threaded DEM each); a lone specimen gets them all.
  // Nested parallel regions are avoided: a team spawned inside a team every step costs more than
  // the step. Results do not depend on either number.
  auto outer_threads_for = [&](std::size_t n_jobs) {
    return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(n_threads), n_jobs));
  };
  // The DEM of a specimen runs on in.dem_threads threads (default 1): on a shared, loaded machine
  // a multi-threaded step spends more time in barriers than in work (measured: genesis of a 419-
  // particle disc 475 steps/s on 2 threads against ~4000 steps/s on 1).
  auto dem_threads_for = [&](std::size_t n_jobs) {
    return outer_threads_for(n_jobs) > 1 ? 1 : in.dem_threads;
  };
  ProgressReporter reporter = ProgressReporter::for_stderr(quiet);
  std::exception_ptr error;

  // 1. Genesis once per seed (spec §7.1).
  std::vector<dem::Packing> packings(n_seeds);
  {
    const int dt = dem_threads_for(n_seeds);
    for_specimens(n_seeds, outer_threads_for(n_seeds), [&](std::size_t i) {
      try {
        dem::GenesisParameters g = in.genesis;
        g.seed = static_cast<std::uint64_t>(in.seeds[i]);
        g.n_threads = dt;
        packings[i] = dem::pack_specimen(g);
        if (!quiet) {
#pragma omp critical(stratum_log)
          std::cerr << "genesis seed " << in.seeds[i] << ": " << packings[i].report.summary()
                    << "\n";
        }
      } catch (...) {
#pragma omp critical(stratum_error)
        if (!error)
          error = std::current_exception();
      }
    });
  }
  if (error)
    std::rethrow_exception(error);

  // 2. One disc per (angle, seed).
  BrazilianResults res;
  res.discs.resize(n_tasks);
  std::size_t n_done = 0;
  const double mean_r = 0.5 * in.genesis.min_radius * (1.0 + in.genesis.radius_ratio);
  const int dt = dem_threads_for(n_tasks);
  for_specimens(n_tasks, outer_threads_for(n_tasks), [&](std::size_t k) {
    try {
      const std::size_t ia = k / n_seeds, is = k % n_seeds;
      const double beta = in.angles[ia];
      const std::int64_t seed = in.seeds[is];
      const dem::Packing& pk = packings[is];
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
      auto progress = [&](const LoadSample& s) {
#pragma omp critical(stratum_progress)
        {
          ProgressSample ps;
          ps.step = s.step;
          ps.time = s.time;
          ps.unbalanced_ratio = s.unbalanced_ratio;
          ps.kinetic_energy = s.kinetic;
          ps.n_cracks = static_cast<std::int64_t>(s.n_cracks);
          ps.fraction_done = static_cast<double>(n_done) / static_cast<double>(n_tasks);
          reporter.update(ps);
        }
      };
      const PlatenTestResult pr =
          run_platen_test(*sim, log, in.loading, in.genesis.center_x, 0.6 * in.genesis.diameter,
                          region, nullptr, progress);
      DiscResult& d = res.discs[k];
      d.beta = beta;
      d.seed = seed;
      d.n_particles = sim->particles().size();
      d.peak_force = pr.peak_force;
      d.sigma_t = brazilian_strength(pr.peak_force, in.genesis.diameter);
      for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
        d.counts[m] = log.n_element_cracks(static_cast<dem::CrackMode>(m));
      d.fj_fraction = log.n_events() > 0 ? log.flat_joint_fraction(true) : 0.0;
      std::vector<CrackPoint> pts;
      pts.reserve(log.n_events());
      for (const auto& e : log.events())
        pts.push_back({e.x, e.y,
                       e.mode == dem::CrackMode::smooth_joint_tension ||
                           e.mode == dem::CrackMode::smooth_joint_shear});
      const FracturePattern fp = classify_fracture_pattern(pts, 2.0 * mean_r);
      d.pattern = fp.pattern;
      d.f_path_sj = fp.f_path_sj;
      d.steps = pr.steps;
      d.wall_s = pr.wall_s;
      d.genesis_wall_s = pk.report.wall_seconds;
      d.stop_reason = pr.stop_reason;
      d.quasi_static = pr.quasi_static;
      if (pr.half_peak.valid && pr.half_peak.force > 0.0) {
        const double st = brazilian_strength(pr.half_peak.force, in.genesis.diameter);
        const auto& s = pr.half_peak.centre_stress;
        d.centre_sxx_over_sigma_t = -s.xx / st;
        d.centre_syy_over_sxx = s.xx != 0.0 ? s.yy / s.xx : 0.0;
      }
      write_platen_outputs(out_dir / disc_dir_name(beta, seed), pr, log, in.vtk, 2.0 * mean_r);
#pragma omp critical(stratum_log)
      {
        ++n_done;
        if (!quiet) {
          std::fprintf(stderr,
                       "disc beta = %4.1f deg, seed %lld: sigma_t = %.3f MPa, %lld steps, %.1f s, "
                       "stop: %s, cracks %zu, FJ %.2f, %s\n",
                       beta * kDeg, static_cast<long long>(seed), d.sigma_t * 1e-6,
                       static_cast<long long>(d.steps), d.wall_s, d.stop_reason.c_str(),
                       log.n_events(), d.fj_fraction, d.pattern.c_str());
          for (const auto& w : d.quasi_static.warnings)
            std::fprintf(stderr, "  warning (beta = %.1f deg, seed %lld): %s\n", beta * kDeg,
                         static_cast<long long>(seed), w.c_str());
        }
      }
    } catch (...) {
#pragma omp critical(stratum_error)
      if (!error)
        error = std::current_exception();
    }
  });
  if (error)
    std::rethrow_exception(error);

  // 3. Statistics per angle.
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
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ProgressSample fin;
  fin.step = res.steps;
  fin.fraction_done = 1.0;
  reporter.finish(fin);
  return res;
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
      .field("f_stop", in.loading.f_stop)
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
  const BrazilianInputs in = read_brazilian_inputs(c);
  prepare_output_dir(c, options);
  install_interrupt_handlers();
  const BrazilianResults r = run_brazilian(in, options.out_dir, options.quiet);
  if (interrupt_requested()) {
    return report_interrupted(options);
  }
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
  return interrupt_requested() ? 130 : 0;
}

} // namespace

Scenario make_brazilian_scenario() {
  return {"brazilian", "Brazilian discs of one rock at weak-plane angles beta (issue 4)",
          [](Case& c) { (void)read_brazilian_inputs(c); }, run};
}

} // namespace stratum::driver
