#pragma once
// Explicit Lagrangian finite-difference grid in the style of FLAC (spec continuum_coupling.md §1),
// plane strain, small strain (geometry frozen: the far field strains are ~1e-3, spec §1.5), with
// the transversely isotropic elastic law of spec §2.
//
// One cycle (spec §1.1, §1.11), velocities at half steps:
//  1. per triangle (4 per zone, two overlays, spec §1.2): strain increment B_t v dt (spec §1.3);
//  2. stress increment C(theta) (exx, eyy, gxy) and s_zz by eq. (Z) (spec §1.5);
//  3. nodal forces -0.5 A_t B_t^T sigma_t, the 0.5 being the overlay average (spec §1.6), plus
//     persistent external forces (tractions, excavation forces) and per-step forces (coupling);
//  4. local damping F - alpha |F| sign(v) (spec §1.7), v += dt F/m; fixed DOFs follow their
//     prescribed displacement; quiet-boundary dashpots are integrated semi-implicitly (spec §1.10);
//  5. u += dt v.
// Mixed discretisation is off (spec §1.4 decision): the operator K = sum_z sum_t 0.5 A_t B_t^T C
// B_t is symmetric and is the one solve_static_cholmod() factors.
//
// Masses (spec §1.8): MassMode::dynamic uses the lumped real mass rho A_t/6 per triangle node and
// dt = s min_n 2 sqrt(m_n/((1 + alpha) k_n)); MassMode::static_scaled uses dt = 1 and
// m_n = (1 + alpha) k_n/(4 s^2). k_n is the Gershgorin bound max_d sum_j |K_(n,d),j| of the
// assembled stiffness plus any added nodal stiffness (coupling contacts, spec §4.3); s =
// timestep_safety (default 0.8). The factor 1 + alpha is not in spec §1.8: local damping scales a
// force by up to 1 + alpha, and without the factor a 10:1-zone grid diverged at alpha = 0.8.
// A non-finite force aborts with std::runtime_error (never a silent NaN result).
//
// Determinism: zones are coloured so that zones of one colour share no node; the zone loop of each
// colour runs in parallel and adds straight into the nodes; every node receives its contributions
// in colour order, whatever the thread count.
//
// Unbalanced-force ratios (spec §1.9, Itasca definitions without their 0.1 display factors):
// mean = mean|F_unbal| / mean|F_app|, max = max|F_unbal| / mean|F_app|, local = max_n
// |F_unbal|/|F_app| with F_app the sum of the magnitudes of all force contributions at a node
// (zones, external, per-step forces, fixity reactions) and F_unbal excluding fixed DOFs.
#include "stratum/continuum/grid.hpp"
#include "stratum/continuum/grid_state.hpp"
#include "stratum/continuum/transversely_isotropic.hpp"

#include <array>
#include <functional>
#include <vector>

namespace stratum::continuum {

enum class MassMode {
  static_scaled, ///< dt = 1, inertial masses from the stiffness (quasi-static solutions)
  dynamic,       ///< real masses, timestep from the stiffest direction
};

/// Unbalanced-force ratios of spec §1.9 (plain ratios, no Itasca display factors).
struct ForceRatio {
  double mean = 0.0;  ///< mean |F_unbal| / mean |F_app|
  double max = 0.0;   ///< max |F_unbal| / mean |F_app|
  double local = 0.0; ///< max over nodes of |F_unbal| / |F_app|
};

struct SolveReport {
  long steps = 0;         ///< cycles run by this call
  bool converged = false; ///< ratio.mean <= target reached
  ForceRatio ratio;       ///< at the last evaluation
  double wall_time_s = 0; ///< wall-clock time of this call [s]
};

/// In-plane stress plus s_zz of a zone or triangle [Pa], tension positive.
struct PlaneStrainStress {
  double xx = 0, yy = 0, xy = 0, zz = 0;
};

class ContinuumModel {
public:
  /// zone_material[z] indexes materials; empty means material 0 everywhere. Validates the grid
  /// geometry (check_grid_geometry) and every material (check_admissible).
  ContinuumModel(Grid grid, const std::vector<TransverselyIsotropicConstants>& materials,
                 std::vector<int> zone_material = {});

