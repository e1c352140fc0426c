// Checkpoint state of the DEM (simulation_state.hpp): the archive, and save/load of every part of
// a simulation. Every load checks each entry's presence, type and length before it changes
// anything it cannot restore, and names the entry in its StateError.
#include "stratum/dem/simulation_state.hpp"

#include "stratum/dem/crack_log.hpp"
#include "stratum/dem/models/flat_joint.hpp"
#include "stratum/dem/models/linear.hpp"
#include "stratum/dem/models/smooth_joint.hpp"
#include "stratum/dem/particles.hpp"
#include "stratum/dem/simulation.hpp"
#include "stratum/dem/walls.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace stratum::dem {

// ---- StateArchive ----

void StateArchive::check_new_(const std::string& name) const {
  if (has(name))
    throw StateError("state archive: entry '" + name + "' written twice");
}

void StateArchive::put(const std::string& name, std::vector<double> values) {
  check_new_(name);
  reals_[name] = std::move(values);
}
void StateArchive::put(const std::string& name, std::vector<std::int64_t> values) {
  check_new_(name);
  integers_[name] = std::move(values);
}
void StateArchive::put(const std::string& name, std::vector<std::uint8_t> values) {
  check_new_(name);
  bytes_[name] = std::move(values);
}
void StateArchive::put_text(const std::string& name, std::string text) {
  check_new_(name);
  texts_[name] = std::move(text);
}

bool StateArchive::has(const std::string& name) const {
  return reals_.count(name) || integers_.count(name) || bytes_.count(name) || texts_.count(name);
}

namespace {
template <class Map>
const typename Map::mapped_type& find_entry(const Map& map, const std::string& name,
                                            std::size_t expected, const char* type,
                                            const StateArchive& a) {
  auto it = map.find(name);
  if (it == map.end())
    throw StateError("state archive: entry '" + name + "' (" + type + ") is " +
                     (a.has(name) ? "of another type" : "missing"));
  if (expected != StateArchive::any_size && it->second.size() != expected)
    throw StateError("state archive: entry '" + name + "' has " +
                     std::to_string(it->second.size()) + " values, expected " +
                     std::to_string(expected));
  return it->second;
}
} // namespace

const std::vector<double>& StateArchive::reals(const std::string& name,
                                               std::size_t expected) const {
  return find_entry(reals_, name, expected, "float64", *this);
}
const std::vector<std::int64_t>& StateArchive::integers(const std::string& name,
                                                        std::size_t expected) const {
  return find_entry(integers_, name, expected, "int64", *this);
}
const std::vector<std::uint8_t>& StateArchive::bytes(const std::string& name,
                                                     std::size_t expected) const {
  return find_entry(bytes_, name, expected, "uint8", *this);
}
const std::string& StateArchive::text(const std::string& name) const {
  auto it = texts_.find(name);
  if (it == texts_.end())
    throw StateError("state archive: text entry '" + name + "' is missing");
  return it->second;
}

namespace {

// Typed copies between the model's arrays and the archive's three element types.
std::vector<std::int64_t> to_i64(const std::vector<std::uint32_t>& v) {
  return {v.begin(), v.end()};
}
template <class E> std::vector<std::uint8_t> enum_bytes(const std::vector<E>& v) {
  std::vector<std::uint8_t> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(), [](E e) { return static_cast<std::uint8_t>(e); });
  return out;
}
// An index array whose entries must lie in [0, bound).
std::vector<std::uint32_t> indices(const StateArchive& a, const std::string& name, std::size_t n,
                                   std::size_t bound) {
  const auto& v = a.integers(name, n);
  std::vector<std::uint32_t> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= bound)
      throw StateError("state archive: entry '" + name + "'[" + std::to_string(k) + "] = " +
                       std::to_string(v[k]) + " is outside [0, " + std::to_string(bound) + ")");
    out[k] = static_cast<std::uint32_t>(v[k]);
  }
  return out;
}
template <class E>
std::vector<E> enums(const StateArchive& a, const std::string& name, std::size_t n,
                     std::uint8_t max_value) {
  const auto& v = a.bytes(name, n);
  std::vector<E> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k] > max_value)
      throw StateError("state archive: entry '" + name + "'[" + std::to_string(k) +
                       "] = " + std::to_string(v[k]) + " is not a valid state (0.." +
                       std::to_string(max_value) + ")");
    out[k] = static_cast<E>(v[k]);
  }
  return out;
}

