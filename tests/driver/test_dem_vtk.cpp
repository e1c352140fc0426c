// ctest-labels: unit
// DEM state -> VTK (issue 7 "VTK for ParaView"): particles, contacts, cracks and walls written by
// the dem_vtk adapters and read back with VTK's reader; the contact normal force is positive in
// compression and equals F2·n̂ of the simulation's per-contact force.
#include <doctest/doctest.h>

#include "dem_vtk.hpp"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <unistd.h>

using namespace stratum;
using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {
vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& p) {
  auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  r->SetFileName(p.c_str());
  r->Update();
  return r->GetOutput();
}
} // namespace

TEST_CASE("particles, a bonded flat joint, a wall and a crack round-trip through VTK") {
  const fs::path dir =
      fs::temp_directory_path() / ("stratum_dem_vtk_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  dem::Simulation<dem::FlatJointBatch, dem::SmoothJointBatch> sim;
  auto& p = sim.particles();
  const double r = 1e-3, rho = 2650.0;
  p.add(0.0, 0.0, r, rho);
  p.add(1.9e-3, 0.0, r, rho); // 0.1 mm overlap with particle 0: compressed contact
  p.add(1e-2, 0.0, r, rho);   // alone
  sim.walls().add_segment("bottom", -0.01, -0.95e-3, 0.02, -0.95e-3, dem::LinearModel{});
  const ReferencePositions ref = ReferencePositions::capture(p);
  sim.install_contact<dem::FlatJointBatch>(0, 1);
  sim.step();

  const ContactSnapshot snap = snapshot_contacts(sim);
  REQUIRE(snap.forces_valid);
  REQUIRE(snap.i1.size() >= 1);
  std::size_t fj = snap.i1.size();
  for (std::size_t c = 0; c < snap.i1.size(); ++c)
    if (snap.model[c] == 1)
      fj = c;
  REQUIRE(fj < snap.i1.size());
  CHECK(snap.id1[fj] == 0);
  CHECK(snap.id2[fj] == 1);
  CHECK(snap.bond_state[fj] == static_cast<std::uint8_t>(BondState::bonded));

  write_particles_vtp(dir / "particles.vtp", p, sim.time(), &snap, &ref);
  write_contacts_vtp(dir / "contacts.vtp", p, snap, sim.time());
  write_walls_vtp(dir / "walls.vtp", sim.walls(), sim.time());
  dem::CrackLog log;
  log.record(
      {dem::make_pair_key(0, 1), 1, dem::CrackMode::flat_joint_shear, 0.5, 0.0, 1.0, 0.0, 7, 1e-6});
  write_cracks_vtp(dir / "cracks.vtp", log, 2e-3, sim.time());

  auto parts = read_vtp(dir / "particles.vtp");
  REQUIRE(parts->GetNumberOfPoints() == 3);
  vtkPointData* pd = parts->GetPointData();
  CHECK(std::string(pd->GetScalars()->GetName()) == "radius");
  for (const char* name :
       {"radius", "id", "velocity", "displacement", "angular_velocity", "force", "n_contacts"})
    CHECK_MESSAGE(pd->GetArray(name) != nullptr, name);
  for (vtkIdType i = 0; i < 3; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const auto sid = static_cast<std::size_t>(p.id[s]);
    // Displacement is x - x_ref exactly (binary output, same subtraction).
    CHECK(pd->GetArray("displacement")->GetComponent(i, 0) == p.x[s] - ref.x[sid]);
    CHECK(pd->GetArray("force")->GetComponent(i, 0) == p.fx[s]);
    CHECK(pd->GetArray("velocity")->GetComponent(i, 1) == p.vy[s]);
    const double expected_contacts = p.id[s] == 2 ? 0.0 : 1.0; // ball-ball only
    CHECK(pd->GetArray("n_contacts")->GetTuple1(i) == expected_contacts);
  }

  auto cont = read_vtp(dir / "contacts.vtp");
  REQUIRE(cont->GetNumberOfLines() == static_cast<vtkIdType>(snap.i1.size()));
  vtkCellData* cd = cont->GetCellData();
  const auto k = static_cast<vtkIdType>(fj);
  const double fn = cd->GetArray("normal_force")->GetTuple1(k);
  CHECK(fn > 0.0); // overlapping disks push apart: compression is positive
  // n̂ = +x from particle 0 to 1, so F2·n̂ is the x component of the force on piece 2.
  CHECK(fn == doctest::Approx(snap.fx[fj]).epsilon(1e-14)); // rounding of hypot/division only
  CHECK(cd->GetArray("model")->GetTuple1(k) == 1.0);
  CHECK(cd->GetArray("bond_state")->GetTuple1(k) == 1.0);
  CHECK(cd->GetArray("id2")->GetTuple1(k) == 1.0);
  CHECK(cd->GetArray("shear_force") != nullptr);

  auto walls = read_vtp(dir / "walls.vtp");
  REQUIRE(walls->GetNumberOfLines() == 1);
  CHECK(walls->GetCellData()->GetArray("force")->GetComponent(0, 1) == sim.walls()[0].force_y);
  CHECK(sim.walls()[0].force_y < 0.0); // the three disks rest on it
  CHECK(walls->GetCellData()->GetArray("n_contacts")->GetTuple1(0) == 3.0);

  auto cracks = read_vtp(dir / "cracks.vtp");
  REQUIRE(cracks->GetNumberOfLines() == 1);
  double a[3], b[3];
  cracks->GetPoint(0, a);
  cracks->GetPoint(1, b);
  // Crack normal +x: the segment is vertical, 2 mm long, centred at (0.5, 0).
  CHECK(a[0] == 0.5);
  CHECK(b[0] == 0.5);
  CHECK(std::abs(a[1] - b[1]) == doctest::Approx(2e-3).epsilon(1e-12));
  CHECK(cracks->GetCellData()->GetArray("type")->GetTuple1(0) == 1.0);
  CHECK(cracks->GetCellData()->GetArray("step")->GetTuple1(0) == 7.0);
  CHECK(cracks->GetCellData()->GetArray("time")->GetTuple1(0) == 1e-6);
  fs::remove_all(dir);
}
