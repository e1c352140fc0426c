#include "stratum/dem/bond_installation.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace stratum::dem {

void FlatJointInstallation::validate() const {
  require_non_negative("flat_joint.gap_ratio [-]", gap_ratio);
  require_in_closed("flat_joint.slit_fraction [-]", slit_fraction, 0.0, 1.0);
  require_positive("flat_joint.tensile_strength_mean [Pa]", tensile_strength_mean);
  require_non_negative("flat_joint.tensile_strength_sd [Pa]", tensile_strength_sd);
  require_positive("flat_joint.cohesion_mean [Pa]", cohesion_mean);
  require_non_negative("flat_joint.cohesion_sd [Pa]", cohesion_sd);
}

std::vector<InstallationPair> find_installation_pairs(const ParticleStore& p, double gap_ratio) {
  require_non_negative("installation gap_ratio [-]", gap_ratio);
  std::vector<InstallationPair> out;
  if (p.size() < 2)
    return out;
  double rmax = 0.0, xmin = 1e300, ymin = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    rmax = std::max(rmax, p.radius[i]);
    xmin = std::min(xmin, p.x[i]);
    ymin = std::min(ymin, p.y[i]);
  }
  // Cell ≥ the largest centre distance of an installed pair: 2 R_max + g_ratio R_max.
  const double cell = (2.0 + gap_ratio) * rmax * 1.0001;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  auto key = [](std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) << 32) ^ static_cast<std::uint64_t>(cy & 0xffffffff);
  };
  std::vector<std::int64_t> cxs(p.size()), cys(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    cxs[i] = static_cast<std::int64_t>((p.x[i] - xmin) / cell);
    cys[i] = static_cast<std::int64_t>((p.y[i] - ymin) / cell);
    grid[key(cxs[i], cys[i])].push_back(static_cast<std::uint32_t>(i));
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(key(cxs[i] + dx, cys[i] + dy));
        if (it == grid.end())
          continue;
        for (std::uint32_t j : it->second) {
          if (p.id[j] <= p.id[i])
            continue;
          const double d = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
          const double gap = d - p.radius[i] - p.radius[j];
          if (gap < gap_ratio * std::min(p.radius[i], p.radius[j])) {
            out.push_back({p.id[i], p.id[j], gap});
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const InstallationPair& a, const InstallationPair& b) {
    return a.id1 != b.id1 ? a.id1 < b.id1 : a.id2 < b.id2;
  });
  return out;
}

namespace {

// Gaussian draw kept positive by redrawing (spec §0.1: with sd/mean = 0.2 a redraw happens with
// probability 3e-7). std::normal_distribution is deterministic for a given standard library.
double positive_gaussian(std::mt19937_64& rng, double mean, double sd) {
  std::normal_distribution<double> g(mean, sd);
  for (int k = 0; k < 1000; ++k) {
    const double v = g(rng);
    if (v > 0.0)
      return v;
  }
  return mean; // unreachable for mean > 0 (each draw is positive with probability > 1/2)
}

PairKinematics kinematics_of(const RockSimulation& sim, std::uint32_t id1, std::uint32_t id2) {
  const ParticleStore& p = sim.particles();
  return pair_kinematics(p, p.index_of(id1), p.index_of(id2));
}

} // namespace

