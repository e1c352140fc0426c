#include "stratum/dem/simulation.hpp"

#include "stratum/dem/parameter_check.hpp"

#include "integration_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace stratum::dem {

void SimulationSettings::validate() const {
  require_in_closed("simulation.local_damping [-]", local_damping, 0.0, 1.0);
  if (!(local_damping < 1.0))
    throw InvalidParameter("simulation.local_damping [-]", local_damping,
                           "must be < 1 (alpha = 1 removes all acceleration)");
  require_in_left_open("simulation.safety_factor [-]", safety_factor, 0.0, max_safety_factor);
  require_non_negative("simulation.timestep [s]", timestep);
  if (timestep_interval < 1)
    throw InvalidParameter("simulation.timestep_interval", timestep_interval, "must be >= 1");
  if (!(timestep_growth >= 1.0) || !std::isfinite(timestep_growth))
    throw InvalidParameter("simulation.timestep_growth [-]", timestep_growth,
                           "must be finite and >= 1");
  require_non_negative("simulation.density_scaling_timestep [s]", density_scaling_timestep);
  require_non_negative("simulation.skin [m]", skin);
  if (resort_interval < 0)
    throw InvalidParameter("simulation.resort_interval", resort_interval, "must be >= 0");
  require_finite("simulation.gravity_x [m/s^2]", gravity_x);
  require_finite("simulation.gravity_y [m/s^2]", gravity_y);
  if (n_threads < 1)
    throw InvalidParameter("simulation.n_threads", n_threads, "must be >= 1");
  require_positive("simulation.max_step_displacement [-]", max_step_displacement);
}

StressRegion StressRegion::circle(double cx, double cy, double r) {
  require_finite("stress_region.cx [m]", cx);
  require_finite("stress_region.cy [m]", cy);
  require_positive("stress_region.radius [m]", r);
  StressRegion s;
  s.kind = Kind::circle;
  s.cx = cx, s.cy = cy, s.radius = r;
  return s;
}

StressRegion StressRegion::rectangle(double xmin, double ymin, double xmax, double ymax) {
  require_positive("stress_region.width [m]", xmax - xmin);
  require_positive("stress_region.height [m]", ymax - ymin);
  StressRegion s;
  s.kind = Kind::rectangle;
  s.xmin = xmin, s.xmax = xmax, s.ymin = ymin, s.ymax = ymax;
  return s;
}

double StressRegion::area() const {
  return kind == Kind::circle ? std::numbers::pi * radius * radius : (xmax - xmin) * (ymax - ymin);
}

bool StressRegion::contains(double x, double y) const {
  if (kind == Kind::circle)
    return (x - cx) * (x - cx) + (y - cy) * (y - cy) < radius * radius;
  return x >= xmin && x < xmax && y >= ymin && y < ymax;
}

SimulationCore::SimulationCore(SimulationSettings settings) : settings_(settings) {
  settings_.validate();
}

UpdateContext SimulationCore::context_() const {
  return UpdateContext{settings_.n_threads, settings_.track_energy,
                       settings_.track_energy && energy_snapshot_, step_, time_};
}

void SimulationCore::prepare_first_step_() {
  settings_.validate();
  if (particles_.empty())
    throw std::invalid_argument("simulation: no particles");
  double sum_r = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const std::string tag = "particle " + std::to_string(particles_.id[i]);
    require_finite(tag + ".x [m]", particles_.x[i]);
    require_finite(tag + ".y [m]", particles_.y[i]);
    require_finite(tag + ".vx [m/s]", particles_.vx[i]);
    require_finite(tag + ".vy [m/s]", particles_.vy[i]);
    require_finite(tag + ".omega [rad/s]", particles_.omega[i]);
    require_positive(tag + ".radius [m]", particles_.radius[i]);
    require_positive(tag + ".mass [kg/m]", particles_.mass[i]);
    sum_r += particles_.radius[i];
  }
  // Default skin 0.15 mean radius: the Verlet list of a dense packing then holds ~1.2x the
  // touching pairs (bench_dem), and a packing loaded at 1 %/ms strain rebuilds every ~100 steps.
  skin_ = settings_.skin > 0.0 ? settings_.skin : 0.15 * sum_r / double(particles_.size());
  started_ = true;
  force_rebuild_ = true;
  timestep_due_ = true;
}

namespace {
// v <- keep v + c F / m for particles [begin, end) (defer_velocity_mix). Restrict pointers: through
// the vectors' own members every store reloads the others' data pointers (the 50 mm genesis's
// mixes took 0.45 s that way, 0.28 s with these, in the slow state).
void mix_velocities(ParticleStore& p, std::size_t begin, std::size_t end, double keep, double c) {
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict inv_m = p.inv_mass.data();
  for (std::size_t i = begin; i < end; ++i) {
    vx[i] = keep * vx[i] + c * fx[i] * inv_m[i];
    vy[i] = keep * vy[i] + c * fy[i] * inv_m[i];
  }
}
} // namespace

bool SimulationCore::timestep_settings_changed_() const {
  return timestep_settings_valid_ &&
         timestep_settings_ != std::array<double, 3>{settings_.timestep,
                                                     settings_.density_scaling_timestep,
                                                     settings_.safety_factor};
}

