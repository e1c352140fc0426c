#pragma once
// VTK output of the continuum grid and of the DEM/grid coupling interface (issue 7 "the grid .vtu
// with stress tensor, displacement, velocity and material angle; the coupling interface .vtp"),
// adapted to the generic writers of vtk_output.hpp. Array names and sign conventions are public
// API, listed in docs/output.md ("Grid and coupling interface"):
//  - grid (.vtu, VTK_QUAD cells, nodes counter-clockwise, points at the REFERENCE positions: the
//    grid is small strain, spec continuum_coupling.md §1.5; ParaView's Warp By Vector with
//    `displacement` draws the deformed shape):
//      point data: displacement [m], velocity [m/s] (at the last half step), node_id;
//      cell data:  stress [Pa], full symmetric 3x3 (xx xy 0 / xy yy 0 / 0 0 zz), TENSION POSITIVE
//                  (the continuum library's convention, spec §1; the DEM's measured stress is
//                  compression positive), the zone mean of spec §1.11 with the plane-strain s_zz;
//                  material_angle [rad] (bedding dip of the zone's law, counter-clockwise from
//                  +x, spec §2.1); zone_id.
//  - interface (.vtp, the interface nodes as points, one line cell per segment node k -> k+1):
//      point data: force [N/m] (the particles' contact forces on the node by the lever rule, spec
//                  §4.3: what the grid receives), velocity [m/s], node (interface index),
//                  grid_node (grid node index, -1 if unknown);
//      cell data:  traction [Pa] (resultant force of the particles on the segment / its length),
//                  normal_traction [Pa] (component along the normal out of the DEM region:
//                  POSITIVE IN COMPRESSION, the particles pushing on the grid), shear_traction [Pa]
//                  (component along the tangent of the counter-clockwise circuit around the DEM
//                  region), n_contacts, segment.
#include "vtk_output.hpp"

#include "stratum/continuum/continuum_model.hpp"
#include "stratum/coupling/participant_views.hpp"

#include <filesystem>
#include <span>

namespace stratum::driver {

/// Grid .vtu of a continuum model's current state.
void write_grid_vtu(const std::filesystem::path& file, const continuum::ContinuumModel& grid,
                    double time);

/// Interface .vtp from the two coupling views: segment s joins interface nodes s and s+1 (mod N).
/// `grid_nodes` (optional, one per interface node) fills the grid_node array.
void write_interface_vtp(const std::filesystem::path& file,
                         const coupling::GridInterfaceView& nodes,
                         const coupling::ParticleWallView& segments, double time,
                         std::span<const int> grid_nodes = {});

} // namespace stratum::driver