  // --- settings ------------------------------------------------------------------------------
  void set_mass_mode(MassMode mode);
  MassMode mass_mode() const { return mass_mode_; }
  /// Local damping coefficient alpha in [0, 1) (spec §1.7; FLAC default 0.8).
  void set_local_damping(double alpha);
  double local_damping() const { return alpha_; }
  /// Safety factor s in (0, 1] on the Gershgorin stability bound (spec §1.8; default 0.8).
  void set_timestep_safety(double s);
  /// Steps between ratio evaluations in solve() (default 10).
  void set_ratio_interval(int steps);

  // --- initial state and boundary conditions ---------------------------------------------------
  /// Uniform initial stress in every triangle (spec §1.10) [Pa], tension positive.
  void set_in_situ_stress(double sxx, double syy, double szz, double sxy = 0.0);
  const PlaneStrainStress& in_situ_stress() const { return in_situ_; }
  /// Fixes DOFs of a node at their current displacement (fixed / roller).
  void fix(int node, bool fix_x, bool fix_y);
  /// Fixes one DOF (0 = x, 1 = y) and prescribes its displacement [m]; the explicit scheme reaches
  /// it in one step, the static solve imposes it exactly.
  void prescribe_displacement(int node, int dof, double value);
  bool is_fixed(int node, int dof) const { return fixed_[2 * node + dof] != 0; }
  double prescribed_displacement(int node, int dof) const { return target_u_[2 * node + dof]; }
  /// Persistent traction t = sigma(x, y) n on the given edges (outward normal (dy, -dx)/L),
  /// integrated with 2-point Gauss and linear shape functions (consistent nodal forces, spec
  /// §1.10). stress(x, y) returns (sxx, syy, sxy) [Pa].
  void add_traction(const std::vector<std::array<int, 2>>& edges,
                    const std::function<std::array<double, 3>(double, double)>& stress);
  /// Persistent external nodal force [N/m] (excavation relaxation, exact boundary forces).
  void add_persistent_force(int node, double fx, double fy);
  void clear_persistent_forces();
  double persistent_force(int node, int dof) const { return f_ext_[2 * node + dof]; }
  /// Viscous (Lysmer-Kuhlemeyer) dashpots on the edges (spec §1.10), rho c_p and rho c_s from the
  /// acoustic tensor of the adjacent material in the edge frame. Dynamic mode only.
  void set_quiet_boundary(const std::vector<std::array<int, 2>>& edges);

  // --- narrow coupling API (spec §4.3)
  // ------------------------------------------------------------
  int n_nodes() const { return grid_.n_nodes(); }
  int n_zones() const { return grid_.n_zones(); }
  const Grid& grid() const { return grid_; }
  double node_x(int n) const { return grid_.x[n]; } ///< reference position [m]
  double node_y(int n) const { return grid_.y[n]; }
  double displacement_x(int n) const { return u_[2 * n]; } ///< [m]
  double displacement_y(int n) const { return u_[2 * n + 1]; }
  double velocity_x(int n) const { return v_[2 * n]; } ///< [m/s] at the last half step
  double velocity_y(int n) const { return v_[2 * n + 1]; }
  /// Force applied during the next cycle only (coupling contact forces) [N/m].
  void add_step_force(int node, double fx, double fy);
  /// Extra stiffness at a node for the stability estimate (coupling contacts) [N/m/m]; takes effect
  /// at the next update_timestep() (called automatically when the value changed).
  void add_nodal_stiffness(int node, double k);
  void clear_nodal_stiffness();