bool SimulationCore::velocity_mix_can_wait_(bool contact_pass_reads_velocities) const {
  // Everything that runs before the particle pass (update_contacts_ of Simulation<...>): the
  // first step's set-up and a rebuild re-set masses and may re-sort storage, a timestep update
  // re-sets the density-scaled masses, and a contact pass that reads velocities needs them mixed.
  return started_ && !contact_pass_reads_velocities && !timestep_due_ &&
         !timestep_settings_changed_() && !needs_rebuild_();
}

void SimulationCore::apply_velocity_mix() {
  if (!velocity_mix_.pending)
    return;
  velocity_mix_.pending = false;
  const std::size_t n = particles_.size();
  const int n_threads = n >= threaded_loop_min_size ? settings_.n_threads : 1;
  constexpr std::size_t block = particle_block_;
  const std::size_t n_blocks = (n + block - 1) / block;
  // Per particle (mix_velocities, as integrate_'s fused mix): the same values for any thread count.
#pragma omp parallel for num_threads(n_threads) schedule(static) if (n_threads > 1)
  for (std::size_t b = 0; b < n_blocks; ++b)
    mix_velocities(particles_, b * block, std::min(n, (b + 1) * block), velocity_mix_.keep,
                   velocity_mix_.c);
}

bool SimulationCore::needs_rebuild_() const {
  if (force_rebuild_ || x_ref_.size() != particles_.size() || wall_ref_.size() != 5 * walls_.size())
    return true;
  // The largest squared displacement since the rebuild is tracked by integrate_ (fused pass);
  // radii change only through user code, so their growth is checked here.
  const std::size_t n = particles_.size();
  const ParticleStore& p = particles_;
  double grow = 0.0;
  if (particles_.radius_version() != radius_version_ref_) {
    if (grow_version_ != particles_.radius_version()) {
      grow_ = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        grow_ = std::max(grow_, p.radius[i] - r_ref_[i]);
      grow_version_ = particles_.radius_version();
    }
    grow = grow_;
  }
  // max displacement + max growth bounds every particle's (displacement + growth)
  const double worst = std::sqrt(max_disp2_) + grow;
  double wall_move = 0.0;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    // Both end points: a segment with end-point velocities also turns and stretches (spec §4.3).
    const double d =
        std::max(std::hypot(wall.ax - wall_ref_[5 * w], wall.ay - wall_ref_[5 * w + 1]),
                 std::hypot(wall.bx - wall_ref_[5 * w + 2], wall.by - wall_ref_[5 * w + 3])) +
        std::abs(wall.radius - wall_ref_[5 * w + 4]);
    wall_move = std::max(wall_move, d);
  }
  // A pair can close by at most 2 x worst (both particles) and a wall contact by worst + wall_move.
  return 2.0 * worst > skin_ || worst + wall_move > skin_;
}

namespace {
struct CellGrid {
  double x0 = 0, y0 = 0, size = 1;
  long nx = 1, ny = 1;
  std::vector<std::uint32_t> start, members; // CSR: cell -> particle storage indices
  std::vector<std::uint32_t> cell_of;

  void build(const ParticleStore& p, double min_cell) {
    const std::size_t n = p.size();
    double xmin = std::numeric_limits<double>::max(), ymin = xmin;
    double xmax = std::numeric_limits<double>::lowest(), ymax = xmax;
    for (std::size_t i = 0; i < n; ++i) {
      xmin = std::min(xmin, p.x[i]), xmax = std::max(xmax, p.x[i]);
      ymin = std::min(ymin, p.y[i]), ymax = std::max(ymax, p.y[i]);
    }
    size = min_cell;
    // Bound the number of cells by ~4 per particle (sparse or far-apart particles).
    const double max_cells = 4.0 * double(n) + 1024.0;
    while (((xmax - xmin) / size + 1.0) * ((ymax - ymin) / size + 1.0) > max_cells)
      size *= 1.5;
    x0 = xmin, y0 = ymin;
    nx = long((xmax - xmin) / size) + 1;
    ny = long((ymax - ymin) / size) + 1;
    start.assign(std::size_t(nx * ny) + 1, 0);
    cell_of.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const long cx = std::min(nx - 1, long((p.x[i] - x0) / size));
      const long cy = std::min(ny - 1, long((p.y[i] - y0) / size));
      cell_of[i] = std::uint32_t(cy * nx + cx);
      ++start[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < start.size(); ++c)
      start[c] += start[c - 1];
    members.resize(n);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      members[fill[cell_of[i]]++] = std::uint32_t(i);
  }
};

// Inside a parallel region of n_threads threads: this thread's index and its contiguous share
// [begin, end) of n items (the same split for any run, so per-thread lists concatenate in order).
struct ThreadRange {
  std::size_t thread, begin, end;
};
ThreadRange this_thread_range(std::size_t n, int n_threads) {
#ifdef _OPENMP
  const auto t = static_cast<std::size_t>(omp_get_thread_num());
#else
  const std::size_t t = 0;
#endif
  const auto nt = static_cast<std::size_t>(n_threads);
  return {t, n * t / nt, n * (t + 1) / nt};
}

std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x0000ffffu;
  v = (v | (v << 8)) & 0x00ff00ffu;
  v = (v | (v << 4)) & 0x0f0f0f0fu;
  v = (v | (v << 2)) & 0x33333333u;
  v = (v | (v << 1)) & 0x55555555u;
  return v;
}
} // namespace