std::size_t count_of(const StateArchive& a, const std::string& name) {
  const std::int64_t n = a.integer(name);
  if (n < 0)
    throw StateError("state archive: entry '" + name + "' = " + std::to_string(n) + " is negative");
  return static_cast<std::size_t>(n);
}

void save_pairs(const ContactPairs& p, const std::string& prefix, StateArchive& a) {
  a.put_integer(prefix + "n_contacts", static_cast<std::int64_t>(p.size()));
  a.put(prefix + "id1", to_i64(p.id1));
  a.put(prefix + "id2", to_i64(p.id2));
  a.put(prefix + "i1", to_i64(p.i1));
  a.put(prefix + "i2", to_i64(p.i2));
  a.put(prefix + "erase_flag", p.erase_flag);
  a.put(prefix + "any_erase", std::vector<std::uint8_t>{std::uint8_t(p.any_erase)});
}

ContactPairs load_pairs(const std::string& prefix, const StateArchive& a, std::size_t n_particles) {
  ContactPairs p;
  const std::size_t n = count_of(a, prefix + "n_contacts");
  p.id1 = indices(a, prefix + "id1", n, n_particles);
  p.id2 = indices(a, prefix + "id2", n, n_particles);
  p.i1 = indices(a, prefix + "i1", n, n_particles);
  p.i2 = indices(a, prefix + "i2", n, n_particles);
  p.erase_flag = a.bytes(prefix + "erase_flag", n);
  p.any_erase = a.bytes(prefix + "any_erase", 1)[0] != 0;
  for (std::size_t c = 0; c < n; ++c)
    if (!(p.id1[c] < p.id2[c]))
      throw StateError("state archive: contact " + std::to_string(c) + " of '" + prefix +
                       "' has id1 = " + std::to_string(p.id1[c]) +
                       " >= id2 = " + std::to_string(p.id2[c]));
  return p;
}

} // namespace

// ---- particles ----

void ParticleStore::save_state(const std::string& prefix, StateArchive& a) const {
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"x", &x},
      {"y", &y},
      {"vx", &vx},
      {"vy", &vy},
      {"theta", &theta},
      {"omega", &omega},
      {"radius", &radius},
      {"density", &density},
      {"mass", &mass},
      {"inertia", &inertia},
      {"inv_mass", &inv_mass},
      {"inv_inertia", &inv_inertia},
      {"inertial_mass", &inertial_mass},
      {"inertial_inertia", &inertial_inertia},
      {"fx", &fx},
      {"fy", &fy},
      {"moment", &moment},
      {"fx_applied", &fx_applied},
      {"fy_applied", &fy_applied},
      {"moment_applied", &moment_applied},
      {"inertial_scale", &inertial_scale_}};
  for (const auto& [name, v] : arrays)
    a.put(prefix + name, *v);
  a.put(prefix + "fixed", fixed);
  a.put(prefix + "id", to_i64(id));
  a.put_integer(prefix + "radius_version", static_cast<std::int64_t>(radius_version_));
}

