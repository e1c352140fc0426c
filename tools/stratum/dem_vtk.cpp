// DEM state -> VTK arrays (see dem_vtk.hpp for the array names and sign conventions).
#include "dem_vtk.hpp"

#include <numbers>
#include <stdexcept>

namespace stratum::driver {

ReferencePositions ReferencePositions::capture(const dem::ParticleStore& p) {
  ReferencePositions r;
  r.x.resize(p.size());
  r.y.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    r.x[p.id[i]] = p.x[i];
    r.y[p.id[i]] = p.y[i];
  }
  return r;
}

void write_particles_vtp(const std::filesystem::path& file, const dem::ParticleStore& p,
                         double time, const ContactSnapshot* contacts,
                         const ReferencePositions* reference, const VtkArrays* extra) {
  const std::size_t n = p.size();
  VtkArrays a;
  a.add_scalars("radius", p.radius);
  a.set_active_scalars("radius");
  std::vector<std::int64_t> id(p.id.begin(), p.id.end());
  a.add_ints("id", std::span<const std::int64_t>(id));
  a.add_vectors("velocity", p.vx, p.vy);
  if (reference) {
    if (reference->x.size() != n || reference->y.size() != n)
      throw std::invalid_argument("particle output: " + std::to_string(reference->x.size()) +
                                  " reference positions for " + std::to_string(n) + " particles");
    std::vector<double> ux(n), uy(n);
    for (std::size_t i = 0; i < n; ++i) {
      ux[i] = p.x[i] - reference->x[p.id[i]];
      uy[i] = p.y[i] - reference->y[p.id[i]];
    }
    a.add_vectors("displacement", ux, uy);
  }
  a.add_scalars("angular_velocity", p.omega);
  a.add_vectors("force", p.fx, p.fy);
  if (contacts) {
    // A contact counts when it carried force in the last step (open pairs within the Verlet skin
    // do not). With stale forces (erasure in the last step) every listed pair counts.
    std::vector<std::int32_t> nc(n, 0);
    for (std::size_t c = 0; c < contacts->i1.size(); ++c) {
      const bool loaded =
          !contacts->forces_valid || contacts->fx[c] != 0.0 || contacts->fy[c] != 0.0;
      if (loaded) {
        ++nc[contacts->i1[c]];
        ++nc[contacts->i2[c]];
      }
    }
    a.add_ints("n_contacts", std::span<const std::int32_t>(nc));
  }
  if (extra) {
    for (const auto& e : extra->arrays()) {
      using K = VtkArrays::Array::Kind;
      switch (e.kind) {
      case K::float64:
        a.add_components(e.name, e.f64, e.n_components);
        break;
      case K::int64:
        a.add_ints(e.name, std::span<const std::int64_t>(e.i64));
        break;
      case K::int32:
        a.add_ints(e.name, std::span<const std::int32_t>(e.i32));
        break;
      case K::uint8:
        a.add_codes(e.name, e.u8);
        break;
      }
    }
  }
  write_points_vtp(file, p.x, p.y, a, time);
}

void write_contacts_vtp(const std::filesystem::path& file, const dem::ParticleStore& p,
                        const ContactSnapshot& c, double time) {
  const std::size_t n = c.i1.size();
  std::vector<double> x0(n), y0(n), x1(n), y1(n), fn(n), fs(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t a = c.i1[k], b = c.i2[k];
    x0[k] = p.x[a];
    y0[k] = p.y[a];
    x1[k] = p.x[b];
    y1[k] = p.y[b];
    const double dx = x1[k] - x0[k], dy = y1[k] - y0[k];
    const double len = std::hypot(dx, dy);
    // n̂ from centre 1 to centre 2; F2·n̂ > 0 pushes 2 away from 1: compression positive.
    const double nx = len > 0.0 ? dx / len : 1.0, ny = len > 0.0 ? dy / len : 0.0;
    fn[k] = c.fx[k] * nx + c.fy[k] * ny;
    fs[k] = -c.fx[k] * ny + c.fy[k] * nx;
  }
  VtkArrays a;
  a.add_scalars("normal_force", fn);
  a.add_scalars("shear_force", fs);
  a.add_codes("model", c.model);
  a.add_codes("bond_state", c.bond_state);
  a.add_ints("id1", std::span<const std::int64_t>(c.id1));
  a.add_ints("id2", std::span<const std::int64_t>(c.id2));
  a.set_active_scalars("normal_force");
  write_segments_vtp(file, x0, y0, x1, y1, a, time);
}

