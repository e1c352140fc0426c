#include "stratum/continuum/continuum_model.hpp"

#include "stratum/continuum/parameter_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stratum::continuum {

namespace {

// Triangles of the two overlays in zone-corner numbering (grid.hpp): overlay I = 0, 1; II = 2, 3.
constexpr int kTri[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};

constexpr int kParallelMinZones = 10000;

double sign_of(double v) {
  return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

} // namespace

ContinuumModel::ContinuumModel(Grid grid,
                               const std::vector<TransverselyIsotropicConstants>& materials,
                               std::vector<int> zone_material)
    : grid_(std::move(grid)), zone_material_(std::move(zone_material)) {
  if (materials.empty()) {
    throw InvalidParameter("materials.size", 0, "at least one material is needed");
  }
  for (std::size_t m = 0; m < materials.size(); ++m) {
    check_admissible(materials[m], "material[" + std::to_string(m) + "].");
    laws_.emplace_back(materials[m]);
  }
  const int nz = grid_.n_zones();
  const int nn = grid_.n_nodes();
  if (nz == 0) {
    throw InvalidParameter("grid.n_zones", 0, "the grid has no zones");
  }
  if (zone_material_.empty()) {
    zone_material_.assign(nz, 0);
  }
  if (static_cast<int>(zone_material_.size()) != nz) {
    throw InvalidParameter("zone_material.size", static_cast<double>(zone_material_.size()),
                           "must equal the number of zones " + std::to_string(nz));
  }
  for (int z = 0; z < nz; ++z) {
    const int m = zone_material_[z];
    if (m < 0 || m >= static_cast<int>(laws_.size())) {
      throw InvalidParameter("zone_material[" + std::to_string(z) + "]", m,
                             "no such material (have " + std::to_string(laws_.size()) + ")");
    }
  }
  check_grid_geometry(grid_);
  colours_ = colour_zones(grid_);
  node_zones_.assign(nn, {});
  for (int z = 0; z < nz; ++z) {
    for (int n : grid_.zones[z])
      node_zones_[n].push_back(z);
  }
  for (int n = 0; n < nn; ++n) {
    // The Gershgorin pass keeps at most 64 neighbour nodes per node (16 zones x 4 corners).
    if (node_zones_[n].size() > 16) {
      throw InvalidParameter("node[" + std::to_string(n) + "] zone count",
                             static_cast<double>(node_zones_[n].size()),
                             "a node may be shared by at most 16 zones");
    }
  }
  inv2a_.resize(4 * nz);
  area_.resize(4 * nz);
  for (int z = 0; z < nz; ++z) {
    const auto& c = grid_.zones[z];
    for (int t = 0; t < 4; ++t) {
      const int p = c[kTri[t][0]], q = c[kTri[t][1]], r = c[kTri[t][2]];
      const double a2 = (grid_.x[q] - grid_.x[p]) * (grid_.y[r] - grid_.y[p]) -
                        (grid_.x[r] - grid_.x[p]) * (grid_.y[q] - grid_.y[p]);
      inv2a_[4 * z + t] = 1.0 / a2;
      area_[4 * z + t] = 0.5 * a2;
    }
  }
  sxx_.assign(4 * nz, 0.0);
  syy_.assign(4 * nz, 0.0);
  sxy_.assign(4 * nz, 0.0);
  szz_.assign(4 * nz, 0.0);
  u_.assign(2 * nn, 0.0);
  v_.assign(2 * nn, 0.0);
  f_.assign(2 * nn, 0.0);
  f_ext_.assign(2 * nn, 0.0);
  f_step_.assign(2 * nn, 0.0);
  target_u_.assign(2 * nn, 0.0);
  fixed_.assign(2 * nn, 0);
  added_k_.assign(nn, 0.0);
  k_bound_.assign(nn, 0.0);
  mass_.assign(nn, 0.0);
  f_app_.assign(nn, 0.0);
  quiet_index_.assign(nn, -1);
}

void ContinuumModel::set_mass_mode(MassMode mode) {
  mass_mode_ = mode;
  timestep_dirty_ = true;
}

void ContinuumModel::set_local_damping(double alpha) {
  require_in_closed("local_damping", alpha, 0.0, 0.99);
  alpha_ = alpha;
  timestep_dirty_ = true; // the damping gain enters the stability bound (update_timestep)
}

void ContinuumModel::set_timestep_safety(double s) {
  require_in_left_open("timestep_safety", s, 0.0, 1.0);
  safety_ = s;
  timestep_dirty_ = true;
}

void ContinuumModel::set_ratio_interval(int steps) {
  if (steps < 1) {
    throw InvalidParameter("ratio_interval", steps, "must be >= 1 step");
  }
  ratio_interval_ = steps;
}

void ContinuumModel::set_in_situ_stress(double sxx, double syy, double szz, double sxy) {
  require_finite("in_situ.sigma_x", sxx);
  require_finite("in_situ.sigma_y", syy);
  require_finite("in_situ.sigma_z", szz);
  require_finite("in_situ.sigma_xy", sxy);
  in_situ_ = {sxx, syy, sxy, szz};
  std::fill(sxx_.begin(), sxx_.end(), sxx);
  std::fill(syy_.begin(), syy_.end(), syy);
  std::fill(sxy_.begin(), sxy_.end(), sxy);
  std::fill(szz_.begin(), szz_.end(), szz);
}

void ContinuumModel::fix(int node, bool fix_x, bool fix_y) {
  if (fix_x)
    prescribe_displacement(node, 0, u_[2 * node]);
  if (fix_y)
    prescribe_displacement(node, 1, u_[2 * node + 1]);
}

void ContinuumModel::prescribe_displacement(int node, int dof, double value) {
  if (node < 0 || node >= n_nodes()) {
    throw InvalidParameter("node", node, "no such node");
  }
  if (dof != 0 && dof != 1) {
    throw InvalidParameter("dof", dof, "must be 0 (x) or 1 (y)");
  }
  require_finite("prescribed displacement [m]", value);
  fixed_[2 * node + dof] = 1;
  target_u_[2 * node + dof] = value;
}

void ContinuumModel::add_traction(
    const std::vector<std::array<int, 2>>& edges,
    const std::function<std::array<double, 3>(double, double)>& stress) {
  // 2-point Gauss on [0, 1]: exact for a traction linear along the edge times linear shapes.
  const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  for (const auto& e : edges) {
    const int a = e[0], b = e[1];
    const double dx = grid_.x[b] - grid_.x[a], dy = grid_.y[b] - grid_.y[a];
    const double len = std::hypot(dx, dy);
    const double nx = dy / len, ny = -dx / len;
    for (double xi : g) {
      const double px = grid_.x[a] + xi * dx, py = grid_.y[a] + xi * dy;
      const auto s = stress(px, py);
      const double tx = s[0] * nx + s[2] * ny, ty = s[2] * nx + s[1] * ny;
      const double w = 0.5 * len;
      f_ext_[2 * a] += w * (1.0 - xi) * tx;
      f_ext_[2 * a + 1] += w * (1.0 - xi) * ty;
      f_ext_[2 * b] += w * xi * tx;
      f_ext_[2 * b + 1] += w * xi * ty;
    }
  }
}

void ContinuumModel::add_persistent_force(int node, double fx, double fy) {
  f_ext_[2 * node] += fx;
  f_ext_[2 * node + 1] += fy;
}

void ContinuumModel::clear_persistent_forces() {
  std::fill(f_ext_.begin(), f_ext_.end(), 0.0);
}

void ContinuumModel::set_quiet_boundary(const std::vector<std::array<int, 2>>& edges) {
  for (const auto& e : edges) {
    const int a = e[0], b = e[1];
    int zone = -1;
    for (int z : node_zones_[a]) {
      const auto& c = grid_.zones[z];
      if (std::find(c.begin(), c.end(), b) != c.end()) {
        zone = z;
        break;
      }
    }
    if (zone < 0) {
      throw InvalidParameter("quiet boundary edge node", b, "the edge is not a zone edge");
    }
    const auto& law = zone_law(zone);
    const double rho = law.constants().density;
    require_positive("material density (quiet boundary)", rho);
    const double dx = grid_.x[b] - grid_.x[a], dy = grid_.y[b] - grid_.y[a];
    const double len = std::hypot(dx, dy);
    const double nx = dy / len, ny = -dx / len, tx = -ny, ty = nx;
    const auto& c = law.stiffness();
    auto gamma = [&](double ax, double ay, double bx, double by) {
      // a . Gamma(n) . b with Gamma_ik = C_ijkl n_j n_l in Voigt form (spec §1.8).
      const double c11 = c[0], c12 = c[1], c16 = c[2], c22 = c[4], c26 = c[5], c66 = c[8];
      const double gxx = c11 * nx * nx + 2 * c16 * nx * ny + c66 * ny * ny;
      const double gxy = c16 * nx * nx + (c12 + c66) * nx * ny + c26 * ny * ny;
      const double gyy = c66 * nx * nx + 2 * c26 * nx * ny + c22 * ny * ny;
      return ax * (gxx * bx + gxy * by) + ay * (gxy * bx + gyy * by);
    };
    const double zp = std::sqrt(rho * gamma(nx, ny, nx, ny)); // rho c_p
    const double zs = std::sqrt(rho * gamma(tx, ty, tx, ty)); // rho c_s
    const double w = 0.5 * len;
    const std::array<double, 3> d = {w * (zp * nx * nx + zs * tx * tx),
                                     w * (zp * nx * ny + zs * tx * ty),
                                     w * (zp * ny * ny + zs * ty * ty)};
    for (int n : {a, b}) {
      if (quiet_index_[n] < 0) {
        quiet_index_[n] = static_cast<int>(quiet_nodes_.size());
        quiet_nodes_.push_back(n);
        quiet_c_.push_back({0.0, 0.0, 0.0});
      }
      auto& q = quiet_c_[quiet_index_[n]];
      for (int k = 0; k < 3; ++k)
        q[k] += d[k];
    }
  }
}

void ContinuumModel::add_step_force(int node, double fx, double fy) {
  have_step_forces_ = true;
  f_step_[2 * node] += fx;
  f_step_[2 * node + 1] += fy;
}

void ContinuumModel::add_nodal_stiffness(int node, double k) {
  require_non_negative("added nodal stiffness [N/m]", k);
  added_k_[node] += k;
  timestep_dirty_ = true;
}

void ContinuumModel::clear_nodal_stiffness() {
  std::fill(added_k_.begin(), added_k_.end(), 0.0);
  timestep_dirty_ = true;
}

const TransverselyIsotropicElastic& ContinuumModel::zone_law(int zone) const {
  return laws_[zone_material_[zone]];
}

std::array<double, 64> ContinuumModel::zone_stiffness(int z) const {
  std::array<double, 64> k{};
  const auto& c = grid_.zones[z];
  const auto& cm = zone_law(z).stiffness();
  for (int t = 0; t < 4; ++t) {
    const int loc[3] = {kTri[t][0], kTri[t][1], kTri[t][2]};
    const int p = c[loc[0]], q = c[loc[1]], r = c[loc[2]];
    const double b[3] = {grid_.y[q] - grid_.y[r], grid_.y[r] - grid_.y[p], grid_.y[p] - grid_.y[q]};
    const double g[3] = {grid_.x[r] - grid_.x[q], grid_.x[p] - grid_.x[r], grid_.x[q] - grid_.x[p]};
    // Unscaled B (3 x 6); K_t = 0.5 A (B/2A)^T C (B/2A) = B^T C B / (8 A).
    double bm[3][6] = {};
    for (int a = 0; a < 3; ++a) {
      bm[0][2 * a] = b[a];
      bm[1][2 * a + 1] = g[a];
      bm[2][2 * a] = g[a];
      bm[2][2 * a + 1] = b[a];
    }
    double cb[3][6];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) {
        cb[i][j] = cm[3 * i] * bm[0][j] + cm[3 * i + 1] * bm[1][j] + cm[3 * i + 2] * bm[2][j];
      }
    }
    const double scale = 1.0 / (8.0 * area_[4 * z + t]);
    for (int i = 0; i < 6; ++i) {
      const int gi = 2 * loc[i / 2] + i % 2;
      for (int j = 0; j < 6; ++j) {
        const int gj = 2 * loc[j / 2] + j % 2;
        k[8 * gi + gj] += scale * (bm[0][i] * cb[0][j] + bm[1][i] * cb[1][j] + bm[2][i] * cb[2][j]);
      }
    }
  }
  return k;
}