void ParticleStore::load_state(const std::string& prefix, const StateArchive& a) {
  const std::size_t n = a.reals(prefix + "x").size();
  ParticleStore s;
  const std::pair<const char*, std::vector<double>*> arrays[] = {
      {"x", &s.x},
      {"y", &s.y},
      {"vx", &s.vx},
      {"vy", &s.vy},
      {"theta", &s.theta},
      {"omega", &s.omega},
      {"radius", &s.radius},
      {"density", &s.density},
      {"mass", &s.mass},
      {"inertia", &s.inertia},
      {"inv_mass", &s.inv_mass},
      {"inv_inertia", &s.inv_inertia},
      {"inertial_mass", &s.inertial_mass},
      {"inertial_inertia", &s.inertial_inertia},
      {"fx", &s.fx},
      {"fy", &s.fy},
      {"moment", &s.moment},
      {"fx_applied", &s.fx_applied},
      {"fy_applied", &s.fy_applied},
      {"moment_applied", &s.moment_applied},
      {"inertial_scale", &s.inertial_scale_}};
  for (const auto& [name, v] : arrays)
    *v = a.reals(prefix + name, n);
  s.fixed = a.bytes(prefix + "fixed", n);
  s.id = indices(a, prefix + "id", n, n);
  // Stable ids are a permutation of 0..n-1 (storage order may be re-sorted).
  s.index_of_id_.assign(n, static_cast<std::uint32_t>(n));
  for (std::size_t k = 0; k < n; ++k) {
    if (s.index_of_id_[s.id[k]] != n)
      throw StateError("state archive: entry '" + prefix + "id' holds stable id " +
                       std::to_string(s.id[k]) + " twice");
    s.index_of_id_[s.id[k]] = static_cast<std::uint32_t>(k);
  }
  s.radius_version_ = static_cast<std::uint64_t>(a.integer(prefix + "radius_version"));
  *this = std::move(s);
}

// ---- walls ----

void save_walls(const WallSet& walls, const std::string& prefix, StateArchive& a) {
  const std::size_t n = walls.size();
  std::vector<std::uint8_t> kind(n), end_velocities(n);
  std::vector<std::int64_t> n_contacts(n);
  std::string names;
  constexpr std::size_t n_reals = 20;
  std::vector<std::vector<double>> r(n_reals, std::vector<double>(n));
  for (std::size_t w = 0; w < n; ++w) {
    const Wall& x = walls[w];
    kind[w] = static_cast<std::uint8_t>(x.kind);
    end_velocities[w] = x.end_velocities ? 1 : 0;
    n_contacts[w] = static_cast<std::int64_t>(x.n_contacts);
    names += x.name + "\n";
    const double v[n_reals] = {x.ax,
                               x.ay,
                               x.bx,
                               x.by,
                               x.radius,
                               x.vx,
                               x.vy,
                               x.radial_velocity,
                               x.contact.effective_modulus,
                               x.contact.stiffness_ratio,
                               x.contact.friction,
                               x.vax,
                               x.vay,
                               x.vbx,
                               x.vby,
                               x.force_x,
                               x.force_y,
                               x.radial_force,
                               x.work,
                               x.displacement_x};
    for (std::size_t k = 0; k < n_reals; ++k)
      r[k][w] = v[k];
  }
  std::vector<double> displacement_y(n);
  for (std::size_t w = 0; w < n; ++w)
    displacement_y[w] = walls[w].displacement_y;
  a.put_integer(prefix + "n_walls", static_cast<std::int64_t>(n));
  a.put(prefix + "kind", kind);
  a.put(prefix + "end_velocities", end_velocities);
  a.put(prefix + "n_contacts", n_contacts);
  a.put_text(prefix + "names", names);
  a.put(prefix + "values", [&] {
    std::vector<double> flat;
    flat.reserve(n_reals * n);
    for (const auto& col : r)
      flat.insert(flat.end(), col.begin(), col.end());
    return flat;
  }());
  a.put(prefix + "displacement_y", displacement_y);
}

