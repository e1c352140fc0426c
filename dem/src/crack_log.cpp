#include "stratum/dem/crack_log.hpp"

namespace stratum::dem {

std::string_view crack_mode_name(CrackMode mode) {
  switch (mode) {
  case CrackMode::flat_joint_tension:
    return "fj_tension";
  case CrackMode::flat_joint_shear:
    return "fj_shear";
  case CrackMode::smooth_joint_tension:
    return "sj_tension";
  case CrackMode::smooth_joint_shear:
    return "sj_shear";
  }
  return "unknown";
}

void CrackLog::record(const CrackEvent& event) {
  const auto m = static_cast<std::size_t>(event.mode);
  events_.push_back(event);
  ++n_element_[m];
  const bool smooth =
      event.mode == CrackMode::smooth_joint_tension || event.mode == CrackMode::smooth_joint_shear;
  const std::uint64_t key = event.contact_id | (smooth ? (std::uint64_t{1} << 63) : 0);
  if (cracked_.insert(key).second) {
    ++n_contact_[m];
  }
}

double CrackLog::flat_joint_fraction(bool per_element) const {
  const auto& n = per_element ? n_element_ : n_contact_;
  const double fj = static_cast<double>(n[0] + n[1]);
  const double all = fj + static_cast<double>(n[2] + n[3]);
  return all > 0.0 ? fj / all : 0.0;
}

void CrackLog::clear() {
  events_.clear();
  n_element_.fill(0);
  n_contact_.fill(0);
  cracked_.clear();
}

void record_breaks(CrackLog& log, const std::vector<BondBreak>& breaks, const ContactPairs& pairs,
                   const UpdateContext& ctx) {
  for (const BondBreak& b : breaks) {
    CrackEvent e;
    e.contact_id = pairs.key(b.contact);
    e.element = b.element;
    e.mode = b.mode;
    e.x = b.x;
    e.y = b.y;
    e.nx = b.nx;
    e.ny = b.ny;
    e.step = static_cast<std::int64_t>(ctx.step);
    e.time = ctx.time;
    log.record(e);
  }
}

void BondBlockResults::prepare(std::size_t n) {
  n_blocks = n;
  if (breaks.size() < n)
    breaks.resize(n);
  sums.assign(2 * n, 0.0);
  erase.assign(n, 0);
}

void BondBlockResults::combine(BatchEnergy& energy, ContactPairs& pairs,
                               std::vector<BondBreak>& all_breaks, CrackLog* log,
                               const UpdateContext& ctx) const {
  energy.strain = 0.0;
  energy.friction = 0.0;
  all_breaks.clear();
  for (std::size_t blk = 0; blk < n_blocks; ++blk) {
    energy.strain += sums[2 * blk];
    energy.friction += sums[2 * blk + 1];
    pairs.any_erase = pairs.any_erase || erase[blk] != 0;
    all_breaks.insert(all_breaks.end(), breaks[blk].begin(), breaks[blk].end());
  }
  if (log != nullptr) {
    record_breaks(*log, all_breaks, pairs, ctx);
  }
}

} // namespace stratum::dem
