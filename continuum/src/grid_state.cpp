// ContinuumModel::state / restore (grid_state.hpp): the model's dynamic state as plain data.
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/parameter_check.hpp"

#include <bit>
#include <cstdint>
#include <string>

namespace stratum::continuum {

GridState ContinuumModel::state() const {
  GridState s;
  s.node_x = grid_.x;
  s.node_y = grid_.y;
  s.n_zones = n_zones();
  s.mass_mode = static_cast<int>(mass_mode_);
  s.local_damping = alpha_;
  s.timestep_safety = safety_;
  s.ratio_interval = ratio_interval_;
  s.u = u_, s.v = v_, s.f = f_, s.f_ext = f_ext_, s.f_step = f_step_, s.target_u = target_u_;
  s.fixed.assign(fixed_.begin(), fixed_.end());
  s.have_step_forces = have_step_forces_;
  s.added_stiffness = added_k_, s.stiffness_bound = k_bound_, s.mass = mass_;
  s.applied_force = f_app_;
  s.sxx = sxx_, s.syy = syy_, s.sxy = sxy_, s.szz = szz_;
  s.in_situ_xx = in_situ_.xx, s.in_situ_yy = in_situ_.yy, s.in_situ_xy = in_situ_.xy;
  s.in_situ_zz = in_situ_.zz;
  s.dt = dt_, s.dt_limit = dt_limit_;
  s.timestep_dirty = timestep_dirty_;
  s.ratio_mean = ratio_.mean, s.ratio_max = ratio_.max, s.ratio_local = ratio_.local;
  s.total_steps = total_steps_;
  return s;
}

namespace {

void check_size(const char* field, std::size_t have, std::size_t want) {
  if (have != want)
    throw InvalidParameter(
        std::string("grid state '") + field + "' size", static_cast<double>(have),
        "this grid needs " + std::to_string(want) + " (the state is of another grid)");
}

} // namespace

void ContinuumModel::restore(const GridState& s) {
  const std::size_t nn = static_cast<std::size_t>(n_nodes());
  const std::size_t nt = 4 * static_cast<std::size_t>(n_zones());
  if (s.n_zones != n_zones())
    throw InvalidParameter("grid state zone count", static_cast<double>(s.n_zones),
                           "this grid has " + std::to_string(n_zones()) +
                               " zones (the state is of another grid)");
  check_size("node_x", s.node_x.size(), nn);
  check_size("node_y", s.node_y.size(), nn);
  for (std::size_t n = 0; n < nn; ++n) {
    // Bit for bit: the restarted run rebuilds the grid with the same arithmetic, and any other
    // grid, however close, would not continue bitwise.
    if (std::bit_cast<std::uint64_t>(s.node_x[n]) != std::bit_cast<std::uint64_t>(grid_.x[n]) ||
        std::bit_cast<std::uint64_t>(s.node_y[n]) != std::bit_cast<std::uint64_t>(grid_.y[n]))
      throw InvalidParameter("grid state node " + std::to_string(n) + " x", s.node_x[n],
                             "the saved grid has this node elsewhere than the rebuilt grid (x = " +
                                 std::to_string(grid_.x[n]) + " m): another grid was built");
  }
  const struct {
    const char* name;
    std::size_t have, want;
  } sizes[] = {{"u", s.u.size(), 2 * nn},
               {"v", s.v.size(), 2 * nn},
               {"f", s.f.size(), 2 * nn},
               {"f_ext", s.f_ext.size(), 2 * nn},
               {"f_step", s.f_step.size(), 2 * nn},
               {"target_u", s.target_u.size(), 2 * nn},
               {"fixed", s.fixed.size(), 2 * nn},
               {"added_stiffness", s.added_stiffness.size(), nn},
               {"stiffness_bound", s.stiffness_bound.size(), nn},
               {"mass", s.mass.size(), nn},
               {"applied_force", s.applied_force.size(), nn},
               {"sxx", s.sxx.size(), nt},
               {"syy", s.syy.size(), nt},
               {"sxy", s.sxy.size(), nt},
               {"szz", s.szz.size(), nt}};
  for (const auto& z : sizes)
    check_size(z.name, z.have, z.want);
  if (s.mass_mode != static_cast<int>(MassMode::static_scaled) &&
      s.mass_mode != static_cast<int>(MassMode::dynamic))
    throw InvalidParameter("grid state mass_mode", s.mass_mode, "not a MassMode");
  require_in_closed("grid state local_damping", s.local_damping, 0.0, 0.99);
  require_in_left_open("grid state timestep_safety", s.timestep_safety, 0.0, 1.0);
  if (s.ratio_interval < 1)
    throw InvalidParameter("grid state ratio_interval", s.ratio_interval, "must be >= 1");
  require_non_negative("grid state dt_limit", s.dt_limit);

  // Everything is checked: replace the state.
  mass_mode_ = static_cast<MassMode>(s.mass_mode);
  alpha_ = s.local_damping;
  safety_ = s.timestep_safety;
  ratio_interval_ = s.ratio_interval;
  u_ = s.u, v_ = s.v, f_ = s.f, f_ext_ = s.f_ext, f_step_ = s.f_step, target_u_ = s.target_u;
  fixed_.assign(s.fixed.begin(), s.fixed.end());
  have_step_forces_ = s.have_step_forces;
  added_k_ = s.added_stiffness, k_bound_ = s.stiffness_bound, mass_ = s.mass;
  f_app_ = s.applied_force;
  sxx_ = s.sxx, syy_ = s.syy, sxy_ = s.sxy, szz_ = s.szz;
  in_situ_ = {s.in_situ_xx, s.in_situ_yy, s.in_situ_xy, s.in_situ_zz};
  dt_ = s.dt, dt_limit_ = s.dt_limit;
  timestep_dirty_ = s.timestep_dirty;
  ratio_ = {s.ratio_mean, s.ratio_max, s.ratio_local};
  total_steps_ = static_cast<long>(s.total_steps);
}

} // namespace stratum::continuum