void load_walls(WallSet& walls, const std::string& prefix, const StateArchive& a) {
  const std::size_t n = count_of(a, prefix + "n_walls");
  constexpr std::size_t n_reals = 20;
  const auto kind = enums<WallKind>(a, prefix + "kind", n, 1);
  const auto& end_velocities = a.bytes(prefix + "end_velocities", n);
  const auto& n_contacts = a.integers(prefix + "n_contacts", n);
  const auto& flat = a.reals(prefix + "values", n_reals * n);
  const auto& displacement_y = a.reals(prefix + "displacement_y", n);
  std::vector<std::string> names;
  {
    const std::string& t = a.text(prefix + "names");
    std::size_t start = 0;
    for (std::size_t end; (end = t.find('\n', start)) != std::string::npos; start = end + 1)
      names.push_back(t.substr(start, end - start));
    if (names.size() != n)
      throw StateError("state archive: '" + prefix + "names' lists " +
                       std::to_string(names.size()) + " walls, expected " + std::to_string(n));
  }
  WallSet out;
  for (std::size_t w = 0; w < n; ++w) {
    auto v = [&](std::size_t k) { return flat[k * n + w]; };
    const LinearModel contact{v(8), v(9), v(10)};
    const std::size_t idx = kind[w] == WallKind::vessel
                                ? out.add_vessel(names[w], v(0), v(1), v(4), contact)
                                : out.add_segment(names[w], v(0), v(1), v(2), v(3), contact);
    Wall& x = out[idx];
    x.bx = v(2), x.by = v(3), x.radius = v(4);
    x.vx = v(5), x.vy = v(6), x.radial_velocity = v(7);
    x.end_velocities = end_velocities[w] != 0;
    x.vax = v(11), x.vay = v(12), x.vbx = v(13), x.vby = v(14);
    x.force_x = v(15), x.force_y = v(16), x.radial_force = v(17), x.work = v(18);
    x.displacement_x = v(19), x.displacement_y = displacement_y[w];
    x.n_contacts = static_cast<std::size_t>(std::max<std::int64_t>(0, n_contacts[w]));
  }
  walls = std::move(out);
}

// ---- crack log ----

void save_crack_log(const CrackLog& log, const std::string& prefix, StateArchive& a) {
  const auto& ev = log.events();
  const std::size_t n = ev.size();
  std::vector<std::int64_t> contact(n), element(n), step(n);
  std::vector<std::uint8_t> mode(n);
  std::vector<double> x(n), y(n), nx(n), ny(n), time(n);
  for (std::size_t k = 0; k < n; ++k) {
    // The pair key uses 63 bits at most (stable ids < 2^31), so the int64 cast is exact.
    contact[k] = static_cast<std::int64_t>(ev[k].contact_id);
    element[k] = ev[k].element;
    step[k] = ev[k].step;
    mode[k] = static_cast<std::uint8_t>(ev[k].mode);
    x[k] = ev[k].x, y[k] = ev[k].y, nx[k] = ev[k].nx, ny[k] = ev[k].ny, time[k] = ev[k].time;
  }
  a.put_integer(prefix + "n_events", static_cast<std::int64_t>(n));
  a.put(prefix + "contact_id", contact);
  a.put(prefix + "element", element);
  a.put(prefix + "step", step);
  a.put(prefix + "mode", mode);
  a.put(prefix + "x", x);
  a.put(prefix + "y", y);
  a.put(prefix + "nx", nx);
  a.put(prefix + "ny", ny);
  a.put(prefix + "time", time);
}

void load_crack_log(CrackLog& log, const std::string& prefix, const StateArchive& a) {
  const std::size_t n = count_of(a, prefix + "n_events");
  const auto& contact = a.integers(prefix + "contact_id", n);
  const auto& element = a.integers(prefix + "element", n);
  const auto& step = a.integers(prefix + "step", n);
  const auto mode =
      enums<CrackMode>(a, prefix + "mode", n, static_cast<std::uint8_t>(n_crack_modes - 1));
  const auto& x = a.reals(prefix + "x", n);
  const auto& y = a.reals(prefix + "y", n);
  const auto& nx = a.reals(prefix + "nx", n);
  const auto& ny = a.reals(prefix + "ny", n);
  const auto& time = a.reals(prefix + "time", n);
  CrackLog out;
  for (std::size_t k = 0; k < n; ++k) {
    CrackEvent e;
    e.contact_id = static_cast<std::uint64_t>(contact[k]);
    e.element = static_cast<int>(element[k]);
    e.mode = mode[k];
    e.x = x[k], e.y = y[k], e.nx = nx[k], e.ny = ny[k];
    e.step = step[k];
    e.time = time[k];
    out.record(e);
  }
  log = std::move(out);
}

// ---- batches and models ----

void LinearBatch::save_state(const std::string& prefix, StateArchive& a) const {
  save_pairs(pairs, prefix, a);
  a.put(prefix + "shear_force", shear_force);
}

void LinearBatch::load_state(const std::string& prefix, const StateArchive& a,
                             std::size_t n_particles) {
  ContactPairs p = load_pairs(prefix, a, n_particles);
  shear_force = a.reals(prefix + "shear_force", p.size());
  pairs = std::move(p);
}