InstallationCounts install_flat_joints(RockSimulation& sim, const FlatJointInstallation& inst,
                                       const std::vector<JointSet>& leave_joint_pairs) {
  inst.validate();
  for (const JointSet& s : leave_joint_pairs)
    s.validate();
  const std::vector<InstallationPair> pairs =
      find_installation_pairs(sim.particles(), inst.gap_ratio);
  InstallationCounts counts;
  counts.n_flat_joints = pairs.size();
  // Slit candidates: the pairs whose interface starts in contact, i.e. the touching ones, or every
  // pair when gapped pairs start with their notional surfaces in contact (bond_gapped_pairs).
  std::vector<std::size_t> touching;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    counts.n_touching += pairs[k].gap <= 0.0 ? 1 : 0;
    if (pairs[k].gap <= 0.0 || inst.bond_gapped_pairs)
      touching.push_back(k);
  }
  // Slit selection: N_S of the candidates by a seeded Fisher–Yates partial shuffle.
  const double base =
      static_cast<double>(inst.slit_fraction_of_touching ? touching.size() : pairs.size());
  const std::size_t n_slit =
      std::min(touching.size(), static_cast<std::size_t>(std::llround(inst.slit_fraction * base)));
  std::mt19937_64 slit_rng(inst.slit_seed);
  for (std::size_t k = 0; k < n_slit; ++k) {
    std::uniform_int_distribution<std::size_t> pick(k, touching.size() - 1);
    std::swap(touching[k], touching[pick(slit_rng)]);
  }
  std::vector<std::uint8_t> is_slit(pairs.size(), 0);
  for (std::size_t k = 0; k < n_slit; ++k)
    is_slit[touching[k]] = 1;

  std::mt19937_64 strength_rng(inst.strength_seed);
  FlatJointBatch& fj = sim.batch<FlatJointBatch>();
  fj.erase_gap_ratio = inst.gap_ratio;
  fj.default_tensile_strength = inst.tensile_strength_mean;
  fj.default_cohesion = inst.cohesion_mean;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    // Strengths for every FJ contact, in pair order, σ_c then c (independent streams of one RNG).
    const double sc =
        positive_gaussian(strength_rng, inst.tensile_strength_mean, inst.tensile_strength_sd);
    const double coh = positive_gaussian(strength_rng, inst.cohesion_mean, inst.cohesion_sd);
    if (!leave_joint_pairs.empty()) {
      const ParticleStore& p = sim.particles();
      const std::uint32_t a = p.index_of(pairs[k].id1), b = p.index_of(pairs[k].id2);
      if (find_joint_crossing(leave_joint_pairs, p.x[a], p.y[a], p.x[b], p.y[b])) {
        --counts.n_flat_joints; // a joint pair: its draws are made, its FJ is not installed
        counts.n_touching -= pairs[k].gap <= 0.0 ? 1 : 0;
        continue;
      }
    }
    const bool gapped = pairs[k].gap > 0.0;
    FlatJointType type = FlatJointType::bonded;
    if (gapped && !inst.bond_gapped_pairs) {
      type = FlatJointType::gapped;
      ++counts.n_gapped;
    } else if (is_slit[k]) {
      type = FlatJointType::slit;
      ++counts.n_slit;
    } else {
      ++counts.n_bonded;
      counts.n_bonded_gapped += gapped ? 1 : 0;
    }
    const std::uint32_t slot = sim.install_contact<FlatJointBatch>(pairs[k].id1, pairs[k].id2);
    const PairKinematics kin = kinematics_of(sim, pairs[k].id1, pairs[k].id2);
    fj.model.set_installation(slot, kin, type, sc, coh);
    if (gapped && inst.bond_gapped_pairs) {
      // Notional surfaces in contact across the ball gap: surface gap g_s = g_c − g_ref = 0 now.
      fj.model.set_history(slot, make_frame(kin).gap, 0.0);
    }
  }
  return counts;
}

namespace {
// A linear contact's recorded force on piece 2 (normal and shear in the contact frame `f`)
// resolved on a joint plane of unit normal (njx, njy) and tangent k̂ × n̂_j: {F·n̂_j, F·t̂_j}.
std::pair<double, double> joint_frame_force(const LinearContactForces::Force& force,
                                            const ContactFrame& f, double njx, double njy) {
  const double fx = force.normal * f.nx + force.shear * f.tx;
  const double fy = force.normal * f.ny + force.shear * f.ty;
  return {fx * njx + fy * njy, -fx * njy + fy * njx};
}

// Validates the joint sets and the gap ratio and gives them to the smooth-joint batch (both
// installations: bonded joints and the unbonded joints of a loading).
SmoothJointBatch& set_up_smooth_joint_batch(RockSimulation& sim, const std::vector<JointSet>& sets,
                                            double gap_ratio) {
  for (const JointSet& s : sets)
    s.validate();
  require_non_negative("smooth_joint installation gap_ratio [-]", gap_ratio);
  SmoothJointBatch& sj = sim.batch<SmoothJointBatch>();
  sj.joint_sets = sets;
  sj.erase_gap_ratio = gap_ratio;
  return sj;
}
} // namespace