void SimulationCore::find_candidate_pairs_(std::vector<CandidatePair>& out) {
  const ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double rmax = *std::max_element(p.radius.begin(), p.radius.end());
  CellGrid grid;
  grid.build(p, 2.0 * rmax + skin_); // cell >= 2 R_max + skin: neighbours are in adjacent cells
  cell_size_ = grid.size;
  // Each thread scans a contiguous range of particles; the per-range lists are concatenated in
  // range order, so the list is the same for any thread count.
  const int n_threads = settings_.n_threads;
  std::vector<std::vector<CandidatePair>> part(static_cast<std::size_t>(n_threads));
#pragma omp parallel num_threads(n_threads)
  {
    const auto [t, begin, end] = this_thread_range(n, n_threads);
    auto& list = part[t];
    list.reserve((end - begin) * 4);
    for (std::size_t i = begin; i < end; ++i) {
      const long cx = long(grid.cell_of[i] % std::uint32_t(grid.nx));
      const long cy = long(grid.cell_of[i] / std::uint32_t(grid.nx));
      for (long yy = std::max(0L, cy - 1); yy <= std::min(grid.ny - 1, cy + 1); ++yy)
        for (long xx = std::max(0L, cx - 1); xx <= std::min(grid.nx - 1, cx + 1); ++xx) {
          const std::size_t c = std::size_t(yy * grid.nx + xx);
          for (std::uint32_t m = grid.start[c]; m < grid.start[c + 1]; ++m) {
            const std::uint32_t j = grid.members[m];
            if (j <= i)
              continue;
            const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
            const double reach = p.radius[i] + p.radius[j] + skin_;
            const double d2 = dx * dx + dy * dy;
            if (d2 >= reach * reach)
              continue;
            const double gap = std::sqrt(d2) - p.radius[i] - p.radius[j];
            if (p.id[i] < p.id[j])
              list.push_back(CandidatePair{std::uint32_t(i), j, gap});
            else
              list.push_back(CandidatePair{j, std::uint32_t(i), gap});
          }
        }
    }
  }
  out.clear();
  if (part.size() == 1) {
    out.swap(part[0]); // no copy on one thread (keeps the rebuild's peak memory down)
    return;
  }
  std::size_t total = 0;
  for (const auto& l : part)
    total += l.size();
  out.reserve(total);
  for (auto& l : part) {
    out.insert(out.end(), l.begin(), l.end());
    std::vector<CandidatePair>().swap(l);
  }
}

bool SimulationCore::resort_due_() const {
  return settings_.resort_interval != 0 &&
         n_rebuilds_ % std::size_t(settings_.resort_interval) == 0;
}

bool SimulationCore::resort_particles_() {
  const ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double rmax = *std::max_element(p.radius.begin(), p.radius.end());
  CellGrid grid;
  grid.build(p, 2.0 * rmax + skin_);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = std::uint32_t(grid.cell_of[i] % std::uint32_t(grid.nx));
    const auto cy = std::uint32_t(grid.cell_of[i] / std::uint32_t(grid.nx));
    const std::uint64_t morton = spread_bits(cx) | (spread_bits(cy) << 1);
    key[i] = (morton << 32) | i;
  }
  std::sort(key.begin(), key.end());
  std::vector<std::uint32_t> new_to_old(n);
  bool changed = false;
  for (std::size_t k = 0; k < n; ++k) {
    new_to_old[k] = std::uint32_t(key[k] & 0xffffffffu);
    changed = changed || new_to_old[k] != k;
  }
  if (changed)
    particles_.apply_permutation(new_to_old);
  return changed;
}

void SimulationCore::refresh_indices_(ContactPairs& pairs) const {
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    pairs.i1[c] = particles_.index_of(pairs.id1[c]);
    pairs.i2[c] = particles_.index_of(pairs.id2[c]);
  }
}

namespace {
// Frame of a particle-wall contact: wall point q, unit normal n from the wall to the particle and
// gap = distance - r (negative = overlap). For a vessel the normal always points to the centre,
// so a particle pushed partly through the vessel is still pushed back. Returns false if undefined.
bool wall_frame(const WallSet& walls, std::size_t w, double px, double py, double r, double& qx,
                double& qy, double& nx, double& ny, double& gap) {
  if (!walls.closest_point(w, px, py, qx, qy))
    return false;
  if (walls[w].kind == WallKind::vessel) {
    const double dx = px - walls[w].ax, dy = py - walls[w].ay, d = std::hypot(dx, dy);
    nx = -dx / d, ny = -dy / d;
    gap = walls[w].radius - d - r;
    return true;
  }
  const double dx = px - qx, dy = py - qy, d = std::hypot(dx, dy);
  if (!(d > 0.0))
    return false;
  nx = dx / d, ny = dy / d;
  gap = d - r;
  return true;
}
} // namespace