void FlatJointModel::save_state(const std::string& prefix, StateArchive& a) const {
  a.put_integer(prefix + "n_elements", nr_);
  a.put(prefix + "interface_radius", rbar_);
  a.put(prefix + "normal_stiffness", kn_);
  a.put(prefix + "tensile_strength", sigma_c_);
  a.put(prefix + "cohesion", coh_);
  a.put(prefix + "reference_gap", g_ref_);
  a.put(prefix + "bend_rotation", theta_b_);
  a.put(prefix + "type", enum_bytes(type_));
  a.put(prefix + "element_state", enum_bytes(state_));
  a.put(prefix + "element_shear_force", fs_);
}

void FlatJointModel::load_state(const std::string& prefix, const StateArchive& a, std::size_t n) {
  if (a.integer(prefix + "n_elements") != nr_)
    throw StateError("state archive: '" + prefix +
                     "n_elements' = " + std::to_string(a.integer(prefix + "n_elements")) +
                     " but this simulation's flat joints have " + std::to_string(nr_) +
                     " elements");
  const std::size_t ne = n * static_cast<std::size_t>(nr_);
  auto type = enums<FlatJointType>(a, prefix + "type", n, 2);
  auto state = enums<FlatJointElementState>(a, prefix + "element_state", ne, 3);
  rbar_ = a.reals(prefix + "interface_radius", n);
  kn_ = a.reals(prefix + "normal_stiffness", n);
  sigma_c_ = a.reals(prefix + "tensile_strength", n);
  coh_ = a.reals(prefix + "cohesion", n);
  g_ref_ = a.reals(prefix + "reference_gap", n);
  theta_b_ = a.reals(prefix + "bend_rotation", n);
  fs_ = a.reals(prefix + "element_shear_force", ne);
  type_ = std::move(type);
  state_ = std::move(state);
}

void FlatJointBatch::save_state(const std::string& prefix, StateArchive& a) const {
  save_pairs(pairs, prefix, a);
  model.save_state(prefix + "model/", a);
}

void FlatJointBatch::load_state(const std::string& prefix, const StateArchive& a,
                                std::size_t n_particles) {
  ContactPairs p = load_pairs(prefix, a, n_particles);
  model.load_state(prefix + "model/", a, p.size());
  pairs = std::move(p);
}

void SmoothJointModel::save_state(const std::string& prefix, StateArchive& a) const {
  a.put(prefix + "joint_normal_x", njx_);
  a.put(prefix + "joint_normal_y", njy_);
  a.put(prefix + "area", area_);
  a.put(prefix + "closure", dn_);
  a.put(prefix + "shear_force", fs_);
  a.put(prefix + "state", enum_bytes(state_));
}

void SmoothJointModel::load_state(const std::string& prefix, const StateArchive& a, std::size_t n) {
  auto state = enums<SmoothJointState>(a, prefix + "state", n, 3);
  njx_ = a.reals(prefix + "joint_normal_x", n);
  njy_ = a.reals(prefix + "joint_normal_y", n);
  area_ = a.reals(prefix + "area", n);
  dn_ = a.reals(prefix + "closure", n);
  fs_ = a.reals(prefix + "shear_force", n);
  state_ = std::move(state);
}

void SmoothJointBatch::save_state(const std::string& prefix, StateArchive& a) const {
  save_pairs(pairs, prefix, a);
  model.save_state(prefix + "model/", a);
}

void SmoothJointBatch::load_state(const std::string& prefix, const StateArchive& a,
                                  std::size_t n_particles) {
  ContactPairs p = load_pairs(prefix, a, n_particles);
  model.load_state(prefix + "model/", a, p.size());
  pairs = std::move(p);
}

// ---- simulation core ----

namespace {
std::vector<std::uint8_t> flags(std::initializer_list<bool> f) {
  std::vector<std::uint8_t> out;
  for (bool b : f)
    out.push_back(b ? 1 : 0);
  return out;
}
} // namespace

