// kind = "elastic_hole" (issue 5): a circular hole of radius a in the TI grid under in-situ stress,
// grid only. Writes DIR/summary.json with the hole-wall hoop stress and radial displacement at
// every wall node (every 360/n_around deg, polar angle from +x, tension positive,
// excavation-induced displacement), the closed-form values (Lekhnitskii, Kirsch in the isotropic
// limit; spec §3.1-3.2) and their errors, the resolved inputs, the solver, steps, wall time and
// final ratio; and the final grid as grid.pvd + vtk/grid_000000.vtu (grid_vtk.hpp; output.vtk).
//
//   stratum run cases/elastic_hole/table6_lambda05_theta45.toml --out out/hole
//   stratum run cases/elastic_hole/kirsch.toml --set solver.method="explicit"
#include "case_file.hpp"
#include "grid_vtk.hpp"
#include "json_writer.hpp"
#include "scenario.hpp"

#include "stratum/continuum/elastic_hole.hpp"
#include "stratum/continuum/parameter_check.hpp"
#include "stratum/continuum/static_solve.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <string>

namespace stratum::driver {

namespace {

struct ElasticHoleInputs {
  continuum::ElasticHoleSpec spec;
  std::string method;
  double target_ratio = 1e-5;
  std::int64_t max_steps = 0;
  double local_damping = 0.8;
  bool vtk = true;
};

// Which case key a library error is about (the library names its own quantities).
std::string key_for_material_error(const std::string& what) {
  if (what.find("young_in_plane") != std::string::npos)
    return "material.E0";
  if (what.find("young_normal") != std::string::npos)
    return "material.E90";
  if (what.find("shear_normal") != std::string::npos)
    return "material.G90";
  if (what.find("poisson_in_plane") != std::string::npos)
    return "material.nu0";
  if (what.find("poisson_normal") != std::string::npos)
    return "material.nu90";
  return "material";
}

ElasticHoleInputs read_inputs(Case& c) {
  ElasticHoleInputs in;
  auto& s = in.spec;
  s.radius = c.quantity("hole.radius", Dim::length, 1.0, Range::positive());
  // In-situ stress in the solver's convention: tension positive (the paper's 15 MPa compression is
  // "-15 MPa" here).
  s.sigma_x = c.quantity("in_situ.sigma_x", Dim::stress, -15e6);
  s.sigma_y = c.quantity("in_situ.sigma_y", Dim::stress, -30e6);
  s.sigma_z = c.quantity("in_situ.sigma_z", Dim::stress, -20e6);
  auto& m = s.material;
  m.young_in_plane = c.quantity("material.E0", Dim::stress, 28.6e9, Range::positive());
  m.young_normal = c.quantity("material.E90", Dim::stress, 19.4e9, Range::positive());
  m.poisson_in_plane = c.quantity("material.nu0", Dim::dimensionless, 0.31);
  m.poisson_normal = c.quantity("material.nu90", Dim::dimensionless, 0.33);
  m.shear_normal = c.quantity("material.G90", Dim::stress, 6.89e9, Range::positive());
  m.bedding_angle = c.quantity("material.bedding", Dim::angle, 0.0,
                               Range::closed(-std::numbers::pi, std::numbers::pi));
  m.density = c.quantity("material.density", Dim::density, 2600.0, Range::non_negative());
  try {
    continuum::check_admissible(m, "material.");
  } catch (const continuum::InvalidParameter& e) {
    c.fail(key_for_material_error(e.what()), e.what());
  }
  s.half_width = c.quantity("grid.half_width", Dim::length, 10.0 * s.radius, Range::positive());
  s.n_around = static_cast<int>(c.integer("grid.n_around", 144, 8, 100000));
  if (s.n_around % 8 != 0) {
    c.fail("grid.n_around", "must be a multiple of 8 (wall nodes every 45 deg, x <-> y mirror)");
  }
  s.n_radial = static_cast<int>(c.integer("grid.n_radial", 48, 2, 100000));
  s.grading = c.quantity("grid.grading", Dim::dimensionless, 8.0, Range::closed(1.0, 1e3));
  const std::string outer = c.string("grid.outer_boundary", std::string("exact_traction"),
                                     {"exact_traction", "exact_displacement", "rollers"});
  s.outer = continuum::parse_hole_outer_boundary(outer);
  if (!(s.radius < s.half_width)) {
    c.fail("hole.radius", "the hole must lie inside the grid: radius " +
                              format_quantity(s.radius, Dim::length) + " >= grid.half_width " +
                              format_quantity(s.half_width, Dim::length));
  }
  in.method = c.string("solver.method", std::string("cholmod"), {"cholmod", "explicit"});
  in.target_ratio =
      c.quantity("solver.target_ratio", Dim::dimensionless, 1e-5, Range::left_open(0.0, 1.0));
  in.max_steps = c.integer("solver.max_steps", 2'000'000, 1);
  in.local_damping =
      c.quantity("solver.local_damping", Dim::dimensionless, 0.8, Range::closed(0.0, 0.99));
  in.vtk = c.boolean("output.vtk", true);
  c.finish();
  return in;
}

int run(Case& c, const RunOptions& options) {
  const ElasticHoleInputs in = read_inputs(c);
  prepare_output_dir(c, options);
  const auto t0 = std::chrono::steady_clock::now();
  auto model = continuum::make_elastic_hole_model(in.spec);
  model.set_local_damping(in.local_damping);
  long steps = 0;
  bool converged = true;
  continuum::CholmodStats stats;
  if (in.method == "cholmod") {
    stats = continuum::solve_static(model);
  } else {
    const auto rep = model.solve(in.target_ratio, in.max_steps);
    steps = rep.steps;
    converged = rep.converged;
  }
  const auto wall = continuum::circular_hole_wall_response(model, 0.0, 0.0);
  const auto errors = continuum::elastic_hole_errors(in.spec, wall);
  const auto exact = continuum::elastic_hole_exact(in.spec);
  if (in.method == "cholmod") {
    model.cycle(1); // measures the unbalanced-force ratio of the direct solution (forces at v = 0)
  }
  const double wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (in.vtk) {
    // A static solution has no physical time: the series' single entry is at t = 0.
    const auto f = options.out_dir / "vtk" / numbered_file_name("grid", 0, "vtu");
    std::filesystem::create_directories(f.parent_path());
    write_grid_vtu(f, model, 0.0);
    PvdSeries(options.out_dir / "grid.pvd").add(0.0, f);
  }

  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::vector<double> angle_deg, exact_hoop, exact_ur;
  for (double phi : wall.polar_angle) {
    angle_deg.push_back(phi * kDeg);
    exact_hoop.push_back(exact.wall_hoop_stress(phi));
    exact_ur.push_back(exact.wall_radial_displacement(phi));
  }
  const auto& k = in.spec.material;
  JsonWriter j;
  j.begin_object()
      .field("kind", "elastic_hole")
      .field("radius_m", in.spec.radius)
      .field("sigma_x_Pa", in.spec.sigma_x)
      .field("sigma_y_Pa", in.spec.sigma_y)
      .field("sigma_z_Pa", in.spec.sigma_z)
      .field("sign_convention", "tension positive");
  j.key("material")
      .begin_object()
      .field("E0_Pa", k.young_in_plane)
      .field("E90_Pa", k.young_normal)
      .field("nu0", k.poisson_in_plane)
      .field("nu90", k.poisson_normal)
      .field("G90_Pa", k.shear_normal)
      .field("bedding_deg", k.bedding_angle * kDeg)
      .field("density_kg_m3", k.density)
      .end_object();
  j.key("grid")
      .begin_object()
      .field("half_width_m", in.spec.half_width)
      .field("n_around", in.spec.n_around)
      .field("n_radial", in.spec.n_radial)
      .field("grading", in.spec.grading)
      .field("n_zones", model.n_zones())
      .field("n_nodes", model.n_nodes())
      .field("outer_boundary", continuum::to_string(in.spec.outer))
      .end_object();
  j.field("material_warnings", continuum::admissibility_warnings(k));
  j.field("solver", in.method)
      .field("steps", static_cast<std::int64_t>(steps))
      .field("converged", converged)
      .field("wall_time_s", wall_time)
      .field("final_ratio", model.ratio().mean)
      .field("final_ratio_max", model.ratio().max)
      .field("final_ratio_local", model.ratio().local);
  if (in.method == "cholmod") {
    j.key("cholmod")
        .begin_object()
        .field("unknowns", stats.n_unknowns)
        .field("factor_s", stats.factor_s)
        .field("solve_s", stats.solve_s)
        .field("relative_residual", stats.relative_residual)
        .end_object();
  }
  j.field("polar_angle_deg", angle_deg)
      .field("hoop_stress_Pa", wall.hoop_stress)
      .field("hoop_stress_zones_Pa", wall.hoop_stress_zones)
      .field("radial_displacement_m", wall.radial_displacement)
      .field("exact_hoop_stress_Pa", exact_hoop)
      .field("exact_radial_displacement_m", exact_ur)
      .field("exact_solution", exact.isotropic_fallback() ? "kirsch" : "lekhnitskii")
      .field("hoop_stress_error", errors.hoop)
      .field("hoop_stress_zones_error", errors.hoop_zones)
      .field("radial_displacement_error", errors.radial_displacement)
      .end_object();
  j.save(options.out_dir / "summary.json");
  if (!options.quiet) {
    for (const auto& w : continuum::admissibility_warnings(k))
      std::cout << "warning: " << w << "\n";
    std::cout << "elastic_hole: " << model.n_zones() << " zones, solver " << in.method
              << (in.method == "explicit" ? ", " + std::to_string(steps) + " steps" : "")
              << ", ratio " << model.ratio().mean << ", " << wall_time << " s\n"
              << "  wall errors vs " << (exact.isotropic_fallback() ? "Kirsch" : "Lekhnitskii")
              << ": hoop stress " << 100 * errors.hoop << " %, radial displacement "
              << 100 * errors.radial_displacement << " %\n"
              << "  wrote " << (options.out_dir / "summary.json").string() << "\n";
  }
  return converged ? 0 : 3;
}

} // namespace

Scenario make_elastic_hole_scenario() {
  Scenario s;
  s.kind = "elastic_hole";
  s.description = "circular hole in the TI elastic grid under in-situ stress (grid only)";
  s.validate = [](Case& c) { read_inputs(c); };
  s.run = run;
  return s;
}

} // namespace stratum::driver
