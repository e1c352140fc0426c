// ctest-labels: model
// Bonds installed on a loaded assembly (the tunnel's stress.bond_forces, issue 6 scenario item 3):
// dem::inherit_contact_forces gives the flat and smooth joints the force of the linear contact each
// replaces, so every particle's resultant force and moment are those before the bonding; without
// the smooth joints (the tunnel's "transfer") the released loads plus the bonds' forces are.
#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/box_packing.hpp"
#include "stratum/dem/crack_log.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace stratum::dem;

namespace {

struct Resultants {
  std::vector<double> fx, fy, m; // by stable id
};

// One step with every particle held at rest: the forces of the current positions and histories.
Resultants resultants_at_rest(RockSimulation& sim) {
  auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.fixed[i] = 1;
    p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
  }
  sim.step();
  Resultants r;
  r.fx.resize(p.size()), r.fy.resize(p.size()), r.m.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    r.fx[p.id[i]] = p.fx[i], r.fy[p.id[i]] = p.fy[i], r.m[p.id[i]] = p.moment[i];
  return r;
}

// A 300-disk box packing at 10 MPa, moved a little with random velocities so that the linear
// contacts carry shear, then held at rest. The linear contacts are softer than the flat joints
// (30 against 46 GPa), so the flat joints' normal force goes through the reference gap.
std::unique_ptr<RockSimulation> loaded_assembly() {
  LinearSimulation ps;
  ps.linear_model().effective_modulus = 30e9;
  BoxPackingOptions o;
  o.n_particles = 300;
  o.radius_min = 0.01, o.radius_max = 0.0166;
  o.pressure = 10e6;
  const BoxPacking bp = make_box_packing(ps, o);
  (void)bp;
  auto sim = std::make_unique<RockSimulation>();
  sim->linear_model().effective_modulus = 30e9;
  FlatJointParameters fj;
  fj.effective_modulus = 46e9;
  sim->batch<FlatJointBatch>().model = FlatJointModel(fj);
  SmoothJointParameters sj;
  sj.normal_stiffness = sj.shear_stiffness = 6e12; // [P] Table 5 phyllite
  sim->batch<SmoothJointBatch>().model = SmoothJointModel(sj);
  const auto& q = ps.particles();
  for (std::uint32_t id = 0; id < q.size(); ++id) {
    const std::uint32_t i = q.index_of(id);
    sim->particles().add(q.x[i], q.y[i], q.radius[i], 2800.0);
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  auto& p = sim->particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    p.vx[i] = u(rng), p.vy[i] = u(rng), p.omega[i] = 50.0 * u(rng);
  sim->run(5);
  return sim;
}

void install_bonds(RockSimulation& sim) {
  FlatJointInstallation inst;
  InstallationCounts ic = install_flat_joints(sim, inst);
  JointSet js;
  js.angle = 0.5; // rad from the y axis: oblique to the branch vectors
  js.spacing = 0.08;
  install_smooth_joints(sim, {js}, inst.gap_ratio, ic);
  REQUIRE(ic.n_smooth_joints > 20);
}

double scale(const Resultants& r) {
  double s = 0.0;
  for (double v : r.fx)
    s = std::max(s, std::abs(v));
  return s;
}

} // namespace

TEST_CASE("inherit_contact_forces: flat and smooth joints start in the equilibrium they replace") {
  auto sim = loaded_assembly();
  const LinearContactForces before_contacts = record_linear_contact_forces(*sim);
  const Resultants before = resultants_at_rest(*sim);
  // The shear history is there (else the FJ shear take-over is not tested).
  double max_shear = 0.0;
  for (const auto& [key, f] : before_contacts.by_pair)
    max_shear = std::max(max_shear, std::abs(f.shear));
  REQUIRE(max_shear > 0.0);
  const double f_scale = scale(before);
  REQUIRE(f_scale > 0.0);
  // A boundary particle's resultant is of the order of one contact force; the inner ones are
  // near zero (the packing is relaxed), so compare against the largest resultant.
  install_bonds(*sim);
  const InheritedForceCounts h = inherit_contact_forces(*sim, before_contacts);
  CHECK(h.n_flat_joints > 100);
  CHECK(h.n_smooth_joints > 20);
  const Resultants after = resultants_at_rest(*sim);
  double err = 0.0;
  for (std::size_t k = 0; k < before.fx.size(); ++k)
    err = std::max({err, std::abs(after.fx[k] - before.fx[k]), std::abs(after.fy[k] - before.fy[k]),
                    std::abs(after.m[k] - before.m[k]) / 0.01});
  INFO("largest resultant " << f_scale << " N/m, largest change " << err);
  // Round-off of sums of ~1e5 N/m contact forces; the same packing with stress-free joints
  // ("zero") changes resultants by the order of a contact force.
  CHECK(err < 1e-6 * f_scale);
}