std::vector<double> ContinuumModel::in_situ_forces() const {
  std::vector<double> f(2 * n_nodes(), 0.0);
  const auto s = in_situ_;
  for (int z = 0; z < n_zones(); ++z) {
    const auto& c = grid_.zones[z];
    for (const auto& t : kTri) {
      const int p = c[t[0]], q = c[t[1]], r = c[t[2]];
      const int nodes[3] = {p, q, r};
      const double b[3] = {grid_.y[q] - grid_.y[r], grid_.y[r] - grid_.y[p],
                           grid_.y[p] - grid_.y[q]};
      const double g[3] = {grid_.x[r] - grid_.x[q], grid_.x[p] - grid_.x[r],
                           grid_.x[q] - grid_.x[p]};
      for (int a = 0; a < 3; ++a) {
        f[2 * nodes[a]] -= 0.25 * (s.xx * b[a] + s.xy * g[a]);
        f[2 * nodes[a] + 1] -= 0.25 * (s.xy * b[a] + s.yy * g[a]);
      }
    }
  }
  return f;
}

void ContinuumModel::compute_stiffness_bounds() {
  // Exact absolute row sums of the assembled K, node by node (spec §1.8 Gershgorin): the signed
  // zone contributions are summed per neighbour DOF first (cancellation between zones is real),
  // then their absolute values are added.
  const int nn = n_nodes();
#pragma omp parallel for schedule(static)
  for (int n = 0; n < nn; ++n) {
    constexpr int kMaxNeighbours = 64;
    int nb[kMaxNeighbours];
    double acc[kMaxNeighbours][2][2] = {};
    int m = 0;
    for (int z : node_zones_[n]) {
      const auto& c = grid_.zones[z];
      const auto k = zone_stiffness(z);
      const int a = static_cast<int>(std::find(c.begin(), c.end(), n) - c.begin());
      for (int b = 0; b < 4; ++b) {
        int slot = 0;
        while (slot < m && nb[slot] != c[b])
          ++slot;
        if (slot == m && m < kMaxNeighbours) {
          nb[m++] = c[b];
        }
        for (int d = 0; d < 2; ++d) {
          for (int e = 0; e < 2; ++e) {
            acc[slot][d][e] += k[8 * (2 * a + d) + 2 * b + e];
          }
        }
      }
    }
    double sum[2] = {0.0, 0.0};
    for (int s = 0; s < m; ++s) {
      for (int d = 0; d < 2; ++d) {
        sum[d] += std::fabs(acc[s][d][0]) + std::fabs(acc[s][d][1]);
      }
    }
    k_bound_[n] = std::max(sum[0], sum[1]) + added_k_[n];
  }
}