void install_smooth_joints(RockSimulation& sim, const std::vector<JointSet>& sets, double gap_ratio,
                           InstallationCounts& counts, bool bond_gapped) {
  SmoothJointBatch& sj = set_up_smooth_joint_batch(sim, sets, gap_ratio);
  if (sets.empty())
    return;
  const ParticleStore& p = sim.particles();
  const FlatJointBatch& fj = sim.batch<FlatJointBatch>();
  const std::uint32_t fj_index = RockSimulation::batch_index<FlatJointBatch>();
  for (const InstallationPair& pr : find_installation_pairs(p, gap_ratio)) {
    const std::uint32_t a = p.index_of(pr.id1), b = p.index_of(pr.id2);
    const auto cross = find_joint_crossing(sets, p.x[a], p.y[a], p.x[b], p.y[b]);
    if (!cross)
      continue;
    // The FJ this SJ replaces no longer counts in B/G/S.
    if (const PairSlot* s = sim.registry().find(make_pair_key(pr.id1, pr.id2));
        s != nullptr && s->batch == fj_index) {
      switch (fj.model.type(s->slot)) {
      case FlatJointType::bonded:
        --counts.n_bonded;
        break;
      case FlatJointType::gapped:
        --counts.n_gapped;
        break;
      case FlatJointType::slit:
        --counts.n_slit;
        break;
      }
      --counts.n_flat_joints;
    }
    const std::uint32_t slot = sim.install_contact<SmoothJointBatch>(pr.id1, pr.id2);
    sj.model.set_installation(slot, pair_kinematics(p, a, b), cross->nx, cross->ny,
                              bond_gapped || pr.gap <= 0.0);
    ++counts.n_smooth_joints;
    counts.n_smooth_joints_gapped += pr.gap > 0.0 ? 1 : 0;
  }
}

void use_rock_new_pair_policy(RockSimulation& sim) {
  constexpr std::uint32_t sj_index = RockSimulation::batch_index<SmoothJointBatch>();
  const std::vector<JointSet>* sets = &sim.batch<SmoothJointBatch>().joint_sets;
  sim.set_new_pair_policy([sets](const NewPair& np, const ParticleStore& p) {
    const auto cross = find_joint_crossing(*sets, p.x[np.i1], p.y[np.i1], p.x[np.i2], p.y[np.i2]);
    return cross ? sj_index : std::uint32_t{0};
  });
}

LinearContactForces record_linear_contact_forces(const RockSimulation& sim) {
  LinearContactForces out;
  const ParticleStore& p = sim.particles();
  const LinearBatch& lin = sim.linear();
  for (std::size_t c = 0; c < lin.pairs.size(); ++c) {
    const std::uint32_t a = p.index_of(lin.pairs.id1[c]), b = p.index_of(lin.pairs.id2[c]);
    const ContactFrame f = make_frame(pair_kinematics(p, a, b));
    if (!(f.gap < 0.0))
      continue; // open: no force (the linear law resets its shear force)
    const double fn = -lin.model.normal_stiffness(p.radius[a], p.radius[b]) * f.gap;
    // The stored shear force is the last update's, capped at μ F_n of those positions; at these
    // the linear law caps it again (linear_contact_force).
    const double cap = lin.model.friction * fn;
    const double fs = std::clamp(lin.shear_force[c], -cap, cap);
    out.by_pair[lin.pairs.key(c)] = {fn, fs};
  }
  return out;
}

InheritedForceCounts inherit_contact_forces(RockSimulation& sim, const LinearContactForces& forces,
                                            bool smooth_joints) {
  InheritedForceCounts counts;
  const ParticleStore& p = sim.particles();
  counts.released_fx.assign(p.size(), 0.0);
  counts.released_fy.assign(p.size(), 0.0);
  counts.released_moment.assign(p.size(), 0.0);
  {
    FlatJointBatch& fj = sim.batch<FlatJointBatch>();
    const auto ne = static_cast<double>(fj.model.n_elements());
    for (std::size_t c = 0; c < fj.pairs.size(); ++c) {
      const auto it = forces.by_pair.find(fj.pairs.key(c));
      if (it == forces.by_pair.end())
        continue;
      const std::uint32_t a = p.index_of(fj.pairs.id1[c]), b = p.index_of(fj.pairs.id2[c]);
      const ContactFrame f = make_frame(pair_kinematics(p, a, b));
      if (!(f.gap < 0.0))
        continue;
      // Element overlap force k̄_n 2R̄ (g_ref − g_c) = F_n (flat_joint.hpp, bonded element).
      const double k_interface = fj.model.normal_stiffness(c) * 2.0 * fj.model.interface_radius(c);
      fj.model.set_history(c, f.gap + it->second.normal / k_interface, it->second.shear / ne);
      ++counts.n_flat_joints;
    }
  }
  {
    SmoothJointBatch& sj = sim.batch<SmoothJointBatch>();
    const double kn = sj.model.parameters().normal_stiffness;
    for (std::size_t c = 0; c < sj.pairs.size(); ++c) {
      const auto it = forces.by_pair.find(sj.pairs.key(c));
      if (it == forces.by_pair.end() || !sj.model.is_bonded(c))
        continue;
      const std::uint32_t a = p.index_of(sj.pairs.id1[c]), b = p.index_of(sj.pairs.id2[c]);
      const ContactFrame f = make_frame(pair_kinematics(p, a, b));
      // Force on id2 in the global frame, then in the joint frame (n̂_j from 1 to 2, t̂_j = k̂ × n̂_j).
      const double fx = it->second.normal * f.nx + it->second.shear * f.tx;
      const double fy = it->second.normal * f.ny + it->second.shear * f.ty;
      if (!smooth_joints) {
        // Linear law: F2 = F_n n̂ + F_s t̂ at the mid-overlap point, M_i = −d_i F_s.
        const std::uint32_t i1 = sj.pairs.id1[c], i2 = sj.pairs.id2[c];
        counts.released_fx[i2] += fx, counts.released_fy[i2] += fy;
        counts.released_fx[i1] -= fx, counts.released_fy[i1] -= fy;
        counts.released_moment[i1] -= (p.radius[a] + 0.5 * f.gap) * it->second.shear;
        counts.released_moment[i2] -= (p.radius[b] + 0.5 * f.gap) * it->second.shear;
        continue;
      }
      const double njx = sj.model.joint_normal_x(c), njy = sj.model.joint_normal_y(c);
      const double fn_j = fx * njx + fy * njy;
      sj.model.set_history(c, fn_j / (kn * sj.model.area(c)), -fx * njy + fy * njx);
      ++counts.n_smooth_joints;
      counts.n_smooth_joints_in_tension += fn_j < 0.0 ? 1 : 0;
    }
  }
  return counts;
}