  // --- stepping ------------------------------------------------------------------------------
  /// Recomputes k_n, masses and dt (spec §1.8). Called automatically before a cycle when needed.
  void update_timestep();
  /// Upper bound on the dynamic-mode timestep [s] (0 = none): a coupled partner's dt, so that both
  /// run with one global dt = min(dt_DEM, dt_FD) (spec §4.4). Ignored in static_scaled mode.
  void set_timestep_limit(double dt_max);
  double timestep();
  double nodal_mass(int n);
  void cycle(long n_steps);
  /// Cycles until ratio().mean <= target (checked every ratio interval) or max_steps.
  SolveReport solve(double target_ratio = 1e-5, long max_steps = 10'000'000);
  /// Ratio of the last cycle whose forces were measured (solve() measures every interval; cycle()
  /// measures on its last step).
  const ForceRatio& ratio() const { return ratio_; }
  long total_steps() const { return total_steps_; }

  // --- results -------------------------------------------------------------------------------
  /// Zone stress: area-weighted mean over each overlay, averaged over the two (spec §1.11).
  PlaneStrainStress zone_stress(int zone) const;
  PlaneStrainStress triangle_stress(int zone, int triangle) const;
  const std::vector<double>& displacement() const { return u_; } ///< interleaved (ux, uy) [m]
  /// Sets the displacement (interleaved, 2 n_nodes) as the static solution: v = 0 and every
  /// triangle stress = in-situ + C B_t u.
  void set_displacement(const std::vector<double>& u);
  /// Kinetic energy with the current (possibly scaled) masses [J/m].
  double kinetic_energy();

  // --- checkpoints (grid_state.hpp) ------------------------------------------------------------
  /// The complete dynamic state, for a checkpoint.
  GridState state() const;
  /// Replaces the dynamic state by `s` (written by state() of a model built from the same grid and
  /// materials). Everything is checked before anything is replaced: throws InvalidParameter naming
  /// the field for a size that does not fit this grid, or a node that is not where the saved
  /// grid had it (another grid was built).
  void restore(const GridState& s);

  // --- operator data (static solve, tests) ----------------------------------------------------
  /// 8x8 zone stiffness sum_t 0.5 A_t B_t^T C B_t, DOF order (c0x, c0y, c1x, ..., c3y) [N/m/m].
  std::array<double, 64> zone_stiffness(int zone) const;
  /// Nodal forces of the in-situ stress, -sum 0.5 A_t B_t^T sigma0 (interleaved) [N/m].
  std::vector<double> in_situ_forces() const;
  const TransverselyIsotropicElastic& zone_law(int zone) const;
  /// Gershgorin stiffness bound k_n (spec §1.8) [N/m/m].
  double gershgorin_stiffness(int n);

private:
  template <bool kMeasure> void step_once();
  void compute_stiffness_bounds();

  Grid grid_;
  std::vector<TransverselyIsotropicElastic> laws_;
  std::vector<int> zone_material_;
  std::vector<std::vector<int>> colours_;
  std::vector<std::vector<int>> node_zones_; // zones touching each node, ascending

  MassMode mass_mode_ = MassMode::static_scaled;
  double alpha_ = 0.8;
  double safety_ = 0.8;
  int ratio_interval_ = 10;
  bool timestep_dirty_ = true;
  bool have_step_forces_ = false;

  PlaneStrainStress in_situ_;
  std::vector<double> inv2a_;                 // 1/(2 A_t), 4 per zone
  std::vector<double> area_;                  // A_t, 4 per zone
  std::vector<double> sxx_, syy_, sxy_, szz_; // per triangle, 4 per zone

  std::vector<double> u_, v_, f_, f_ext_, f_step_; // interleaved per node
  std::vector<double> target_u_;
  std::vector<unsigned char> fixed_;
  std::vector<double> added_k_, k_bound_, mass_;
  std::vector<double> f_app_;
  double dt_ = 1.0;
  double dt_limit_ = 0.0;

  // Quiet boundary: per node a 2x2 dashpot matrix (xx, xy, yy) [N s/m/m].
  std::vector<int> quiet_nodes_;
  std::vector<std::array<double, 3>> quiet_c_;
  std::vector<int> quiet_index_; // node -> index in quiet_nodes_, or -1

  ForceRatio ratio_;
  long total_steps_ = 0;
};

} // namespace stratum::continuum