void SimulationCore::save_core_state_(StateArchive& a) const {
  // A deferred mix is not state a restart could replay: its owner applies it first.
  if (velocity_mix_.pending)
    throw std::logic_error("save_state: a deferred velocity mix is pending (apply_velocity_mix)");
  particles_.save_state("particles/", a);
  save_walls(walls_, "walls/", a);
  const std::string c = "core/";
  a.put_integer(c + "step", static_cast<std::int64_t>(step_));
  a.put_scalar(c + "time", time_);
  a.put_scalar(c + "timestep", dt_);
  a.put_integer(c + "last_timestep_update", static_cast<std::int64_t>(last_timestep_update_));
  a.put_scalar(c + "fallback_modulus", fallback_modulus_);
  a.put(c + "timestep_settings",
        std::vector<double>(timestep_settings_.begin(), timestep_settings_.end()));
  a.put(c + "energy", std::vector<double>{energy_.kinetic, energy_.strain, energy_.friction,
                                          energy_.damping, energy_.boundary});
  a.put(c + "step_energy", std::vector<double>{energy_.strain, step_friction_});
  // flags: started, force_rebuild, timestep_due, layout_dirty, timestep_settings_valid
  a.put(c + "flags",
        flags({started_, force_rebuild_, timestep_due_, layout_dirty_, timestep_settings_valid_}));
  // neighbour search
  a.put(c + "x_ref", x_ref_);
  a.put(c + "y_ref", y_ref_);
  a.put(c + "r_ref", r_ref_);
  a.put(c + "wall_ref", wall_ref_);
  a.put_scalar(c + "skin", skin_);
  a.put_scalar(c + "max_displacement_squared", max_disp2_);
  a.put_scalar(c + "cell_size", cell_size_);
  a.put_integer(c + "radius_version_ref", static_cast<std::int64_t>(radius_version_ref_));
  a.put_integer(c + "n_rebuilds", static_cast<std::int64_t>(n_rebuilds_));
  a.put_integer(c + "contact_sort_due", contact_sort_due_ ? 1 : 0);
  // wall contacts
  const std::string w = "wall_contacts/";
  a.put_integer(w + "n_contacts", static_cast<std::int64_t>(wall_.i.size()));
  a.put(w + "wall", to_i64(wall_.wall));
  a.put(w + "i", to_i64(wall_.i));
  a.put(w + "id", to_i64(wall_.id));
  a.put(w + "shear_force", wall_.shear_force);
  a.put(w + "px", wall_.px);
  a.put(w + "py", wall_.py);
  a.put(w + "stiffness", wall_.stiffness);
  // the last step's per-contact forces and their layout
  std::vector<std::int64_t> offsets(offsets_.begin(), offsets_.end());
  a.put(c + "offsets", offsets);
  a.put_integer(c + "n_pair_contacts", static_cast<std::int64_t>(n_pair_contacts_));
  a.put_integer(c + "n_total_contacts", static_cast<std::int64_t>(n_total_contacts_));
  a.put(c + "contact_forces", cf_);
}