void ContinuumModel::update_timestep() {
  compute_stiffness_bounds();
  const int nn = n_nodes();
  // Local damping multiplies each force component by 1 - alpha sign(F v), i.e. by up to 1 + alpha
  // when the velocity opposes the force; the leapfrog bound dt <= 2 sqrt(m/k) must hold for that
  // gain too. Without it, Gershgorin masses with s = 0.8 and alpha = 0.8 (0.64 x 1.8 > 1) diverged
  // on a grid of 10:1 zones (tests/continuum/test_hard_cases.cpp), where the bound is nearly tight.
  const double gain = 1.0 + alpha_;
  if (mass_mode_ == MassMode::static_scaled) {
    if (!quiet_nodes_.empty()) {
      throw InvalidParameter("quiet boundary nodes", static_cast<double>(quiet_nodes_.size()),
                             "quiet boundaries need real masses (MassMode::dynamic, spec §1.10)");
    }
    dt_ = 1.0;
    for (int n = 0; n < nn; ++n) {
      mass_[n] = gain * k_bound_[n] / (4.0 * safety_ * safety_);
    }
  } else {
    for (std::size_t m = 0; m < laws_.size(); ++m) {
      require_positive("material[" + std::to_string(m) + "].density (dynamic mode)",
                       laws_[m].constants().density);
    }
    std::fill(mass_.begin(), mass_.end(), 0.0);
    for (int z = 0; z < n_zones(); ++z) {
      const double rho = zone_law(z).constants().density;
      const auto& c = grid_.zones[z];
      for (int t = 0; t < 4; ++t) {
        // rho A_t / 3 per triangle node, times 1/2 for the overlay average (spec §1.8).
        const double share = rho * area_[4 * z + t] / 6.0;
        for (int a : kTri[t])
          mass_[c[a]] += share;
      }
    }
    double dt = 1e300;
    for (int n = 0; n < nn; ++n) {
      if (fixed_[2 * n] && fixed_[2 * n + 1])
        continue;
      if (k_bound_[n] > 0.0)
        dt = std::min(dt, 2.0 * std::sqrt(mass_[n] / (gain * k_bound_[n])));
    }
    dt_ = safety_ * dt;
    if (dt_limit_ > 0.0)
      dt_ = std::min(dt_, dt_limit_); // one global dt with a coupled partner (spec §4.4)
  }
  timestep_dirty_ = false;
}

