#include "stratum/continuum/hole_wall.hpp"

#include "stratum/continuum/parameter_check.hpp"

#include <cmath>

namespace stratum::continuum {

HoleWallResponse circular_hole_wall_response(const ContinuumModel& model, double cx, double cy) {
  const Grid& g = model.grid();
  const int n = static_cast<int>(g.inner_nodes.size());
  if (n < 8 || g.n_i != n || g.n_j < 2) {
    throw InvalidParameter("grid.inner_nodes", n,
                           "the wall response needs a ring grid with >= 8 wall nodes and >= 2 "
                           "zone rings");
  }
  const double a = std::hypot(g.x[g.inner_nodes[0]] - cx, g.y[g.inner_nodes[0]] - cy);
  for (int node : g.inner_nodes) {
    const double r = std::hypot(g.x[node] - cx, g.y[node] - cy);
    if (std::fabs(r - a) > 1e-9 * a) {
      throw InvalidParameter("hole wall node radius [m]", r,
                             "wall nodes are not on one circle about the given centre");
    }
  }
  const auto& u = model.displacement();
  const auto s0 = model.in_situ_stress();
  HoleWallResponse out;
  // Excavation strain along each wall edge (i -> i+1), the edge midpoint being at angle (i+0.5)
  // dphi.
  std::vector<double> edge_strain(n);
  for (int i = 0; i < n; ++i) {
    const int p = g.inner_nodes[i], q = g.inner_nodes[(i + 1) % n];
    const double ex = g.x[q] - g.x[p], ey = g.y[q] - g.y[p];
    const double len2 = ex * ex + ey * ey;
    edge_strain[i] = ((u[2 * q] - u[2 * p]) * ex + (u[2 * q + 1] - u[2 * p + 1]) * ey) / len2;
  }
  for (int i = 0; i < n; ++i) {
    const int node = g.inner_nodes[i];
    const double two_pi = 2.0 * std::acos(-1.0);
    double phi = std::atan2(g.y[node] - cy, g.x[node] - cx);
    if (phi < 0.0)
      phi += two_pi;
    // Ring grids place wall node i at 2 pi i / n exactly; report that value, not atan2's rounding.
    const double nominal = two_pi * i / n;
    if (std::fabs(phi - nominal) < 1e-9 || std::fabs(phi - nominal + two_pi) < 1e-9)
      phi = nominal;
    out.polar_angle.push_back(phi);
    const double c = std::cos(phi), s = std::sin(phi);
    out.radial_displacement.push_back(u[2 * node] * c + u[2 * node + 1] * s);
    // Zones of ring 0 touching this node: (i-1, 0) and (i, 0); ring 1 the same with j = 1.
    const int zl = (i + n - 1) % n, zr = i;
    const auto& law = model.zone_law(zr);
    const Voigt3 ts = stress_rotation(phi); // (xx, yy, xy) -> (rr, tt, rt)
    const Voigt3 ts_inv = invert3(ts);
    const Voigt3 bp = multiply3(transpose3(ts_inv), multiply3(law.compliance(), ts_inv));
    const double s0_rr = ts[0] * s0.xx + ts[1] * s0.yy + ts[2] * s0.xy;
    const double s0_tt = ts[3] * s0.xx + ts[4] * s0.yy + ts[5] * s0.xy;
    const double s0_rt = ts[6] * s0.xx + ts[7] * s0.yy + ts[8] * s0.xy;
    const double de_tt = 0.5 * (edge_strain[i] + edge_strain[(i + n - 1) % n]);
    // Row tt of B: (B_t r, B_tt, B_t6) = bp[3], bp[4], bp[5].
    out.hoop_stress.push_back(s0_tt + (de_tt + bp[3] * s0_rr + bp[5] * s0_rt) / bp[4]);
    // Zone extrapolation to the wall.
    double ring_s[2][3], ring_r[2];
    for (int j = 0; j < 2; ++j) {
      double sxx = 0, syy = 0, sxy = 0, rr = 0;
      for (int col : {zl, zr}) {
        const int z = j * n + col;
        const auto st = model.zone_stress(z);
        sxx += 0.5 * st.xx;
        syy += 0.5 * st.yy;
        sxy += 0.5 * st.xy;
        double zx = 0, zy = 0;
        for (int k : g.zones[z]) {
          zx += 0.25 * g.x[k];
          zy += 0.25 * g.y[k];
        }
        rr += 0.5 * std::hypot(zx - cx, zy - cy);
      }
      ring_s[j][0] = sxx;
      ring_s[j][1] = syy;
      ring_s[j][2] = sxy;
      ring_r[j] = rr;
    }
    const double w = (a - ring_r[0]) / (ring_r[1] - ring_r[0]);
    double sw[3];
    for (int k = 0; k < 3; ++k)
      sw[k] = ring_s[0][k] + w * (ring_s[1][k] - ring_s[0][k]);
    out.hoop_stress_zones.push_back(ts[3] * sw[0] + ts[4] * sw[1] + ts[5] * sw[2]);
  }
  return out;
}

} // namespace stratum::continuum
