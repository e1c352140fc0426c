#pragma once
// The tunnel's damaged-zone orientation (spec continuum_coupling.md §5.6; scenario_tunnel.cpp):
// the principal (major) axis of the second moment of the crack positions about the tunnel centre,
// and how well a crack set defines it. The spread is the 90th percentile of |axis of a bootstrap
// resample - axis| over resamples of the cracks with replacement (fixed seed: the run stays
// deterministic). Why: at λ = 1 the layered cases break in 10-50 scattered cracks and the axis
// varies by 25-35 deg between seeds (docs/tunnel_validation.md §2); an axis without its spread
// reads as a measurement when it is not one. The spread is the sampling part only (the pattern of
// one seed resampled), so it is a lower bound of the seed-to-seed scatter.
#include <array>
#include <cstdint>
#include <vector>

namespace stratum::driver {

/// Major principal axis of sum p p^T over the points (about the origin) [deg, 0 <= a < 180]; NaN
/// for fewer than 3 points.
double principal_axis_deg(const std::vector<std::array<double, 2>>& points);

/// Bootstrap spread of principal_axis_deg [deg, 0-90]; NaN for fewer than 3 points.
double axis_spread_deg(const std::vector<std::array<double, 2>>& points, int n_resamples = 1000,
                       std::uint64_t seed = 1);

} // namespace stratum::driver