void ContinuumModel::set_timestep_limit(double dt_max) {
  require_non_negative("timestep limit [s]", dt_max);
  if (dt_max != dt_limit_) {
    dt_limit_ = dt_max;
    timestep_dirty_ = true;
  }
}

double ContinuumModel::timestep() {
  if (timestep_dirty_)
    update_timestep();
  return dt_;
}

double ContinuumModel::nodal_mass(int n) {
  if (timestep_dirty_)
    update_timestep();
  return mass_[n];
}

double ContinuumModel::gershgorin_stiffness(int n) {
  if (timestep_dirty_)
    update_timestep();
  return k_bound_[n];
}

template <bool kMeasure> void ContinuumModel::step_once() {
  const int nn = n_nodes();
  const double dt = dt_;
  const double alpha = alpha_;
  const double* gx = grid_.x.data();
  const bool step_forces = have_step_forces_;
  const double* gy = grid_.y.data();
  double* f = f_.data();
  const double* v = v_.data();
  // Below ~1e4 zones a parallel region per step costs more than it saves (measured: a 768-zone grid
  // ran 5x slower on 2 threads); the results are identical either way (colour order).
  const bool parallel = n_zones() >= kParallelMinZones;
#pragma omp parallel if (parallel)
  {
#pragma omp for schedule(static)
    for (int n = 0; n < nn; ++n) {
      f[2 * n] = f_ext_[2 * n];
      f[2 * n + 1] = f_ext_[2 * n + 1];
      if (step_forces) {
        f[2 * n] += f_step_[2 * n];
        f[2 * n + 1] += f_step_[2 * n + 1];
      }
      if constexpr (kMeasure) {
        f_app_[n] = std::hypot(f_ext_[2 * n], f_ext_[2 * n + 1]) +
                    std::hypot(f_step_[2 * n], f_step_[2 * n + 1]);
      }
    }
    for (const auto& colour : colours_) {
      const int nc = static_cast<int>(colour.size());
#pragma omp for schedule(static)
      for (int k = 0; k < nc; ++k) {
        const int z = colour[k];
        const auto& c = grid_.zones[z];
        const auto& cm = laws_[zone_material_[z]].stiffness();
        const auto& zz = laws_[zone_material_[z]].szz_coefficients();
        const double c11 = cm[0], c12 = cm[1], c16 = cm[2], c22 = cm[4], c26 = cm[5], c66 = cm[8];
        // Triangle-local data laid out [local corner][triangle], so that the triangle loop below
        // is a 4-lane SIMD loop (spec §1.3: dN_k/dx = b_k/(2A), dN_k/dy = g_k/(2A) with
        // b_k = y_(k+1) - y_(k+2), g_k = x_(k+2) - x_(k+1), corners cyclic).
        double tb[3][4], tg[3][4], tvx[3][4], tvy[3][4];
        for (int t = 0; t < 4; ++t) {
          for (int j = 0; j < 3; ++j) {
            const int n0 = c[kTri[t][j]], n1 = c[kTri[t][(j + 1) % 3]],
                      n2 = c[kTri[t][(j + 2) % 3]];
            tb[j][t] = gy[n1] - gy[n2];
            tg[j][t] = gx[n2] - gx[n1];
            tvx[j][t] = v[2 * n0];
            tvy[j][t] = v[2 * n0 + 1];
          }
        }
        double tfx[3][4], tfy[3][4];
        double* sxx_z = sxx_.data() + 4 * z;
        double* syy_z = syy_.data() + 4 * z;
        double* sxy_z = sxy_.data() + 4 * z;
        double* szz_z = szz_.data() + 4 * z;
        const double* inv2a_z = inv2a_.data() + 4 * z;
#pragma omp simd
        for (int t = 0; t < 4; ++t) {
          const double s = dt * inv2a_z[t];
          const double exx =
              s * (tb[0][t] * tvx[0][t] + tb[1][t] * tvx[1][t] + tb[2][t] * tvx[2][t]);
          const double eyy =
              s * (tg[0][t] * tvy[0][t] + tg[1][t] * tvy[1][t] + tg[2][t] * tvy[2][t]);
          const double gxy =
              s * (tg[0][t] * tvx[0][t] + tg[1][t] * tvx[1][t] + tg[2][t] * tvx[2][t] +
                   tb[0][t] * tvy[0][t] + tb[1][t] * tvy[1][t] + tb[2][t] * tvy[2][t]);
          // Spec §1.5: sigma += C(theta) eps_dot dt, s_zz by eq. (Z).
          const double dxx = c11 * exx + c12 * eyy + c16 * gxy;
          const double dyy = c12 * exx + c22 * eyy + c26 * gxy;
          const double dxy = c16 * exx + c26 * eyy + c66 * gxy;
          const double sxx = sxx_z[t] + dxx, syy = syy_z[t] + dyy, sxy = sxy_z[t] + dxy;
          sxx_z[t] = sxx;
          syy_z[t] = syy;
          sxy_z[t] = sxy;
          szz_z[t] += zz[0] * dxx + zz[1] * dyy + zz[2] * dxy;
          // Spec §1.6: F_k -= 0.5 A_t B_k^T sigma = 0.25 (b_k, g_k) . sigma.
          const double qxx = 0.25 * sxx, qyy = 0.25 * syy, qxy = 0.25 * sxy;
          for (int j = 0; j < 3; ++j) {
            tfx[j][t] = -(qxx * tb[j][t] + qxy * tg[j][t]);
            tfy[j][t] = -(qxy * tb[j][t] + qyy * tg[j][t]);
          }
        }
        double fx[4] = {}, fy[4] = {};
        for (int t = 0; t < 4; ++t) {
          for (int j = 0; j < 3; ++j) {
            fx[kTri[t][j]] += tfx[j][t];
            fy[kTri[t][j]] += tfy[j][t];
          }
        }
        for (int a = 0; a < 4; ++a) {
          f[2 * c[a]] += fx[a];
          f[2 * c[a] + 1] += fy[a];
          if constexpr (kMeasure) {
            f_app_[c[a]] += std::hypot(fx[a], fy[a]);
          }
        }
      }
    }
#pragma omp for schedule(static)
    for (int n = 0; n < nn; ++n) {
      const double m = mass_[n];
      double fd[2];
      for (int d = 0; d < 2; ++d) {
        const int i = 2 * n + d;
        const double fi = f[i];
        fd[d] = fi - alpha * std::fabs(fi) * sign_of(v_[i]);
      }
      const int qi = quiet_index_[n];
      double vn[2];
      if (qi < 0) {
        vn[0] = v_[2 * n] + dt * fd[0] / m;
        vn[1] = v_[2 * n + 1] + dt * fd[1] / m;
      } else {
        // Semi-implicit dashpot (spec §1.10): (m I + dt D) v+ = m v- + dt F.
        const auto& dq = quiet_c_[qi];
        const double a11 = m + dt * dq[0], a12 = dt * dq[1], a22 = m + dt * dq[2];
        const double r1 = m * v_[2 * n] + dt * fd[0], r2 = m * v_[2 * n + 1] + dt * fd[1];
        const double det = a11 * a22 - a12 * a12;
        vn[0] = (a22 * r1 - a12 * r2) / det;
        vn[1] = (a11 * r2 - a12 * r1) / det;
      }
      for (int d = 0; d < 2; ++d) {
        const int i = 2 * n + d;
        if (fixed_[i]) {
          vn[d] = (target_u_[i] - u_[i]) / dt;
        }
        v_[i] = vn[d];
        u_[i] += dt * vn[d];
      }
    }
  }
  if constexpr (kMeasure) {
    double sum_unbal = 0.0, sum_app = 0.0, max_unbal = 0.0, local = 0.0;
    for (int n = 0; n < nn; ++n) {
      const double fxn = fixed_[2 * n] ? 0.0 : f[2 * n];
      const double fyn = fixed_[2 * n + 1] ? 0.0 : f[2 * n + 1];
      const double rx = fixed_[2 * n] ? f[2 * n] : 0.0;
      const double ry = fixed_[2 * n + 1] ? f[2 * n + 1] : 0.0;
      const double unbal = std::hypot(fxn, fyn);
      const double app = f_app_[n] + std::hypot(rx, ry); // fixity reaction counts as applied
      sum_unbal += unbal;
      sum_app += app;
      max_unbal = std::max(max_unbal, unbal);
      if (app > 0.0)
        local = std::max(local, unbal / app);
    }
    if (!std::isfinite(sum_unbal) || !std::isfinite(sum_app)) {
      throw std::runtime_error(
          "continuum grid: non-finite nodal force after step " + std::to_string(total_steps_ + 1) +
          " (numerical instability or invalid input); timestep " + std::to_string(dt_) + " s");
    }
    const double mean_app = sum_app / nn;
    ratio_.mean = mean_app > 0.0 ? sum_unbal / sum_app : 0.0;
    ratio_.max = mean_app > 0.0 ? max_unbal / mean_app : 0.0;
    ratio_.local = local;
  }
  if (step_forces) {
    std::fill(f_step_.begin(), f_step_.end(), 0.0);
    have_step_forces_ = false;
  }
  ++total_steps_;
}

