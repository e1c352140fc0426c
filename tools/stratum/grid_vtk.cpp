// Continuum grid and coupling interface -> VTK arrays (see grid_vtk.hpp for names and signs).
#include "grid_vtk.hpp"

#include "stratum/coupling/lever_rule.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace stratum::driver {

void write_grid_vtu(const std::filesystem::path& file, const continuum::ContinuumModel& grid,
                    double time) {
  const int n_nodes = grid.n_nodes(), n_zones = grid.n_zones();
  std::vector<double> x(static_cast<std::size_t>(n_nodes)), y(x.size()), ux(x.size()), uy(x.size()),
      vx(x.size()), vy(x.size());
  std::vector<std::int64_t> node_id(x.size());
  for (int n = 0; n < n_nodes; ++n) {
    const auto k = static_cast<std::size_t>(n);
    x[k] = grid.node_x(n), y[k] = grid.node_y(n);
    ux[k] = grid.displacement_x(n), uy[k] = grid.displacement_y(n);
    vx[k] = grid.velocity_x(n), vy[k] = grid.velocity_y(n);
    node_id[k] = n;
  }
  std::vector<std::int64_t> quads;
  quads.reserve(4 * static_cast<std::size_t>(n_zones));
  std::vector<double> sxx, syy, sxy, szz, angle;
  std::vector<std::int64_t> zone_id;
  for (int z = 0; z < n_zones; ++z) {
    for (int c : grid.grid().zones[static_cast<std::size_t>(z)])
      quads.push_back(c);
    const continuum::PlaneStrainStress s = grid.zone_stress(z);
    sxx.push_back(s.xx), syy.push_back(s.yy), sxy.push_back(s.xy), szz.push_back(s.zz);
    angle.push_back(grid.zone_law(z).constants().bedding_angle);
    zone_id.push_back(z);
  }
  VtkArrays pd, cd;
  pd.add_vectors("displacement", ux, uy);
  pd.add_vectors("velocity", vx, vy);
  pd.add_ints("node_id", std::span<const std::int64_t>(node_id));
  pd.set_active_vectors("displacement");
  cd.add_symmetric_tensors_2d("stress", sxx, syy, sxy, szz);
  cd.add_scalars("material_angle", angle);
  cd.add_ints("zone_id", std::span<const std::int64_t>(zone_id));
  write_quad_grid_vtu(file, x, y, quads, pd, cd, time);
}

void write_interface_vtp(const std::filesystem::path& file,
                         const coupling::GridInterfaceView& nodes,
                         const coupling::ParticleWallView& segments, double time,
                         std::span<const int> grid_nodes) {
  const std::size_t n = nodes.n_interface_nodes();
  if (segments.n_segments() != n)
    throw std::invalid_argument("interface output " + file.string() + ": " +
                                std::to_string(segments.n_segments()) + " segments for " +
                                std::to_string(n) + " interface nodes");
  if (!grid_nodes.empty() && grid_nodes.size() != n)
    throw std::invalid_argument("interface output " + file.string() + ": " +
                                std::to_string(grid_nodes.size()) + " grid node ids for " +
                                std::to_string(n) + " interface nodes");
  std::vector<double> x(n), y(n), vx(n), vy(n), fx(n, 0.0), fy(n, 0.0);
  std::vector<std::int64_t> node(n), gnode(n, -1), lines;
  double area2 = 0.0; // twice the signed area of the node polygon: > 0 counter-clockwise
  for (std::size_t k = 0; k < n; ++k) {
    const coupling::Vec2 p = nodes.node_position(k), v = nodes.node_velocity(k);
    const coupling::Vec2 q = nodes.node_position((k + 1) % n);
    x[k] = p.x, y[k] = p.y, vx[k] = v.x, vy[k] = v.y;
    node[k] = static_cast<std::int64_t>(k);
    if (!grid_nodes.empty())
      gnode[k] = grid_nodes[k];
    area2 += p.x * q.y - q.x * p.y;
    lines.push_back(static_cast<std::int64_t>(k));
    lines.push_back(static_cast<std::int64_t>((k + 1) % n));
  }
  // Tangent of the counter-clockwise circuit and the normal out of the enclosed DEM region,
  // whichever way the nodes run.
  const double orient = area2 >= 0.0 ? 1.0 : -1.0;
  std::vector<double> tx(n), ty(n), tn(n), ts(n);
  std::vector<std::int32_t> n_contacts(n);
  std::vector<std::int64_t> segment(n);
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t b = (s + 1) % n;
    const coupling::Vec2 xa{x[s], y[s]}, xb{x[b], y[b]};
    const double dx = xb.x - xa.x, dy = xb.y - xa.y, len = std::hypot(dx, dy);
    if (!(len > 0.0))
      throw std::invalid_argument("interface output " + file.string() + ": segment " +
                                  std::to_string(s) + " has zero length");
    double sfx = 0.0, sfy = 0.0;
    const auto contacts = segments.segment_contacts(s);
    for (const coupling::SegmentContact& c : contacts) {
      // The lever rule of the coupler (spec §4.3): the nodes' share of the force on the wall.
      const auto split =
          coupling::split_force(c.force, coupling::segment_parameter(xa, xb, c.point));
      fx[s] += split[0].x, fy[s] += split[0].y;
      fx[b] += split[1].x, fy[b] += split[1].y;
      sfx += c.force.x, sfy += c.force.y;
    }
    const double ux = orient * dx / len, uy = orient * dy / len; // CCW tangent
    const double nx = uy, ny = -ux;                              // out of the DEM region
    tx[s] = sfx / len, ty[s] = sfy / len;
    tn[s] = tx[s] * nx + ty[s] * ny;
    ts[s] = tx[s] * ux + ty[s] * uy;
    n_contacts[s] = static_cast<std::int32_t>(contacts.size());
    segment[s] = static_cast<std::int64_t>(s);
  }
  VtkArrays pd, cd;
  pd.add_vectors("force", fx, fy);
  pd.add_vectors("velocity", vx, vy);
  pd.add_ints("node", std::span<const std::int64_t>(node));
  pd.add_ints("grid_node", std::span<const std::int64_t>(gnode));
  pd.set_active_vectors("force");
  cd.add_vectors("traction", tx, ty);
  cd.add_scalars("normal_traction", tn);
  cd.add_scalars("shear_traction", ts);
  cd.add_ints("n_contacts", std::span<const std::int32_t>(n_contacts));
  cd.add_ints("segment", std::span<const std::int64_t>(segment));
  cd.set_active_scalars("normal_traction");
  write_lines_vtp(file, x, y, lines, pd, cd, time);
}

} // namespace stratum::driver
