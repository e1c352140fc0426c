// ctest-labels: stability
// Issue 9 hard case 5 (spec continuum_coupling.md §7 items 1–4, §4.3, §4.4): the continuum hard
// cases of tests/continuum/test_hard_cases.cpp — E/E' = 10, ν = 0.49, zones of aspect ratio 10,
// a stiffness contrast of 1e3 — as the grid of a coupled DEM/FD run.
//
// Model: the coupling tests' block (a hex lattice of 175 disks, R = 0.1 m, linear contacts E* =
// 10 GPa) pre-stressed to (σx, σy) = (10, 6) MPa by the interface segments as a servo box, then
// coupled to a ring grid twice its size carrying the same in-situ stress (spec §5.3). For each
// grid material:
//  1. damped (DEM α = 0.7, grid α = 0.8), cycled to the combined ratio 1e-5 (spec §1.9): it must
//     converge, and the mean traction on every side must stay within 2 % of the in-situ stress
//     (the patch test of issue 6 item 1);
//  2. undamped (α = 0 on both sides), the particles shaken with random velocities of 0.01 m/s:
//     near a stable equilibrium the potential energy can only rise above its minimum, so the
//     kinetic energy of particles + grid stays below the energy put in, E_s, up to leapfrog's
//     half-step factor 1/(1 − (ω dt/2)²) ≤ 2.8 for the grid's ω dt ≤ 0.8·2 (spec §1.8). An
//     unstable global dt (the grid's thin zones or stiff zones not governing it) grows
//     exponentially past that bound.
#include "coupled_util.hpp"
#include "stability_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using namespace stratum;
using namespace stability_test;

namespace {

struct Case {
  std::string name;
  GridChoice grid;
};

std::vector<Case> hard_cases() {
  std::vector<Case> out;
  continuum::TransverselyIsotropicConstants strong; // as in tests/continuum/test_hard_cases.cpp
  strong.young_in_plane = 50e9;
  strong.young_normal = 5e9; // E/E' = 10
  strong.poisson_in_plane = 0.25;
  strong.poisson_normal = 0.1; // below the bound of spec §2.5 (5): sqrt(0.75 x 0.1 / 2) = 0.19
  strong.shear_normal = 2e9;
  strong.bedding_angle = 30.0 * std::numbers::pi / 180.0;
  strong.density = 2600;
  out.push_back({"E/E' = 10 at 30 deg", {{strong}, {}, 6, 2.0, 0.8}});
  out.push_back({"nu = 0.49",
                 {{continuum::TransverselyIsotropicConstants::isotropic(10e9, 0.49, 2600)},
                  {},
                  6,
                  2.0,
                  0.8}});
  // 30 uniform radial zones across the ring (0.7 m / 30 ≈ 0.02 m) against ≈ 0.25 m along it.
  out.push_back({"aspect ratio 10",
                 {{continuum::TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2600)},
                  {},
                  30,
                  1.0,
                  0.8}});
  Case contrast{"contrast 1e3 (checkerboard)",
                {{continuum::TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2600),
                  continuum::TransverselyIsotropicConstants::isotropic(10e6, 0.25, 2600)},
                 [](int z, const continuum::Grid& g) { return (z % g.n_i + z / g.n_i) % 2; },
                 6,
                 2.0,
                 0.8}};
  out.push_back(contrast);
  return out;
}

} // namespace

TEST_CASE("coupled hard cases: E/E' = 10, nu = 0.49, aspect ratio 10, contrast 1e3") {
  for (const Case& hc : hard_cases()) {
    coupling_test::BlockSetup s;
    coupling_test::CoupledBlock cb(s);
    cb.install();
    // The servo stops at 0.2 %; 1 % is the installation target of spec §5.2.
    REQUIRE(cb.servo_error < 0.01);
    couple_with(cb, hc.grid);
    const double aspect = max_aspect_ratio(cb.grid->grid());
    const auto rep = cb.system->solve(1e-5, 40000, 100);
    const double terr = traction_error(cb);

    // Undamped shake about the equilibrium.
    cb.dem.settings().local_damping = 0.0;
    cb.grid->set_local_damping(0.0);
    auto& p = cb.dem.particles();
    shake(p, 0.01, 17);
    double es = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      es += 0.5 * (p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) +
                   p.inertia[i] * p.omega[i] * p.omega[i]);
    double worst = 0.0;
    bool finite = true;
    for (int c = 0; c < 2000; ++c) {
      cb.system->cycle(1);
      const double ke = cb.dem.energy().kinetic + cb.grid->kinetic_energy();
      finite = finite && std::isfinite(ke);
      worst = std::max(worst, ke / es);
    }
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%s: max zone aspect %.1f, dt %.3e s (grid governs: %d), %s to ratio %.2e in "
                  "%llu cycles, side traction error %.4f; undamped shake: max kinetic / E_s = %.3f "
                  "over 2000 cycles",
                  hc.name.c_str(), aspect, cb.system->timestep(),
                  int(cb.system->grid_governs_timestep()),
                  rep.converged ? "converged" : "NOT converged", rep.ratio,
                  static_cast<unsigned long long>(rep.steps), terr, worst);
    MESSAGE(buf);
    if (hc.name == "aspect ratio 10")
      CHECK(aspect >= 10.0); // the case is what it says
    CHECK(rep.converged);
    CHECK(terr < 0.02); // issue 6 item 1: within 2 % of the applied stress
    CHECK(finite);
    CHECK(worst < 2.8); // the bound of the header comment
    CHECK(all_finite(p));
  }
}