void ContinuumModel::cycle(long n_steps) {
  if (timestep_dirty_)
    update_timestep();
  for (long s = 0; s < n_steps; ++s) {
    if (s + 1 == n_steps) {
      step_once<true>();
    } else {
      step_once<false>();
    }
  }
}

SolveReport ContinuumModel::solve(double target_ratio, long max_steps) {
  require_positive("target ratio", target_ratio);
  const auto t0 = std::chrono::steady_clock::now();
  if (timestep_dirty_)
    update_timestep();
  SolveReport rep;
  while (rep.steps < max_steps) {
    const long chunk = std::min<long>(ratio_interval_, max_steps - rep.steps);
    cycle(chunk);
    rep.steps += chunk;
    if (ratio_.mean <= target_ratio) {
      rep.converged = true;
      break;
    }
  }
  rep.ratio = ratio_;
  rep.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

PlaneStrainStress ContinuumModel::triangle_stress(int zone, int t) const {
  const int i = 4 * zone + t;
  return {sxx_[i], syy_[i], sxy_[i], szz_[i]};
}

PlaneStrainStress ContinuumModel::zone_stress(int z) const {
  PlaneStrainStress s;
  for (int o = 0; o < 2; ++o) {
    const int i0 = 4 * z + 2 * o, i1 = i0 + 1;
    const double w0 = area_[i0] / (area_[i0] + area_[i1]), w1 = 1.0 - w0;
    s.xx += 0.5 * (w0 * sxx_[i0] + w1 * sxx_[i1]);
    s.yy += 0.5 * (w0 * syy_[i0] + w1 * syy_[i1]);
    s.xy += 0.5 * (w0 * sxy_[i0] + w1 * sxy_[i1]);
    s.zz += 0.5 * (w0 * szz_[i0] + w1 * szz_[i1]);
  }
  return s;
}

void ContinuumModel::set_displacement(const std::vector<double>& u) {
  if (u.size() != u_.size()) {
    throw InvalidParameter("displacement vector size", static_cast<double>(u.size()),
                           "must be 2 x n_nodes = " + std::to_string(u_.size()));
  }
  u_ = u;
  std::fill(v_.begin(), v_.end(), 0.0);
  for (int z = 0; z < n_zones(); ++z) {
    const auto& c = grid_.zones[z];
    const auto& cm = zone_law(z).stiffness();
    const auto& zz = zone_law(z).szz_coefficients();
    for (int t = 0; t < 4; ++t) {
      const int p = c[kTri[t][0]], q = c[kTri[t][1]], r = c[kTri[t][2]];
      const double b[3] = {grid_.y[q] - grid_.y[r], grid_.y[r] - grid_.y[p],
                           grid_.y[p] - grid_.y[q]};
      const double g[3] = {grid_.x[r] - grid_.x[q], grid_.x[p] - grid_.x[r],
                           grid_.x[q] - grid_.x[p]};
      const int nodes[3] = {p, q, r};
      const double s = inv2a_[4 * z + t];
      double exx = 0, eyy = 0, gxy = 0;
      for (int a = 0; a < 3; ++a) {
        exx += s * b[a] * u[2 * nodes[a]];
        eyy += s * g[a] * u[2 * nodes[a] + 1];
        gxy += s * (g[a] * u[2 * nodes[a]] + b[a] * u[2 * nodes[a] + 1]);
      }
      const double dxx = cm[0] * exx + cm[1] * eyy + cm[2] * gxy;
      const double dyy = cm[3] * exx + cm[4] * eyy + cm[5] * gxy;
      const double dxy = cm[6] * exx + cm[7] * eyy + cm[8] * gxy;
      const int i = 4 * z + t;
      sxx_[i] = in_situ_.xx + dxx;
      syy_[i] = in_situ_.yy + dyy;
      sxy_[i] = in_situ_.xy + dxy;
      szz_[i] = in_situ_.zz + zz[0] * dxx + zz[1] * dyy + zz[2] * dxy;
    }
  }
}

double ContinuumModel::kinetic_energy() {
  if (timestep_dirty_)
    update_timestep();
  double e = 0.0;
  for (int n = 0; n < n_nodes(); ++n) {
    e += 0.5 * mass_[n] * (v_[2 * n] * v_[2 * n] + v_[2 * n + 1] * v_[2 * n + 1]);
  }
  return e;
}

} // namespace stratum::continuum
