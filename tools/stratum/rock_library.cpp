#include "rock_library.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <set>

namespace stratum::driver {

namespace {

// Reads one rock key: the case's rock.<sub> when present, else the library's <rock>.<sub>, else the
// default. The library value is always read (and range-checked where it is written), and the value
// used is recorded in the case's resolved TOML so that resolved_case.toml states every parameter.
struct RockReader {
  Case& c;
  Case& lib;
  std::string rock;

  double quantity(const std::string& sub, Dim dim, std::optional<double> def, Range range = {}) {
    const double from_lib = lib.quantity(rock + "." + sub, dim, def, range);
    return c.quantity("rock." + sub, dim, from_lib, range);
  }
  bool boolean(const std::string& sub, bool def) {
    const bool from_lib = lib.boolean(rock + "." + sub, def);
    return c.boolean("rock." + sub, from_lib);
  }
  std::int64_t integer(const std::string& sub, std::int64_t def, std::int64_t lo, std::int64_t hi) {
    const std::int64_t from_lib = lib.integer(rock + "." + sub, def, lo, hi);
    return c.integer("rock." + sub, from_lib, lo, hi);
  }
};

// The DEM structs check their own parameters; turn a failure into a CaseError on the case key.
template <class F> void check_model(Case& c, const std::string& key, F&& validate) {
  try {
    validate();
  } catch (const dem::InvalidParameter& e) {
    c.fail(key, e.what());
  }
}

} // namespace

std::string default_rock_library() {
  return (std::filesystem::path(STRATUM_SOURCE_DIR) / "cases" / "rocks.toml").string();
}

std::vector<std::string> rock_names(const std::string& library_file) {
  const Case lib = Case::load(library_file);
  return lib.keys_under("");
}

RockDefinition read_rock(Case& c) {
  RockDefinition r;
  r.name = c.string("rock.name");
  // A relative library path is relative to the case file's directory (case files travel with it).
  std::string library = c.string("rock.library", default_rock_library());
  std::filesystem::path lp(library);
  if (lp.is_relative()) {
    const std::filesystem::path case_dir = std::filesystem::path(c.name()).parent_path();
    if (std::filesystem::exists(case_dir / lp))
      lp = case_dir / lp;
  }
  if (!std::filesystem::is_regular_file(lp))
    c.fail("rock.library",
           "rock library file \"" + lp.string() +
               (std::filesystem::exists(lp) ? "\" is not a file" : "\" does not exist"));
  r.library = lp.string();
  Case lib = Case::load(lp);
  const std::vector<std::string> names = lib.keys_under("");
  bool found = false;
  std::string list;
  for (const auto& n : names) {
    list += (list.empty() ? "" : ", ") + n;
    if (n == r.name)
      found = true;
    else
      lib.skip(n); // the other rocks of the library are not this run's business
  }
  if (!found)
    c.fail("rock.name", "no rock \"" + r.name + "\" in " + r.library + " (rocks: " + list + ")");

  RockReader q{c, lib, r.name};
  r.description = lib.string(r.name + ".description", std::string());
  r.density = q.quantity("density", Dim::density, 2800.0, Range::positive());

  // Contacts that form during the test ([P] Table 2 "particle"; spec §2, §5).
  r.particle_contact.effective_modulus =
      q.quantity("particle.effective_modulus", Dim::stress, 30e9, Range::positive());
  r.particle_contact.stiffness_ratio =
      q.quantity("particle.stiffness_ratio", Dim::dimensionless, 2.5, Range::positive());
  r.particle_contact.friction =
      q.quantity("particle.friction_coefficient", Dim::dimensionless, 0.5, Range::non_negative());

  // Flat joints (spec §3; [P] Table 2/5).
  auto& fj = r.flat_joint;
  fj.effective_modulus =
      q.quantity("flat_joint.effective_modulus", Dim::stress, 30e9, Range::positive());
  fj.stiffness_ratio =
      q.quantity("flat_joint.stiffness_ratio", Dim::dimensionless, 2.5, Range::positive());
  fj.friction_angle =
      q.quantity("flat_joint.friction_angle", Dim::angle, 5.0 * std::numbers::pi / 180,
                 Range{0.0, std::numbers::pi / 2, false, true});
  fj.friction_coefficient =
      q.quantity("flat_joint.friction_coefficient", Dim::dimensionless, 0.5, Range::non_negative());
  fj.radius_multiplier = q.quantity("flat_joint.radius_multiplier", Dim::dimensionless, 1.0,
                                    Range::left_open(0.0, 1.0));
  fj.n_elements = static_cast<int>(q.integer("flat_joint.n_elements", 2, 1, 64));
  auto& in = r.installation;
  in.tensile_strength_mean =
      q.quantity("flat_joint.tensile_strength", Dim::stress, 50e6, Range::positive());
  in.tensile_strength_sd =
      q.quantity("flat_joint.tensile_strength_sd", Dim::stress, 0.0, Range::non_negative());
  in.cohesion_mean = q.quantity("flat_joint.cohesion", Dim::stress, 50e6, Range::positive());
  in.cohesion_sd = q.quantity("flat_joint.cohesion_sd", Dim::stress, 0.0, Range::non_negative());
  in.gap_ratio =
      q.quantity("flat_joint.gap_ratio", Dim::dimensionless, 0.3, Range::closed(0.0, 2.0));
  in.slit_fraction =
      q.quantity("flat_joint.slit_fraction", Dim::dimensionless, 0.1, Range::closed(0.0, 1.0));
  in.bond_gapped_pairs = q.boolean("flat_joint.bond_gapped_pairs", false);
  check_model(c, "rock.flat_joint", [&] {
    fj.validate();
    in.validate();
  });

  // Smooth joints (spec §4; [P] Table 3/5).
  auto& sj = r.smooth_joint;
  sj.normal_stiffness =
      q.quantity("smooth_joint.normal_stiffness", Dim::stiffness_per_area, 1e14, Range::positive());
  sj.shear_stiffness =
      q.quantity("smooth_joint.shear_stiffness", Dim::stiffness_per_area, 1e14, Range::positive());
  sj.tensile_strength =
      q.quantity("smooth_joint.tensile_strength", Dim::stress, 50e6, Range::positive());
  sj.cohesion = q.quantity("smooth_joint.cohesion", Dim::stress, 50e6, Range::positive());
  sj.friction_angle =
      q.quantity("smooth_joint.friction_angle", Dim::angle, 5.0 * std::numbers::pi / 180,
                 Range{0.0, std::numbers::pi / 2, false, true});
  sj.friction_coefficient = q.quantity("smooth_joint.friction_coefficient", Dim::dimensionless, 0.5,
                                       Range::non_negative());
  sj.dilation_angle = q.quantity("smooth_joint.dilation_angle", Dim::angle, 0.0,
                                 Range{0.0, std::numbers::pi / 2, false, true});
  r.joint_spacing = q.quantity("smooth_joint.spacing", Dim::length, 5e-3, Range::positive());
  r.installation.smooth_joint_bond_gapped_pairs = q.boolean("smooth_joint.bond_gapped_pairs", true);
  check_model(c, "rock.smooth_joint", [&] { sj.validate(); });

  // Lab targets (library only: they describe the rock, not the run).
  const std::string lab = r.name + ".lab.";
  auto opt = [&](const std::string& k) -> std::optional<double> {
    if (!lib.has(lab + k))
      return std::nullopt;
    return lib.quantity(lab + k, Dim::stress, std::nullopt, Range::positive());
  };
  r.lab.e0 = opt("E0");
  r.lab.e90 = opt("E90");
  r.lab.paper_e0 = opt("paper_E0");
  r.lab.paper_e90 = opt("paper_E90");
  r.lab.trend = lib.string(lab + "trend", std::string(), {"", "I", "II", "III", "IV", "V"});
  if (lib.has(lab + "table1_angles")) {
    r.lab.table1_angles = lib.quantity_list(lab + "table1_angles", Dim::angle);
    r.lab.table1_strengths =
        lib.quantity_list(lab + "table1_strengths", Dim::stress, std::nullopt, Range::positive());
    if (r.lab.table1_angles.size() != r.lab.table1_strengths.size())
      lib.fail(lab + "table1_strengths", "must have one strength per angle of table1_angles");
  }
  lib.finish();
  return r;
}

GenesisKeys read_specimen_packing(Case& c, dem::GenesisParameters& g, double density,
                                  double effective_modulus) {
  g.min_radius = c.quantity("specimen.min_radius", Dim::length, 0.2e-3, Range::positive());
  g.radius_ratio =
      c.quantity("specimen.radius_ratio", Dim::dimensionless, 1.66, Range::closed(1.0, 10.0));
  g.porosity = c.quantity("specimen.porosity", Dim::dimensionless, 0.16, Range::closed(0.1, 0.5));
  g.porosity_tolerance =
      c.quantity("specimen.porosity_tolerance", Dim::dimensionless, 0.01, Range::positive());
  g.locked_in_stress =
      c.quantity("specimen.locked_in_stress", Dim::stress, 0.1e6, Range::positive());
  g.density = density;
  g.effective_modulus = effective_modulus;
  return GenesisKeys::of(c, "specimen");
}

void check_particle_count(Case& c, const dem::GenesisParameters& g, const std::string& size_key) {
  // As pack_specimen: n = (1 − porosity) A / (π <R²>) with R uniform in [R_min, R_max].
  const double rmin = g.min_radius, rmax = g.max_radius();
  const double mean_r2 =
      rmax > rmin ? (rmax * rmax * rmax - rmin * rmin * rmin) / (3.0 * (rmax - rmin)) : rmin * rmin;
  const double n = (1.0 - g.porosity) * g.vessel_area() / (std::numbers::pi * mean_r2);
  if (!(n <= max_specimen_particles)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the specimen would hold about %.3g particles (R_min = %.3g m), more than the "
                  "%.0e this 2D code is meant for: check the units of the size and the radius",
                  n, rmin, max_specimen_particles);
    c.fail(size_key, buf);
  }
}