TEST_CASE("inherit_contact_forces without the smooth joints: released loads close the balance") {
  auto sim = loaded_assembly();
  const LinearContactForces before_contacts = record_linear_contact_forces(*sim);
  const Resultants before = resultants_at_rest(*sim);
  install_bonds(*sim);
  const InheritedForceCounts h = inherit_contact_forces(*sim, before_contacts, false);
  CHECK(h.n_smooth_joints == 0);
  const Resultants after = resultants_at_rest(*sim);
  double err = 0.0, released = 0.0;
  for (std::size_t k = 0; k < before.fx.size(); ++k) {
    err = std::max({err, std::abs(after.fx[k] + h.released_fx[k] - before.fx[k]),
                    std::abs(after.fy[k] + h.released_fy[k] - before.fy[k]),
                    std::abs(after.m[k] + h.released_moment[k] - before.m[k]) / 0.01});
    released = std::max(released, std::hypot(h.released_fx[k], h.released_fy[k]));
  }
  const double f_scale = scale(before);
  INFO("largest released load " << released << " N/m, largest imbalance " << err);
  CHECK(released > 0.1 * f_scale); // the stress-free joints really drop their contacts' forces
  CHECK(err < 1e-6 * f_scale);
}

// stress.layer_contacts = "smooth_joint": the layer contacts of the unbonded packing become
// unbonded smooth joints, and the bonded joints that replace them take over their closure and
// shear force, so the bonding leaves every particle's resultant as it was.
TEST_CASE("unbonded layer joints: the bonded joints carry what the unbonded ones carried") {
  auto sim = loaded_assembly();
  JointSet js;
  js.angle = 0.5;
  js.spacing = 0.08;
  const std::size_t n = install_unbonded_smooth_joints(*sim, {js}, 0.3);
  REQUIRE(n > 20);
  const auto& sjb = sim->batch<SmoothJointBatch>();
  for (std::size_t c = 0; c < sjb.pairs.size(); ++c)
    CHECK(sjb.model.state(c) == SmoothJointState::unbonded);
  sim->run(20); // the joints' histories move on from the inherited state
  LinearContactForces before_contacts = record_linear_contact_forces(*sim);
  const SmoothJointHistory sj_before = record_unbonded_smooth_joints(*sim);
  CHECK(sj_before.by_pair.size() > 20);
  const Resultants before = resultants_at_rest(*sim);
  FlatJointInstallation inst;
  InstallationCounts ic = install_flat_joints(*sim, inst);
  install_smooth_joints(*sim, {js}, inst.gap_ratio, ic);
  CHECK(restore_smooth_joint_history(*sim, sj_before, before_contacts) == sj_before.by_pair.size());
  const InheritedForceCounts h = inherit_contact_forces(*sim, before_contacts);
  CHECK(h.n_smooth_joints == 0); // no layer contact is linear any more
  const Resultants after = resultants_at_rest(*sim);
  double err = 0.0;
  for (std::size_t k = 0; k < before.fx.size(); ++k)
    err = std::max({err, std::abs(after.fx[k] - before.fx[k]), std::abs(after.fy[k] - before.fy[k]),
                    std::abs(after.m[k] - before.m[k]) / 0.01});
  const double f_scale = scale(before);
  INFO("largest resultant " << f_scale << " N/m, largest change " << err);
  CHECK(err < 1e-6 * f_scale);
}

// dem::count_overstressed_smooth_joints predicts the joints that break at the first step when
// they inherit their contacts' forces (the same break tests), so the tunnel's installation
// diagnostic counts the in-situ state's overstress exactly. Weak joints, so that some break.
TEST_CASE("count_overstressed_smooth_joints: the joints that break when they inherit the force") {
  auto sim = loaded_assembly();
  SmoothJointParameters sj = sim->batch<SmoothJointBatch>().model.parameters();
  sj.tensile_strength = 1e6, sj.cohesion = 2e6, sj.friction_angle = 0.2;
  sim->batch<SmoothJointBatch>().model = SmoothJointModel(sj);
  const LinearContactForces before_contacts = record_linear_contact_forces(*sim);
  install_bonds(*sim);
  const OverstressedJoints o = count_overstressed_smooth_joints(*sim, before_contacts);
  CHECK(o.n_loaded > 20);
  REQUIRE(o.n_tension + o.n_shear > 0);
  CHECK(o.n_tension + o.n_shear < o.n_loaded);
  inherit_contact_forces(*sim, before_contacts);
  CrackLog log;
  sim->batch<SmoothJointBatch>().crack_log = &log;
  resultants_at_rest(*sim); // one step at rest: the inherited forces against the strengths
  std::size_t n_t = 0, n_s = 0;
  for (const auto& e : log.events()) {
    n_t += e.mode == CrackMode::smooth_joint_tension ? 1 : 0;
    n_s += e.mode == CrackMode::smooth_joint_shear ? 1 : 0;
  }
  INFO("predicted " << o.n_tension << " / " << o.n_shear << ", broke " << n_t << " / " << n_s);
  CHECK(n_t == o.n_tension);
  CHECK(n_s == o.n_shear);
}