void SimulationCore::load_core_state_(const StateArchive& a) {
  ParticleStore particles;
  particles.load_state("particles/", a);
  const std::size_t n = particles.size();
  WallSet walls;
  load_walls(walls, "walls/", a);
  const std::string c = "core/";
  const auto& f = a.bytes(c + "flags", 5);
  const auto& ts = a.reals(c + "timestep_settings", 3);
  const auto& e = a.reals(c + "energy", 5);
  const auto& se = a.reals(c + "step_energy", 2);
  const std::string w = "wall_contacts/";
  WallContacts wc;
  const std::size_t nw = count_of(a, w + "n_contacts");
  wc.wall = indices(a, w + "wall", nw, walls.size());
  wc.i = indices(a, w + "i", nw, n);
  wc.id = indices(a, w + "id", nw, n);
  wc.shear_force = a.reals(w + "shear_force", nw);
  wc.px = a.reals(w + "px", nw);
  wc.py = a.reals(w + "py", nw);
  wc.stiffness = a.reals(w + "stiffness", nw);
  for (std::size_t k = 0; k < nw; ++k)
    if (particles.id[wc.i[k]] != wc.id[k])
      throw StateError("state archive: wall contact " + std::to_string(k) +
                       " names particle slot " + std::to_string(wc.i[k]) + " with stable id " +
                       std::to_string(wc.id[k]) + ", but that slot holds id " +
                       std::to_string(particles.id[wc.i[k]]));
  std::vector<double> x_ref = a.reals(c + "x_ref"), y_ref = a.reals(c + "y_ref", x_ref.size()),
                      r_ref = a.reals(c + "r_ref", x_ref.size());
  std::vector<double> wall_ref = a.reals(c + "wall_ref");

  // Everything is read and checked: replace the state.
  particles_ = std::move(particles);
  walls_ = std::move(walls);
  wall_ = std::move(wc);
  step_ = static_cast<std::uint64_t>(a.integer(c + "step"));
  time_ = a.scalar(c + "time");
  dt_ = a.scalar(c + "timestep");
  last_timestep_update_ = static_cast<std::uint64_t>(a.integer(c + "last_timestep_update"));
  fallback_modulus_ = a.scalar(c + "fallback_modulus");
  energy_ = EnergyBudget{e[0], e[1], e[2], e[3], e[4]};
  step_friction_ = se[1]; // se[0] repeats energy/strain (kept for the archive layout)
  started_ = f[0] != 0, force_rebuild_ = f[1] != 0, timestep_due_ = f[2] != 0;
  timestep_settings_valid_ = f[4] != 0;
  std::copy(ts.begin(), ts.end(), timestep_settings_.begin());
  x_ref_ = std::move(x_ref), y_ref_ = std::move(y_ref), r_ref_ = std::move(r_ref);
  grow_version_ = std::numeric_limits<std::uint64_t>::max(); // measured against the new r_ref_
  wall_ref_ = std::move(wall_ref);
  skin_ = a.scalar(c + "skin");
  max_disp2_ = a.scalar(c + "max_displacement_squared");
  cell_size_ = a.scalar(c + "cell_size");
  radius_version_ref_ = static_cast<std::uint64_t>(a.integer(c + "radius_version_ref"));
  n_rebuilds_ = static_cast<std::size_t>(a.integer(c + "n_rebuilds"));
  // Absent in archives written before the persistent batches were sorted (session 12).
  contact_sort_due_ = a.has(c + "contact_sort_due") && a.integer(c + "contact_sort_due") != 0;
}

void SimulationCore::finish_load_state_(const std::vector<ContactPairs*>& views,
                                        const StateArchive& a) {
  const std::string c = "core/";
  const bool dirty = a.bytes(c + "flags", 5)[3] != 0;
  const auto& offsets = a.integers(c + "offsets");
  const auto n_pair = static_cast<std::size_t>(a.integer(c + "n_pair_contacts"));
  const auto n_total = static_cast<std::size_t>(a.integer(c + "n_total_contacts"));
  const auto& cf = a.reals(c + "contact_forces", 4 * n_total);
  if (!dirty) {
    // The saved layout matches the batches: lay it out again (gather lists), which must give the
    // saved offsets, then restore the last step's forces.
    layout_(views);
    const bool same = offsets.size() == offsets_.size() &&
                      std::equal(offsets.begin(), offsets.end(), offsets_.begin(),
                                 [](std::int64_t x, std::size_t y) {
                                   return x >= 0 && static_cast<std::size_t>(x) == y;
                                 }) &&
                      n_total == n_total_contacts_;
    if (!same)
      throw StateError("state archive: the saved contact layout ('core/offsets', " +
                       std::to_string(n_total) + " contacts) does not match the batches (" +
                       std::to_string(n_total_contacts_) + " contacts)");
  } else {
    // Contacts changed after the last force update (erasures): as in the straight run, the forces
    // keep the old layout until the next step lays the contacts out again.
    views_ = views;
    offsets_.clear();
    for (std::int64_t o : offsets)
      offsets_.push_back(static_cast<std::size_t>(std::max<std::int64_t>(0, o)));
    n_pair_contacts_ = n_pair;
    n_total_contacts_ = n_total;
    gather_start_.clear();
    gather_entry_.clear();
    layout_dirty_ = true;
  }
  cf_ = cf;
}

} // namespace stratum::dem
