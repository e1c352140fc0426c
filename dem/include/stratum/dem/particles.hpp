#pragma once
// Particle storage for 2D disks of unit thickness (spec dem.md §1.1): m = rho pi R^2, I = m R^2
// / 2.
//
// Structure of arrays, in *storage order*. Every particle also has a *stable id* (0, 1, 2, ... in
// order of creation) that never changes; the storage order may be permuted for memory locality
// (ParticleStore::apply_permutation, called by the simulation after a neighbour rebuild). Contacts
// are keyed by stable ids (piece 1 = the smaller id, spec "Sign conventions") and cache storage
// indices for the hot loop; the simulation refreshes those indices after every permutation.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace stratum::dem {

class StateArchive; // simulation_state.hpp

class ParticleStore {
public:
  /// Adds a disk at rest. Throws InvalidParameter for a non-finite coordinate or a non-positive
  /// radius or density. Returns the particle's stable id.
  std::uint32_t add(double x, double y, double radius, double density);

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }

  /// Storage index of a stable id.
  std::uint32_t index_of(std::uint32_t stable_id) const { return index_of_id_[stable_id]; }

  /// Changes the radius of the particle at storage index i, keeping its density (mass and moment
  /// of inertia follow). Throws InvalidParameter for a non-positive radius. Always change radii
  /// through this function (not by writing `radius`): the neighbour search watches radius_version.
  void set_radius(std::size_t i, double radius);
  /// Changes the density (mass and moment of inertia follow). Throws for a non-positive density.
  void set_density(std::size_t i, double density);
  /// Scales the inertial mass and moment of inertia of particle i by `factor` >= 1 (density
  /// scaling, spec §1.5); the gravitational mass `mass[i]` is unchanged. factor = 1 restores.
  void set_inertial_scale(std::size_t i, double factor);

  /// Reorders all arrays so that new storage slot k holds what was in slot new_to_old[k].
  void apply_permutation(const std::vector<std::uint32_t>& new_to_old);

  // ---- per-particle arrays, storage order (public for the hot loops; keep sizes equal) ----
  std::vector<double> x, y;             ///< centre [m], at time t
  std::vector<double> vx, vy;           ///< velocity [m/s], at time t - dt/2 (leapfrog, spec §1.2)
  std::vector<double> theta, omega;     ///< rotation [rad] at t, spin [rad/s] at t - dt/2
  std::vector<double> radius;           ///< [m]
  std::vector<double> density;          ///< [kg/m^3]
  std::vector<double> mass;             ///< rho pi R^2, per unit thickness [kg/m]
  std::vector<double> inertia;          ///< m R^2 / 2 [kg m^2/m]
  std::vector<double> inv_mass;         ///< 1 / (inertial mass) (density scaling included) [m/kg]
  std::vector<double> inv_inertia;      ///< 1 / (inertial moment of inertia)
  std::vector<double> inertial_mass;    ///< mass x density-scaling factor [kg/m]
  std::vector<double> inertial_inertia; ///< inertia x density-scaling factor [kg m^2/m]
  std::vector<double> fx, fy, moment;   ///< total contact + applied force/moment of the last step
  std::vector<double> fx_applied, fy_applied, moment_applied; ///< user loads, kept between steps
  /// 1 = velocity prescribed (not integrated from forces, no damping); the particle still moves.
  std::vector<std::uint8_t> fixed;
  std::vector<std::uint32_t> id; ///< stable id of each storage slot

  /// Incremented by every add() and set_radius().
  std::uint64_t radius_version() const { return radius_version_; }

  /// Every array in storage order under `prefix` (checkpoints, simulation_state.hpp); load
  /// replaces the whole store and throws StateError for missing or inconsistent entries.
  void save_state(const std::string& prefix, StateArchive& archive) const;
  void load_state(const std::string& prefix, const StateArchive& archive);

private:
  std::vector<std::uint32_t> index_of_id_; ///< stable id -> storage index
  void refresh_mass(std::size_t i, double inertial_scale);
  std::vector<double> inertial_scale_;
  std::uint64_t radius_version_ = 0;
};

} // namespace stratum::dem