void SimulationCore::rebuild_wall_contacts_() {
  // History by (wall, stable id), sorted for a binary search (wall contacts are few).
  std::vector<std::pair<std::uint64_t, double>> history(wall_.i.size());
  for (std::size_t k = 0; k < wall_.i.size(); ++k)
    history[k] = {(std::uint64_t(wall_.wall[k]) << 32) | wall_.id[k], wall_.shear_force[k]};
  std::sort(history.begin(), history.end());
  const ParticleStore& p = particles_;
  const std::size_t n = p.size(), n_walls = walls_.size();
  // Every (wall, particle) pair is tested (a tunnel's coupling segments times its particles: the
  // largest serial part of its rebuilds), so each thread scans a contiguous range of particles
  // for every wall; its hits, wall-major, are concatenated wall by wall and thread by thread,
  // which is the (wall, particle) order of one thread.
  const int n_threads = n * n_walls >= 65536 ? settings_.n_threads : 1;
  std::vector<std::vector<std::uint32_t>> hits(static_cast<std::size_t>(n_threads));   // particles
  std::vector<std::vector<std::size_t>> per_wall(static_cast<std::size_t>(n_threads)); // by wall
#pragma omp parallel num_threads(n_threads) if (n_threads > 1)
  {
    const auto [t, begin, end] = this_thread_range(n, n_threads);
    auto& list = hits[t];
    auto& start = per_wall[t];
    start.assign(n_walls + 1, 0);
    for (std::size_t w = 0; w < n_walls; ++w) {
      for (std::size_t i = begin; i < end; ++i) {
        double qx, qy, nx, ny, gap;
        if (wall_frame(walls_, w, p.x[i], p.y[i], p.radius[i], qx, qy, nx, ny, gap) &&
            !(gap >= skin_)) // as before: a NaN gap is kept (and fails later, named)
          list.push_back(std::uint32_t(i));
      }
      start[w + 1] = list.size();
    }
  }
  WallContacts next;
  for (std::size_t w = 0; w < n_walls; ++w)
    for (std::size_t t = 0; t < hits.size(); ++t)
      for (std::size_t e = per_wall[t][w]; e < per_wall[t][w + 1]; ++e) {
        const std::uint32_t i = hits[t][e];
        next.wall.push_back(std::uint32_t(w));
        next.i.push_back(i);
        next.id.push_back(p.id[i]);
        const std::uint64_t key = (std::uint64_t(w) << 32) | p.id[i];
        const auto it = std::lower_bound(
            history.begin(), history.end(), key,
            [](const std::pair<std::uint64_t, double>& h, std::uint64_t k) { return h.first < k; });
        next.shear_force.push_back(it != history.end() && it->first == key ? it->second : 0.0);
      }
  next.px.assign(next.i.size(), 0.0);
  next.py.assign(next.i.size(), 0.0);
  next.stiffness.assign(next.i.size(), 0.0);
  wall_ = std::move(next);
}

void SimulationCore::finish_rebuild_() {
  x_ref_ = particles_.x;
  y_ref_ = particles_.y;
  r_ref_ = particles_.radius;
  grow_version_ = std::numeric_limits<std::uint64_t>::max(); // measured against r_ref_
  max_disp2_ = 0.0;
  radius_version_ref_ = particles_.radius_version();
  wall_ref_.resize(5 * walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    wall_ref_[5 * w] = walls_[w].ax;
    wall_ref_[5 * w + 1] = walls_[w].ay;
    wall_ref_[5 * w + 2] = walls_[w].bx;
    wall_ref_[5 * w + 3] = walls_[w].by;
    wall_ref_[5 * w + 4] = walls_[w].radius;
  }
  ++n_rebuilds_;
  force_rebuild_ = false;
}