void write_cracks_vtp(const std::filesystem::path& file, const dem::CrackLog& cracks,
                      double segment_length, double time) {
  if (!(segment_length > 0.0) || !std::isfinite(segment_length))
    throw std::invalid_argument("crack output: segment length must be > 0");
  const auto& ev = cracks.events();
  const std::size_t n = ev.size();
  std::vector<double> x0(n), y0(n), x1(n), y1(n), t(n);
  std::vector<std::uint8_t> type(n);
  std::vector<std::int32_t> element(n);
  std::vector<std::int64_t> contact(n), step(n);
  const double h = 0.5 * segment_length;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& e = ev[k];
    const double len = std::hypot(e.nx, e.ny);
    const double nx = len > 0.0 ? e.nx / len : 1.0, ny = len > 0.0 ? e.ny / len : 0.0;
    // The crack lies in its plane: along t̂ = (−n_y, n_x).
    x0[k] = e.x + h * ny;
    y0[k] = e.y - h * nx;
    x1[k] = e.x - h * ny;
    y1[k] = e.y + h * nx;
    type[k] = static_cast<std::uint8_t>(e.mode);
    element[k] = e.element;
    contact[k] = static_cast<std::int64_t>(e.contact_id);
    step[k] = e.step;
    t[k] = e.time;
  }
  VtkArrays a;
  a.add_codes("type", type);
  a.add_ints("element", std::span<const std::int32_t>(element));
  a.add_ints("contact_id", std::span<const std::int64_t>(contact));
  a.add_ints("step", std::span<const std::int64_t>(step));
  a.add_scalars("time", t);
  a.set_active_scalars("type");
  write_segments_vtp(file, x0, y0, x1, y1, a, time);
}

void write_walls_vtp(const std::filesystem::path& file, const dem::WallSet& walls, double time) {
  constexpr int vessel_sides = 64; // drawing only: the contact uses the exact circle
  std::vector<double> x0, y0, x1, y1, fx, fy, vx, vy;
  std::vector<std::int32_t> index, nc;
  auto push = [&](std::size_t w, double ax, double ay, double bx, double by) {
    const dem::Wall& wall = walls[w];
    x0.push_back(ax);
    y0.push_back(ay);
    x1.push_back(bx);
    y1.push_back(by);
    fx.push_back(wall.force_x);
    fy.push_back(wall.force_y);
    vx.push_back(wall.vx);
    vy.push_back(wall.vy);
    index.push_back(static_cast<std::int32_t>(w));
    nc.push_back(static_cast<std::int32_t>(wall.n_contacts));
  };
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const dem::Wall& wall = walls[w];
    if (wall.kind == dem::WallKind::segment) {
      push(w, wall.ax, wall.ay, wall.bx, wall.by);
    } else {
      for (int k = 0; k < vessel_sides; ++k) {
        const double a0 = 2.0 * std::numbers::pi * k / vessel_sides;
        const double a1 = 2.0 * std::numbers::pi * (k + 1) / vessel_sides;
        push(w, wall.ax + wall.radius * std::cos(a0), wall.ay + wall.radius * std::sin(a0),
             wall.ax + wall.radius * std::cos(a1), wall.ay + wall.radius * std::sin(a1));
      }
    }
  }
  VtkArrays a;
  a.add_ints("wall_index", std::span<const std::int32_t>(index));
  a.add_vectors("force", fx, fy);
  a.add_vectors("velocity", vx, vy);
  a.add_ints("n_contacts", std::span<const std::int32_t>(nc));
  write_segments_vtp(file, x0, y0, x1, y1, a, time);
}

} // namespace stratum::driver