// The tunnel's stress.bonding = "matrix_first" installs the flat joints first and leaves the pairs
// across the layers as they are (their linear contacts), to bond them as smooth joints later. The
// flat joints it installs must be those of the one-step installation (install_flat_joints, then
// install_smooth_joints replacing the FJs on the layer pairs): same pairs, types and strengths,
// and the same B/G/S counts, so the rock's matrix does not depend on the bonding order.
TEST_CASE("install_flat_joints leaving the joint pairs: the matrix of the one-step installation") {
  JointSet js;
  js.angle = 0.5;
  js.spacing = 0.08;
  FlatJointInstallation inst;
  inst.tensile_strength_sd = inst.cohesion_sd = 10e6; // strengths differ from pair to pair
  auto one_step = loaded_assembly();
  InstallationCounts c1 = install_flat_joints(*one_step, inst);
  install_smooth_joints(*one_step, {js}, inst.gap_ratio, c1);
  REQUIRE(c1.n_smooth_joints > 20);

  auto staged = loaded_assembly();
  const LinearContactForces lin_before = record_linear_contact_forces(*staged);
  const InstallationCounts c2 = install_flat_joints(*staged, inst, {js});
  CHECK(c2.n_flat_joints == c1.n_flat_joints);
  CHECK(c2.n_bonded == c1.n_bonded);
  CHECK(c2.n_gapped == c1.n_gapped);
  CHECK(c2.n_slit == c1.n_slit);
  CHECK(staged->batch<SmoothJointBatch>().pairs.size() == 0);

  const auto& f1 = one_step->batch<FlatJointBatch>();
  const auto& f2 = staged->batch<FlatJointBatch>();
  constexpr std::uint32_t fj_index = RockSimulation::batch_index<FlatJointBatch>();
  // Live FJ slots of a simulation (a replaced contact's slot is freed at the next step).
  auto is_live = [](const RockSimulation& sim, const FlatJointBatch& b, std::size_t k) {
    const PairSlot* s = sim.registry().find(b.pairs.key(k));
    return s != nullptr && s->batch == fj_index && s->slot == k;
  };
  std::size_t n_live1 = 0, n_live2 = 0, n_same = 0;
  for (std::size_t k = 0; k < f2.pairs.size(); ++k)
    n_live2 += is_live(*staged, f2, k) ? 1 : 0;
  for (std::size_t k = 0; k < f1.pairs.size(); ++k) {
    if (!is_live(*one_step, f1, k))
      continue;
    ++n_live1;
    const PairSlot* s = staged->registry().find(f1.pairs.key(k));
    REQUIRE(s != nullptr);
    REQUIRE(s->batch == fj_index);
    n_same += f2.model.type(s->slot) == f1.model.type(k) &&
                      f2.model.tensile_strength(s->slot) == f1.model.tensile_strength(k) &&
                      f2.model.cohesion(s->slot) == f1.model.cohesion(k)
                  ? 1
                  : 0;
  }
  CHECK(n_live1 == c1.n_flat_joints);
  CHECK(n_live2 == n_live1);
  CHECK(n_same == n_live1);
  // The layer pairs that touched keep their linear contacts (and forces) until the joints go in.
  const auto& sj1 = one_step->batch<SmoothJointBatch>();
  std::size_t n_linear = 0, n_touching_joint_pairs = 0;
  for (std::size_t k = 0; k < sj1.pairs.size(); ++k) {
    if (lin_before.by_pair.count(sj1.pairs.key(k)) == 0)
      continue;
    ++n_touching_joint_pairs;
    const PairSlot* s = staged->registry().find(sj1.pairs.key(k));
    n_linear += s != nullptr && s->batch == 0 ? 1 : 0;
  }
  CHECK(n_touching_joint_pairs > 10);
  CHECK(n_linear == n_touching_joint_pairs);
  // Bonding them now gives the one-step installation's counts.
  InstallationCounts c3 = c2;
  install_smooth_joints(*staged, {js}, inst.gap_ratio, c3);
  CHECK(c3.n_smooth_joints == c1.n_smooth_joints);
  CHECK(c3.n_bonded == c1.n_bonded);
}