void SimulationCore::layout_(const std::vector<ContactPairs*>& views) {
  views_ = views;
  offsets_.assign(views.size() + 1, 0);
  for (std::size_t b = 0; b < views.size(); ++b)
    offsets_[b + 1] = offsets_[b] + views[b]->size();
  n_pair_contacts_ = offsets_.back();
  const std::size_t total = n_pair_contacts_ + wall_.i.size();
  if (2 * total >= std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("simulation: too many contacts for 32-bit gather indices");
  n_total_contacts_ = total;
  cf_.assign(4 * total, 0.0);

  // CSR gather lists. A particle's entries are split: first those where it is piece 1 (it
  // receives -F and m1), then those where it is piece 2 (+F, m2), each part in increasing global
  // contact order (a fixed order: the sums of gather_particle are in this order).
  const std::size_t n = particles_.size();
  std::vector<std::uint32_t> n_side1(n, 0);
  gather_start_.assign(n + 1, 0);
  for (const ContactPairs* v : views)
    for (std::size_t c = 0; c < v->size(); ++c)
      ++gather_start_[v->i1[c] + 1], ++gather_start_[v->i2[c] + 1], ++n_side1[v->i1[c]];
  for (std::size_t k = 0; k < wall_.i.size(); ++k)
    ++gather_start_[wall_.i[k] + 1];
  for (std::size_t i = 1; i <= n; ++i)
    gather_start_[i] += gather_start_[i - 1];
  std::vector<std::uint32_t> mid(n);
  for (std::size_t i = 0; i < n; ++i)
    mid[i] = gather_start_[i] + n_side1[i];
  gather_entry_.resize(gather_start_[n]);
  std::vector<std::uint32_t> fill1(gather_start_.begin(), gather_start_.end() - 1);
  std::vector<std::uint32_t> fill2(std::move(mid));
  for (std::size_t b = 0; b < views.size(); ++b) {
    const ContactPairs* v = views[b];
    for (std::size_t c = 0; c < v->size(); ++c) {
      const auto g = std::uint32_t(offsets_[b] + c);
      gather_entry_[fill1[v->i1[c]]++] = 2 * g;
      gather_entry_[fill2[v->i2[c]]++] = 2 * g + 1;
    }
  }
  // A wall contact's force is stored as the force on the particle, i.e. the particle is piece 2.
  for (std::size_t k = 0; k < wall_.i.size(); ++k)
    gather_entry_[fill2[wall_.i[k]]++] = 2 * std::uint32_t(n_pair_contacts_ + k) + 1;
  // Wall contacts by particle block, each block's in contact order.
  const std::size_t n_blocks = (n + particle_block_ - 1) / particle_block_;
  wall_block_start_.assign(n_blocks + 1, 0);
  for (std::size_t k = 0; k < wall_.i.size(); ++k)
    ++wall_block_start_[wall_.i[k] / particle_block_ + 1];
  for (std::size_t b = 1; b <= n_blocks; ++b)
    wall_block_start_[b] += wall_block_start_[b - 1];
  wall_block_entry_.resize(wall_.i.size());
  std::vector<std::uint32_t> fill_block(wall_block_start_.begin(), wall_block_start_.end() - 1);
  for (std::size_t k = 0; k < wall_.i.size(); ++k)
    wall_block_entry_[fill_block[wall_.i[k] / particle_block_]++] = std::uint32_t(k);
  layout_dirty_ = false;
}

void SimulationCore::update_timestep_() {
  timestep_due_ = false;
  last_timestep_update_ = step_;
  timestep_settings_ = {settings_.timestep, settings_.density_scaling_timestep,
                        settings_.safety_factor};
  timestep_settings_valid_ = true;
  if (settings_.timestep > 0.0 && settings_.density_scaling_timestep == 0.0) {
    dt_ = settings_.timestep;
    return;
  }
  const ParticleStore& p = particles_;
  const std::size_t n = p.size();
  // Wall contact stiffnesses (linear, k_n = 2 E*, §2.1).
  for (std::size_t k = 0; k < wall_.i.size(); ++k) {
    const LinearModel& m = walls_[wall_.wall[k]].contact;
    const std::size_t g = n_pair_contacts_ + k;
    ckn_[g] = m.wall_normal_stiffness();
    cks_[g] = ckn_[g] / m.stiffness_ratio;
    ckb_[g] = 0.0;
  }
  // Per-contact rotational stiffness on each side: K_s d^2 + K_b with d = |x_c - x_i| (§1.4).
  const std::size_t total = n_total_contacts_;
  std::vector<double> krot1(total, 0.0), krot2(total, 0.0);
  // Both loops below are per element (the dt minimum is exact in any order), so threads give the
  // serial values bit for bit; a genesis runs this every 50 steps (6 % of its wall time serial).
  const int n_threads = n >= threaded_loop_min_size ? settings_.n_threads : 1;
  for (std::size_t b = 0; b < views_.size(); ++b) {
    const ContactPairs* v = views_[b];
#pragma omp parallel for num_threads(n_threads) schedule(static) if (n_threads > 1)
    for (std::size_t c = 0; c < v->size(); ++c) {
      const std::size_t g = offsets_[b] + c;
      const std::uint32_t a = v->i1[c], bb = v->i2[c];
      const double d = std::hypot(p.x[bb] - p.x[a], p.y[bb] - p.y[a]);
      const double half_gap = 0.5 * (d - p.radius[a] - p.radius[bb]);
      const double d1 = std::max(0.0, p.radius[a] + half_gap);
      const double d2 = std::max(0.0, p.radius[bb] + half_gap);
      krot1[g] = cks_[g] * d1 * d1 + ckb_[g];
      krot2[g] = cks_[g] * d2 * d2 + ckb_[g];
    }
  }
  for (std::size_t k = 0; k < wall_.i.size(); ++k) {
    const std::size_t g = n_pair_contacts_ + k;
    const double r = p.radius[wall_.i[k]];
    krot2[g] = cks_[g] * r * r;
  }
  const double s = settings_.safety_factor;
  const double target = settings_.density_scaling_timestep;
  double dt_min = std::numeric_limits<double>::infinity();
  // The invalid inertial scale (NaN stiffness) of the lowest index is rethrown after the loop,
  // as the serial loop would throw it: an exception must not leave an OpenMP region.
  std::exception_ptr bad_scale;
  std::size_t bad_index = n;
#pragma omp parallel for num_threads(n_threads) reduction(min : dt_min) if (n_threads > 1)
  for (std::size_t i = 0; i < n; ++i) {
    double ktr = 0.0, krot = 0.0;
    for (std::uint32_t e = gather_start_[i]; e < gather_start_[i + 1]; ++e) {
      const std::uint32_t g = gather_entry_[e] >> 1;
      ktr += std::max(ckn_[g], cks_[g]); // K_tr = sum max(K_n, K_s) (§1.4)
      krot += (gather_entry_[e] & 1u) ? krot2[g] : krot1[g];
    }
    if (p.fixed[i] || !(ktr > 0.0))
      continue;
    if (target > 0.0) {
      // Density scaling (§1.5): inertial mass so that S sqrt(m_s / K) = target.
      double dti = std::sqrt(p.mass[i] / ktr);
      if (krot > 0.0)
        dti = std::min(dti, std::sqrt(p.inertia[i] / krot));
      const double scale = std::max(1.0, (target / (s * dti)) * (target / (s * dti)));
      try {
        particles_.set_inertial_scale(i, scale);
      } catch (...) {
#pragma omp critical(stratum_dem_inertial_scale)
        if (i < bad_index)
          bad_scale = std::current_exception(), bad_index = i;
      }
      continue;
    }
    double dti = std::sqrt(1.0 / (p.inv_mass[i] * ktr));
    if (krot > 0.0)
      dti = std::min(dti, std::sqrt(1.0 / (p.inv_inertia[i] * krot)));
    dt_min = std::min(dt_min, dti);
  }
  if (bad_scale)
    std::rethrow_exception(bad_scale);
  // The stiffness arrays are needed only here: release them until the next update (24 bytes per
  // contact, a tenth of the total; issue 2 memory target).
  std::vector<double>().swap(ckn_), std::vector<double>().swap(cks_),
      std::vector<double>().swap(ckb_);
  if (target > 0.0) {
    dt_ = target;
    return;
  }
  if (!std::isfinite(dt_min)) {
    // No contact and no near pair anywhere: bound the step by a single linear contact of the
    // stiffest kind, k = 2 E* (a wall contact bounds every ball-ball k_n = E* 2 min R/(R1+R2)).
    double kmax = 0.0;
    for (std::size_t w = 0; w < walls_.size(); ++w)
      kmax = std::max(kmax, walls_[w].contact.wall_normal_stiffness());
    kmax = std::max(kmax, 2.0 * fallback_modulus_);
    for (std::size_t i = 0; i < n; ++i)
      if (!p.fixed[i])
        dt_min = std::min(dt_min, std::sqrt(1.0 / (p.inv_mass[i] * kmax)));
  }
  const double dt_new = s * dt_min;
  dt_ = (dt_ > 0.0 && step_ > 0) ? std::min(dt_new, dt_ * settings_.timestep_growth) : dt_new;
  if (settings_.timestep > 0.0)
    dt_ = settings_.timestep;
}

void SimulationCore::compute_wall_forces_(const UpdateContext& ctx, BatchEnergy& energy,
                                          double dt) {
  // 1. Every contact's force, stiffness and its terms of the walls' sums, in parallel (the
  // frame, velocity and force of a wall contact cost ~4x a ball-ball contact's). step() does
  // this in the particle pass instead (walls_pending_, integrate_).
  const std::size_t n_wall = wall_.i.size();
  wall_terms_.resize(4 * n_wall);
#pragma omp parallel for num_threads(ctx.n_threads) schedule(static) if (n_wall > 64)
  for (std::size_t k = 0; k < n_wall; ++k)
    wall_contact_force_(k, dt);
  sum_wall_forces_(energy);
}

void SimulationCore::wall_contact_force_(std::size_t k, double dt) {
  const ParticleStore& p = particles_;
  const std::size_t g = n_pair_contacts_ + k;
  const std::uint32_t i = wall_.i[k];
  const std::size_t w = wall_.wall[k];
  const Wall& wall = walls_[w];
  double qx, qy, nx, ny, gap;
  double* cf = cf_.data() + 4 * g;
  double* terms = wall_terms_.data() + 4 * k;
  cf[0] = cf[1] = cf[2] = cf[3] = 0.0;
  wall_.stiffness[k] = 0.0; // 0 = not touching (sum_wall_forces_ skips it)
  if (!wall_frame(walls_, w, p.x[i], p.y[i], p.radius[i], qx, qy, nx, ny, gap) || gap >= 0.0) {
    wall_.shear_force[k] = 0.0;
    return;
  }
  double ux, uy;
  walls_.velocity_at(w, qx, qy, ux, uy);
  // Piece 1 = a virtual disk of radius r behind the wall point q, moving with the wall; piece 2 =
  // the particle. make_frame then gives the wall normal, the same gap and the mid-overlap contact
  // point x_p - (r + gap/2) n, as for ball-ball contacts (§2.2). The disk spins with the wall
  // (omega = 0 except for end-velocity segments, spec §4.3), and its centre q - r n moves at
  // u(q) + omega x (-r n) = u(q) - r omega t, so that its material point at q moves at u(q).
  const double r = p.radius[i];
  const double om = walls_.angular_velocity(w);
  const double v1x = ux + r * om * ny, v1y = uy - r * om * nx;
  const PairKinematics kin{p.x[i] - (2.0 * r + gap) * nx,
                           p.y[i] - (2.0 * r + gap) * ny,
                           v1x,
                           v1y,
                           om,
                           r,
                           p.x[i],
                           p.y[i],
                           p.vx[i],
                           p.vy[i],
                           p.omega[i],
                           r};
  const double kn = wall.contact.wall_normal_stiffness();
  double strain = 0.0, friction = 0.0;
  const double ks = kn / wall.contact.stiffness_ratio;
  const ContactForce f = linear_contact_force(kin, kn, ks, 1.0 / ks, wall.contact.friction, dt,
                                              wall_.shear_force[k], true, strain, friction);
  cf[0] = f.fx, cf[1] = f.fy, cf[3] = f.m2;
  wall_.px[k] = qx, wall_.py[k] = qy;
  wall_.stiffness[k] = kn + ks;
  terms[0] = f.fx * nx + f.fy * ny;
  // Work of the wall on the particle over this step: the power the virtual disk gives to the
  // contact, F (on the particle) . v_1 - M_1 omega (= F . v_wall for a wall that does not spin).
  // (Power of the force of time t over the step it drives: the step's dt_, as in the kinetic
  // energy of integrate_ and the coupler's P dt; the increment above used the last step's dt.)
  terms[1] = (f.fx * v1x + f.fy * v1y - f.m1 * om) * dt_;
  terms[2] = strain;
  terms[3] = friction;
}

void SimulationCore::sum_wall_forces_(BatchEnergy& energy) {
  const std::size_t n_wall = wall_.i.size();
  // In contact order: a fixed order for any thread count.
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.force_x = wall.force_y = wall.radial_force = 0.0;
    wall.n_contacts = 0;
  }
  double strain_sum = 0.0, friction_sum = 0.0;
  for (std::size_t k = 0; k < n_wall; ++k) {
    if (wall_.stiffness[k] == 0.0)
      continue;
    Wall& wall = walls_[wall_.wall[k]];
    const double* cf = cf_.data() + 4 * (n_pair_contacts_ + k);
    const double* terms = wall_terms_.data() + 4 * k;
    wall.force_x -= cf[0];
    wall.force_y -= cf[1];
    if (wall.kind == WallKind::vessel)
      wall.radial_force += terms[0];
    ++wall.n_contacts;
    wall.work += terms[1];
    energy_.boundary += terms[1];
    strain_sum += terms[2];
    friction_sum += terms[3];
  }
  energy.strain += strain_sum;
  energy.friction += friction_sum;
}