void check_grains_fit(Case& c, const std::string& key, double size, const dem::GenesisParameters& g,
                      const std::string& what) {
  if (size < 10.0 * g.max_radius())
    c.fail(key, what + " must be at least 10 R_max = " +
                    format_quantity(10.0 * g.max_radius(), Dim::length) +
                    " so that it holds more than a few particles");
}

void check_rectangle_fits(Case& c, const std::string& width_key, const std::string& height_key,
                          const dem::GenesisParameters& g) {
  if (g.height < g.width)
    check_grains_fit(c, height_key, g.height, g, "the specimen height");
  else
    check_grains_fit(c, width_key, g.width, g, "the specimen width");
}

void check_distinct_specimens(Case& c, const std::vector<double>& angles,
                              const std::vector<std::int64_t>& seeds, const std::string& angles_key,
                              const std::string& seeds_key) {
  std::set<long> degrees;
  for (double b : angles) {
    if (!degrees.insert(std::lround(b * 180.0 / std::numbers::pi)).second)
      c.fail(angles_key, "two angles round to the same whole degree (" +
                             std::to_string(std::lround(b * 180.0 / std::numbers::pi)) +
                             " deg), which names one output directory beta_XX: list each once");
  }
  std::set<std::int64_t> distinct;
  for (std::int64_t s : seeds) {
    if (!distinct.insert(s).second)
      c.fail(seeds_key, "seed " + std::to_string(s) +
                            " is listed twice (it would run the same specimen twice into one "
                            "output directory)");
  }
}

} // namespace stratum::driver