OverstressedJoints count_overstressed_smooth_joints(const RockSimulation& sim,
                                                    const LinearContactForces& forces) {
  OverstressedJoints out;
  const ParticleStore& p = sim.particles();
  const SmoothJointBatch& sj = sim.batch<SmoothJointBatch>();
  const SmoothJointParameters& q = sj.model.parameters();
  const double tan_phi = std::tan(q.friction_angle);
  for (std::size_t c = 0; c < sj.pairs.size(); ++c) {
    const auto it = forces.by_pair.find(sj.pairs.key(c));
    if (it == forces.by_pair.end() || !sj.model.is_bonded(c))
      continue;
    ++out.n_loaded;
    const ContactFrame f =
        make_frame(pair_kinematics(p, p.index_of(sj.pairs.id1[c]), p.index_of(sj.pairs.id2[c])));
    const auto [fn, fs] =
        joint_frame_force(it->second, f, sj.model.joint_normal_x(c), sj.model.joint_normal_y(c));
    const double a = sj.model.area(c);
    if (fn <= -q.tensile_strength * a)
      ++out.n_tension;
    else if (std::abs(fs) >= (q.cohesion + (fn / a) * tan_phi) * a)
      ++out.n_shear;
  }
  return out;
}

std::size_t install_unbonded_smooth_joints(RockSimulation& sim, const std::vector<JointSet>& sets,
                                           double gap_ratio) {
  SmoothJointBatch& sj = set_up_smooth_joint_batch(sim, sets, gap_ratio);
  use_rock_new_pair_policy(sim);
  if (sets.empty())
    return 0;
  const LinearContactForces before = record_linear_contact_forces(sim);
  const ParticleStore& p = sim.particles();
  const double kn = sj.model.parameters().normal_stiffness;
  const double mu = sj.model.parameters().friction_coefficient;
  std::size_t n = 0;
  for (const InstallationPair& pr : find_installation_pairs(p, gap_ratio)) {
    const std::uint32_t a = p.index_of(pr.id1), b = p.index_of(pr.id2);
    const auto cross = find_joint_crossing(sets, p.x[a], p.y[a], p.x[b], p.y[b]);
    if (!cross)
      continue;
    const PairKinematics kin = pair_kinematics(p, a, b);
    const std::uint32_t slot = sim.install_contact<SmoothJointBatch>(pr.id1, pr.id2);
    sj.model.set_installation(slot, kin, cross->nx, cross->ny, false);
    ++n;
    const auto it = before.by_pair.find(make_pair_key(pr.id1, pr.id2));
    if (it == before.by_pair.end())
      continue; // open: the joint starts open by its gap
    // The linear contact's force on id2 in the joint frame (n̂_j from 1 to 2, t̂_j = k̂ × n̂_j).
    const auto [fn, fs] = joint_frame_force(
        it->second, make_frame(kin), sj.model.joint_normal_x(slot), sj.model.joint_normal_y(slot));
    const double fn_j = std::max(0.0, fn);
    const double fs_j = std::clamp(fs, -mu * fn_j, mu * fn_j);
    sj.model.set_history(slot, fn_j / (kn * sj.model.area(slot)), fs_j);
  }
  return n;
}