void SimulationCore::finish_contact_energy_(const BatchEnergy& total, bool snapshot) {
  step_friction_ = total.friction;
  if (snapshot)
    energy_.strain = total.strain;
}

void SimulationCore::gather_() {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double gx = settings_.gravity_x, gy = settings_.gravity_y;
  const std::uint32_t* start = gather_start_.data();
  const std::uint32_t* entry = gather_entry_.data();
  const double* cf = cf_.data();
#pragma omp parallel for num_threads(settings_.n_threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double sx = 0.0, sy = 0.0, sm = 0.0;
    detail::gather_particle(start, entry, cf, i, sx, sy, sm);
    p.fx[i] = sx + p.fx_applied[i] + p.mass[i] * gx;
    p.fy[i] = sy + p.fy_applied[i] + p.mass[i] * gy;
    p.moment[i] = sm + p.moment_applied[i];
  }
}

void SimulationCore::integrate_(bool gather) {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double dt = dt_, alpha = settings_.local_damping;
  const double gx = settings_.gravity_x, gy = settings_.gravity_y;
  const double max_move = settings_.max_step_displacement;
  constexpr double no_bad = detail::IntegrationSums::no_bad;
  const bool track = settings_.track_energy;
  const bool gravity = gx != 0.0 || gy != 0.0;
  const detail::IntegrationLoop loop{p.x.data(),
                                     p.y.data(),
                                     p.theta.data(),
                                     p.vx.data(),
                                     p.vy.data(),
                                     p.omega.data(),
                                     p.fx.data(),
                                     p.fy.data(),
                                     p.moment.data(),
                                     p.fx_applied.data(),
                                     p.fy_applied.data(),
                                     p.moment_applied.data(),
                                     p.mass.data(),
                                     p.inv_mass.data(),
                                     p.inv_inertia.data(),
                                     p.inertial_mass.data(),
                                     p.inertial_inertia.data(),
                                     p.radius.data(),
                                     x_ref_.data(),
                                     y_ref_.data(),
                                     p.fixed.data(),
                                     p.id.data(),
                                     gather_start_.data(),
                                     gather_entry_.data(),
                                     cf_.data(),
                                     dt,
                                     alpha,
                                     gx,
                                     gy,
                                     max_move};
  const bool snapshot = track && energy_snapshot_;
  auto run_block = [&](std::size_t begin, std::size_t end, detail::IntegrationSums& acc) {
    // 12 instantiations; the flags are constant over the step.
    auto with_gather = [&]<bool G>() {
      if (!track)
        gravity ? loop.run<G, false, false, true>(begin, end, acc)
                : loop.run<G, false, false, false>(begin, end, acc);
      else if (snapshot)
        gravity ? loop.run<G, true, true, true>(begin, end, acc)
                : loop.run<G, true, true, false>(begin, end, acc);
      else
        gravity ? loop.run<G, true, false, true>(begin, end, acc)
                : loop.run<G, true, false, false>(begin, end, acc);
    };
    gather ? with_gather.template operator()<true>() : with_gather.template operator()<false>();
  };
  // Fixed blocks, partial sums added in block order: bitwise the same for any thread count.
  // A block of 256 is small enough to balance 2 threads (fixed: deterministic).
  constexpr std::size_t block = particle_block_;
  const std::size_t n_blocks = (n + block - 1) / block;
  const bool walls = walls_pending_;
  walls_pending_ = false;
  if (walls) {
    wall_terms_.resize(4 * wall_.i.size());
    if (wall_block_start_.size() != n_blocks + 1 || wall_block_entry_.size() != wall_.i.size())
      throw std::logic_error("simulation: wall contacts by block out of date (layout_ not run)");
  }
  // A deferred velocity mix (defer_velocity_mix) that step() let wait: each block mixes its own
  // particles with their forces of the last step before its wall contacts and gather, which is
  // what mixing every particle before the pass gives.
  const bool mix = velocity_mix_.pending;
  const double mix_keep = velocity_mix_.keep, mix_c = velocity_mix_.c;
  velocity_mix_.pending = false;
  std::array<double, 5> sums{};
  {
    part_.resize(n_blocks);
    for_each_block(n_blocks, settings_.n_threads, &integrate_split_, [&](std::size_t b) {
      if (mix)
        mix_velocities(p, b * block, std::min(n, (b + 1) * block), mix_keep, mix_c);
      if (walls) // before the gather reads them; the same values as compute_wall_forces_
        for (std::uint32_t e = wall_block_start_[b]; e < wall_block_start_[b + 1]; ++e)
          wall_contact_force_(wall_block_entry_[e], pending_dt_);
      detail::IntegrationSums acc;
      run_block(b * block, std::min(n, (b + 1) * block), acc);
      part_[b] = {acc.kinetic, acc.damping, acc.work, acc.bad, acc.disp2};
    });
    sums[3] = no_bad;
    for (const auto& a : part_) {
      for (std::size_t k = 0; k < 3; ++k)
        sums[k] += a[k];
      sums[3] = std::min(sums[3], a[3]);
      sums[4] = std::max(sums[4], a[4]);
    }
  }
  if (walls) {
    // In the order of update_contacts_(true): the walls' terms after the batches' energies, the
    // boundary work before the particles'. (snapshot is update_contacts_'s ctx.energy_snapshot:
    // both are track_energy && energy_snapshot_ of this step.)
    sum_wall_forces_(pending_energy_);
    finish_contact_energy_(pending_energy_, snapshot);
  }
  max_disp2_ = sums[4];
  if (snapshot || !track)
    energy_.kinetic = sums[0]; // 0 without tracking
  energy_.damping += sums[1];
  energy_.boundary += sums[2];
  energy_.friction += step_friction_;
  if (sums[3] != no_bad) {
    const auto bad = std::uint32_t(sums[3]);
    const std::size_t i = p.index_of(bad);
    std::ostringstream os;
    os.precision(6);
    os << "step " << step_ << " (t = " << time_ << " s): particle " << bad << " at (" << p.x[i]
       << ", " << p.y[i] << ") m has velocity (" << p.vx[i] << ", " << p.vy[i] << ") m/s, spin "
       << p.omega[i] << " rad/s: ";
    const double move = std::hypot(p.vx[i], p.vy[i]) * dt;
    if (std::isfinite(move) && std::isfinite(p.x[i]) && std::isfinite(p.y[i]) &&
        std::isfinite(p.omega[i]))
      os << "it moved " << move << " m in one step, more than " << max_move << " of its radius "
         << p.radius[i]
         << " m: the dynamics are unstable (timestep too large for the contact stiffness?)";
    else
      os << "non-finite state (NaN or infinity)";
    throw SimulationError(os.str());
  }
}

