// ctest-labels: slow verification
// Elastic coupled tunnel, convergence study (issue 6 verification item 3; the default-run check at
// a/R = 40 is test_coupled_tunnel_elastic.cpp): a = 1 m, a 4 m DEM region in a 30 m grid, disk
// radius R = a/20, a/40, a/80 (~1,800 to ~29,000 disks). Reports the errors against Kirsch and
// against the grid-only model of the same geometry and their observed order in R/a
// (tunnel_elastic_fixture.hpp).
#include "tunnel_elastic_fixture.hpp"

#include <doctest/doctest.h>

#include <vector>

using namespace coupling_test;

TEST_CASE("elastic coupled tunnel: errors fall with R/a; a/R = 80 within the issue's tolerances") {
  struct Errors {
    double u_kirsch, u_grid, hoop_kirsch, hoop_grid;
  };
  std::vector<Errors> e;
  const double ratios[] = {20.0, 40.0, 80.0};
  for (double ar : ratios) {
    TunnelElasticSetup s;
    s.radius = 1.0 / ar, s.region = 4.0, s.segments_per_side = 10;
    s.max_cycles = 400000;
    const TunnelElasticResult r = run_elastic_tunnel(s);
    REQUIRE(r.converged);
    e.push_back({std::abs(r.u_wall / r.u_kirsch - 1.0), std::abs(r.u_wall / r.u_grid - 1.0),
                 std::abs(r.hoop / r.hoop_kirsch - 1.0), std::abs(r.hoop / r.hoop_grid - 1.0)});
    std::cout << "  a/R = " << ar << ": u_r vs Kirsch " << 100 * e.back().u_kirsch
              << " %, vs grid-only " << 100 * e.back().u_grid << " %; hoop vs Kirsch "
              << 100 * e.back().hoop_kirsch << " %, vs grid-only " << 100 * e.back().hoop_grid
              << " %\n";
  }
  for (std::size_t k = 1; k < e.size(); ++k) {
    std::cout << "  observed order (a/R " << ratios[k - 1] << " -> " << ratios[k]
              << "): u_r vs grid-only " << std::log2(e[k - 1].u_grid / e[k].u_grid)
              << ", hoop vs grid-only " << std::log2(e[k - 1].hoop_grid / e[k].hoop_grid) << "\n";
    // The free-surface skin is one disk thick, so its error falls with R/a; the coupled-interface
    // and grid parts do not, hence no fixed order is asserted, only that refinement helps.
    CHECK(e[k].u_grid < e[k - 1].u_grid);
    CHECK(e[k].hoop_grid < e[k - 1].hoop_grid);
  }
  // Issue 6 item 3 tolerances at the finest lattice; the 30 m box with a fixed boundary differs
  // from Kirsch's infinite plate by ~1 % (grid-only vs Kirsch), inside the 10 %.
  CHECK(e.back().u_kirsch < 0.10);
  CHECK(e.back().hoop_kirsch < 0.10);
  CHECK(e.back().u_grid < 0.05);
  CHECK(e.back().hoop_grid < 0.05);
}