SmoothJointHistory record_unbonded_smooth_joints(const RockSimulation& sim) {
  SmoothJointHistory h;
  const SmoothJointBatch& sj = sim.batch<SmoothJointBatch>();
  const ParticleStore& p = sim.particles();
  const double kn = sj.model.parameters().normal_stiffness;
  for (std::size_t c = 0; c < sj.pairs.size(); ++c) {
    if (sj.model.is_bonded(c) || !(sj.model.closure(c) > 0.0))
      continue;
    const double njx = sj.model.joint_normal_x(c), njy = sj.model.joint_normal_y(c);
    // Force on id2: F_n n̂_j + F_s t̂_j (t̂_j = k̂ × n̂_j), F_n = k̄_n A δ_n.
    const double fn = kn * sj.model.area(c) * sj.model.closure(c), fs = sj.model.shear_force(c);
    const double fx = fn * njx - fs * njy, fy = fn * njy + fs * njx;
    const ContactFrame f =
        make_frame(pair_kinematics(p, p.index_of(sj.pairs.id1[c]), p.index_of(sj.pairs.id2[c])));
    h.by_pair[sj.pairs.key(c)] = {
        sj.model.closure(c), fs, njx, njy, {fx * f.nx + fy * f.ny, fx * f.tx + fy * f.ty}};
  }
  return h;
}

std::size_t restore_smooth_joint_history(RockSimulation& sim, const SmoothJointHistory& h,
                                         LinearContactForces& forces) {
  SmoothJointBatch& sj = sim.batch<SmoothJointBatch>();
  std::size_t n = 0;
  std::unordered_set<PairKey> restored;
  for (std::size_t c = 0; c < sj.pairs.size(); ++c) {
    if (!sj.model.is_bonded(c))
      continue;
    const auto it = h.by_pair.find(sj.pairs.key(c));
    // The same plane gives the same oriented normal (set_installation orients it from 1 to 2).
    if (it == h.by_pair.end() || std::abs(sj.model.joint_normal_x(c) * it->second.nx +
                                          sj.model.joint_normal_y(c) * it->second.ny - 1.0) > 1e-9)
      continue;
    sj.model.set_history(c, it->second.closure, it->second.shear);
    restored.insert(it->first);
    ++n;
  }
  for (const auto& [key, e] : h.by_pair)
    if (!restored.contains(key))
      forces.by_pair[key] = e.contact_frame;
  return n;
}

std::unique_ptr<RockSimulation> build_rock_specimen(const Packing& packing,
                                                    const RockSpecimenParameters& rp,
                                                    GenesisReport& report) {
  rp.installation.validate();
  rp.particle_contact.validate("linear");
  SimulationSettings settings;
  settings.n_threads = rp.n_threads;
  settings.track_energy = false;
  auto sim = std::make_unique<RockSimulation>(settings);
  sim->linear_model() = rp.particle_contact;
  sim->batch<FlatJointBatch>().model = FlatJointModel(rp.flat_joint);
  sim->batch<SmoothJointBatch>().model = SmoothJointModel(rp.smooth_joint);
  for (std::size_t i = 0; i < packing.x.size(); ++i) {
    sim->particles().add(packing.x[i], packing.y[i], packing.radius[i], packing.parameters.density);
  }
  InstallationCounts c = install_flat_joints(*sim, rp.installation);
  install_smooth_joints(*sim, rp.joint_sets, rp.installation.gap_ratio, c,
                        rp.installation.smooth_joint_bond_gapped_pairs);
  use_rock_new_pair_policy(*sim);
  report.n_flat_joints = c.n_flat_joints;
  report.n_bonded = c.n_bonded;
  report.n_gapped = c.n_gapped;
  report.n_slit = c.n_slit;
  report.n_smooth_joints = c.n_smooth_joints;
  report.n_smooth_joints_gapped = c.n_smooth_joints_gapped;
  // Release (spec §6.1(8)): no walls, real masses, cycle to equilibrium.
  for (int s = 0; s < rp.max_release_steps; s += 50) {
    sim->run(50);
    if (sim->unbalanced_force_ratio() < rp.release_ratio_tolerance)
      break;
  }
  const GenesisParameters& gp = packing.parameters;
  // Interior measurement circle (half the specimen size): the free rim carries no normal stress.
  const double r_meas =
      0.25 * (gp.shape == VesselShape::circle ? gp.diameter : std::min(gp.width, gp.height));
  const Stress2D s = sim->measure_stress(StressRegion::circle(gp.center_x, gp.center_y, r_meas));
  report.mean_stress_after_release = 0.5 * (s.xx + s.yy);
  return sim;
}

} // namespace stratum::dem