void SimulationCore::finish_step_() {
  walls_.move(dt_);
  time_ += dt_;
  ++step_;
  if (step_ - last_timestep_update_ >= std::uint64_t(settings_.timestep_interval))
    timestep_due_ = true;
  settings_.validate();
}

std::size_t SimulationCore::n_active_contacts() const {
  std::size_t n = 0;
  for (std::size_t g = 0; g < n_total_contacts_; ++g)
    if (cf_[4 * g] != 0.0 || cf_[4 * g + 1] != 0.0)
      ++n;
  return n;
}

Stress2D SimulationCore::measure_stress(const StressRegion& region) const {
  const ParticleStore& p = particles_;
  Stress2D s;
  for (std::size_t b = 0; b < views_.size(); ++b) {
    const ContactPairs* v = views_[b];
    for (std::size_t c = 0; c < v->size(); ++c) {
      const std::size_t g = offsets_[b] + c;
      const double fx = cf_[4 * g], fy = cf_[4 * g + 1];
      if (fx == 0.0 && fy == 0.0)
        continue;
      const std::uint32_t a = v->i1[c], bb = v->i2[c];
      const double lx = p.x[bb] - p.x[a], ly = p.y[bb] - p.y[a];
      const double d = std::hypot(lx, ly);
      const double t = (p.radius[a] + 0.5 * (d - p.radius[a] - p.radius[bb])) / d;
      if (!region.contains(p.x[a] + t * lx, p.y[a] + t * ly))
        continue;
      s.xx += fx * lx, s.xy += fx * ly, s.yx += fy * lx, s.yy += fy * ly;
    }
  }
  for (std::size_t k = 0; k < wall_.i.size(); ++k) {
    const std::size_t g = n_pair_contacts_ + k;
    const double fx = cf_[4 * g], fy = cf_[4 * g + 1];
    if (fx == 0.0 && fy == 0.0)
      continue;
    const std::uint32_t i = wall_.i[k];
    double qx, qy, nx, ny, gap;
    if (!wall_frame(walls_, wall_.wall[k], p.x[i], p.y[i], p.radius[i], qx, qy, nx, ny, gap))
      continue;
    // l = x_ball - x_c with x_c mid-overlap, along the normal from the wall to the ball.
    const double lx = (p.radius[i] + 0.5 * gap) * nx, ly = (p.radius[i] + 0.5 * gap) * ny;
    if (!region.contains(p.x[i] - lx, p.y[i] - ly))
      continue;
    s.xx += fx * lx, s.xy += fx * ly, s.yx += fy * lx, s.yy += fy * ly;
  }
  const double inv_a = 1.0 / region.area();
  s.xx *= inv_a, s.xy *= inv_a, s.yx *= inv_a, s.yy *= inv_a;
  return s;
}

double SimulationCore::unbalanced_force_ratio() const {
  const ParticleStore& p = particles_;
  double num = 0.0, den = 0.0;
  // sqrt(x² + y²), not std::hypot: glibc's hypot guards against overflow at ~4x the cost, and a
  // platen test samples this ratio every 20 steps (4 % of a 50 mm disc's run); forces here are
  // far from 1e154 N/m.
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i])
      num += std::sqrt(p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i]);
  for (std::size_t g = 0; g < n_total_contacts_; ++g)
    den += std::sqrt(cf_[4 * g] * cf_[4 * g] + cf_[4 * g + 1] * cf_[4 * g + 1]);
  return den > 0.0 ? num / den : 0.0;
}

} // namespace stratum::dem
