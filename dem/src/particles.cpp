#include "stratum/dem/particles.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace stratum::dem {

std::uint32_t ParticleStore::add(double px, double py, double r, double rho) {
  const std::string tag = "particle " + std::to_string(size());
  require_finite(tag + ".x [m]", px);
  require_finite(tag + ".y [m]", py);
  require_positive(tag + ".radius [m]", r);
  require_positive(tag + ".density [kg/m^3]", rho);
  const auto new_id = static_cast<std::uint32_t>(index_of_id_.size());
  x.push_back(px), y.push_back(py);
  vx.push_back(0.0), vy.push_back(0.0), theta.push_back(0.0), omega.push_back(0.0);
  radius.push_back(r), density.push_back(rho);
  mass.push_back(0.0), inertia.push_back(0.0), inv_mass.push_back(0.0), inv_inertia.push_back(0.0);
  inertial_mass.push_back(0.0), inertial_inertia.push_back(0.0);
  fx.push_back(0.0), fy.push_back(0.0), moment.push_back(0.0);
  fx_applied.push_back(0.0), fy_applied.push_back(0.0), moment_applied.push_back(0.0);
  fixed.push_back(0);
  id.push_back(new_id);
  inertial_scale_.push_back(1.0);
  index_of_id_.push_back(static_cast<std::uint32_t>(x.size() - 1));
  refresh_mass(x.size() - 1, 1.0);
  ++radius_version_;
  return new_id;
}

namespace {
// require_positive for particle i's value, with the message built only when it fails: set_radius
// runs for every particle on every step of the genesis' expansion, and building the name string
// each time was a measurable part of the genesis (session 12).
void require_positive_of(std::uint32_t id, const char* what, double v) {
  if (!(std::isfinite(v) && v > 0.0))
    require_positive("particle " + std::to_string(id) + what, v);
}
} // namespace

void ParticleStore::refresh_mass(std::size_t i, double scale) {
  // Unit-thickness disk (spec §1.1): m = rho pi R^2, I = m R^2 / 2.
  mass[i] = density[i] * std::numbers::pi * radius[i] * radius[i];
  inertia[i] = 0.5 * mass[i] * radius[i] * radius[i];
  require_positive_of(id[i], ".mass [kg/m]", mass[i]);
  inertial_scale_[i] = scale;
  inertial_mass[i] = mass[i] * scale;
  inertial_inertia[i] = inertia[i] * scale;
  inv_mass[i] = 1.0 / inertial_mass[i];
  inv_inertia[i] = 1.0 / inertial_inertia[i];
}

void ParticleStore::set_radius(std::size_t i, double r) {
  require_positive_of(id[i], ".radius [m]", r);
  radius[i] = r;
  ++radius_version_;
  refresh_mass(i, inertial_scale_[i]);
}

void ParticleStore::set_density(std::size_t i, double rho) {
  require_positive_of(id[i], ".density [kg/m^3]", rho);
  density[i] = rho;
  refresh_mass(i, inertial_scale_[i]);
}

void ParticleStore::set_inertial_scale(std::size_t i, double factor) {
  if (!(factor >= 1.0) || !std::isfinite(factor))
    throw InvalidParameter("particle " + std::to_string(id[i]) + ".inertial_scale", factor,
                           "must be finite and >= 1");
  refresh_mass(i, factor);
}

namespace {
template <class T> void permute(std::vector<T>& v, const std::vector<std::uint32_t>& new_to_old) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < new_to_old.size(); ++k)
    out[k] = v[new_to_old[k]];
  v.swap(out);
}
} // namespace

void ParticleStore::apply_permutation(const std::vector<std::uint32_t>& new_to_old) {
  if (new_to_old.size() != size())
    throw std::invalid_argument("ParticleStore::apply_permutation: size mismatch");
  for (auto* v :
       {&x,       &y,    &vx,      &vy,         &theta,       &omega,          &radius,
        &density, &mass, &inertia, &inv_mass,   &inv_inertia, &inertial_mass,  &inertial_inertia,
        &fx,      &fy,   &moment,  &fx_applied, &fy_applied,  &moment_applied, &inertial_scale_})
    permute(*v, new_to_old);
  permute(fixed, new_to_old);
  permute(id, new_to_old);
  for (std::size_t k = 0; k < id.size(); ++k)
    index_of_id_[id[k]] = static_cast<std::uint32_t>(k);
}

} // namespace stratum::dem
