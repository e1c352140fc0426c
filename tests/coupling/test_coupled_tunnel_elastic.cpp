// ctest-labels: verification integration
// Elastic coupled tunnel, small fast version (issue 6 verification item 3; the full resolution is
// test_coupled_tunnel_elastic_slow.cpp): an unbreakable isotropic bonded DEM lattice with its
// moduli matched to an isotropic grid; wall displacement and hoop stress against Kirsch and
// against the grid-only model of the same geometry (tunnel_elastic_fixture.hpp).
#include "tunnel_elastic_fixture.hpp"

#include <doctest/doctest.h>

using namespace coupling_test;

TEST_CASE("elastic coupled tunnel (a/R = 40): Kirsch within 10 %, grid-only within 5 %") {
  // a = 1 m, R = a/40, a 4 m DEM region (the interface at 2a from the centre) in a 30 m grid:
  // ~7,100 disks. The error falls with R/a (the disks at a free surface form a softer skin); the
  // convergence study test_coupled_tunnel_elastic_slow.cpp measured u_r vs grid-only 7.5 % at
  // a/R = 20, 4.0 % at 40, 1.6 % at 80 (an earlier run in a 5 m region: 14 % at a/R = 10), so
  // a/R = 40 is the coarsest lattice of that series that meets the 5 %.
  TunnelElasticSetup s;
  s.radius = 0.025, s.region = 4.0, s.segments_per_side = 10;
  const TunnelElasticResult r = run_elastic_tunnel(s);
  REQUIRE(r.converged);
  const double eu_k = std::abs(r.u_wall / r.u_kirsch - 1.0);
  const double eu_g = std::abs(r.u_wall / r.u_grid - 1.0);
  const double eh_k = std::abs(r.hoop / r.hoop_kirsch - 1.0);
  const double eh_g = std::abs(r.hoop / r.hoop_grid - 1.0);
  std::cout << "  errors: u_r vs Kirsch " << 100 * eu_k << " %, vs grid-only " << 100 * eu_g
            << " %; hoop vs Kirsch " << 100 * eh_k << " %, vs grid-only " << 100 * eh_g << " %\n";
  // Issue 6 item 3 tolerances. Kirsch (infinite plate) differs from the 30 m box with a fixed
  // outer boundary by O((a / 15 m)^2) ~ 0.5 %, the rest of the 10 % is for the discreteness of a
  // wall with a/R = 40; the grid-only model has the same box, so only the discreteness and the
  // interface remain (5 %).
  CHECK(eu_k < 0.10);
  CHECK(eh_k < 0.10);
  CHECK(eu_g < 0.05);
  CHECK(eh_g < 0.05);
}
