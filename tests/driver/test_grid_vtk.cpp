// ctest-labels: unit
// Grid .vtu and coupling-interface .vtp (issue 7 test 1 for the grid adapters, grid_vtk.hpp):
// written by our adapters, read back with VTK's XML readers (what ParaView uses): array names,
// component and tuple counts, values against the model, TimeValue, and the .pvd entries of a
// series.
#include <doctest/doctest.h>

#include "grid_vtk.hpp"

#include "stratum/continuum/grid.hpp"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

using namespace stratum;
using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const char* name) {
  fs::path d = fs::temp_directory_path() /
               (std::string("stratum_grid_vtk_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& p) {
  auto r = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  r->SetFileName(p.c_str());
  r->Update();
  return r->GetOutput();
}

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& p) {
  auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  r->SetFileName(p.c_str());
  r->Update();
  return r->GetOutput();
}

double time_value(vtkDataObject* d) {
  vtkDataArray* t = d->GetFieldData()->GetArray("TimeValue");
  REQUIRE(t != nullptr);
  REQUIRE(t->GetNumberOfTuples() == 1);
  return t->GetTuple1(0);
}

// A 4 x 3 block of TI zones at 30 deg, pre-stressed, with a non-uniform displacement and one
// explicit cycle (non-zero velocities).
continuum::ContinuumModel make_model() {
  continuum::ContinuumModel m(
      continuum::make_block_grid({0.0, 0.0, 0.5, 0.25, 4, 3}),
      {continuum::TransverselyIsotropicConstants::table6(0.5235987755982988)});
  m.set_in_situ_stress(-2e6, -1e6, -0.9e6, 3e5);
  std::vector<double> u(2 * static_cast<std::size_t>(m.n_nodes()));
  for (int n = 0; n < m.n_nodes(); ++n) {
    u[2 * static_cast<std::size_t>(n)] = 1e-5 * m.node_x(n) * m.node_y(n);
    u[2 * static_cast<std::size_t>(n) + 1] = -2e-5 * m.node_x(n) * m.node_x(n);
  }
  m.set_displacement(u);
  m.cycle(1);
  return m;
}

struct FakeGrid : coupling::GridInterfaceView {
  std::vector<coupling::Vec2> x, v;
  std::size_t n_interface_nodes() const override { return x.size(); }
  coupling::Vec2 node_position(std::size_t k) const override { return x[k]; }
  coupling::Vec2 node_velocity(std::size_t k) const override { return v[k]; }
  void add_node_force(std::size_t, coupling::Vec2) override {}
  void add_node_stiffness(std::size_t, double) override {}
};

struct FakeWalls : coupling::ParticleWallView {
  std::vector<std::vector<coupling::SegmentContact>> contacts;
  std::size_t n_segments() const override { return contacts.size(); }
  void set_segment(std::size_t, coupling::Vec2, coupling::Vec2, coupling::Vec2,
                   coupling::Vec2) override {}
  std::span<const coupling::SegmentContact> segment_contacts(std::size_t s) const override {
    return contacts[s];
  }
};

} // namespace

TEST_CASE("grid .vtu: quads, displacement, velocity, stress tensor, material angle, zone id") {
  const fs::path dir = fresh_dir("grid");
  const continuum::ContinuumModel m = make_model();
  const fs::path file = dir / "grid_000001.vtu";
  const double time = 3.0517578125e-5;
  write_grid_vtu(file, m, time);

  auto g = read_vtu(file);
  REQUIRE(g->GetNumberOfPoints() == m.n_nodes());
  REQUIRE(g->GetNumberOfCells() == m.n_zones());
  CHECK(time_value(g) == time); // exact: stored as a double
  vtkPointData* pd = g->GetPointData();
  vtkCellData* cd = g->GetCellData();
  CHECK(pd->GetNumberOfArrays() == 3);
  CHECK(cd->GetNumberOfArrays() == 3);
  auto* u = pd->GetArray("displacement");
  auto* v = pd->GetArray("velocity");
  auto* nid = pd->GetArray("node_id");
  auto* s = cd->GetArray("stress");
  auto* ang = cd->GetArray("material_angle");
  auto* zid = cd->GetArray("zone_id");
  REQUIRE(u != nullptr);
  REQUIRE(v != nullptr);
  REQUIRE(nid != nullptr);
  REQUIRE(s != nullptr);
  REQUIRE(ang != nullptr);
  REQUIRE(zid != nullptr);
  CHECK(u->GetNumberOfComponents() == 3);
  CHECK(v->GetNumberOfComponents() == 3);
  CHECK(s->GetNumberOfComponents() == 9);
  CHECK(zid->GetDataType() == VTK_TYPE_INT64);
  REQUIRE(pd->GetVectors() != nullptr);
  CHECK(std::string(pd->GetVectors()->GetName()) == "displacement");
  double max_v = 0.0;
  for (int n = 0; n < m.n_nodes(); ++n) {
    double p[3];
    g->GetPoint(n, p);
    // Binary output: every value reads back exactly.
    CHECK(p[0] == m.node_x(n));
    CHECK(p[1] == m.node_y(n));
    CHECK(u->GetComponent(n, 0) == m.displacement_x(n));
    CHECK(u->GetComponent(n, 1) == m.displacement_y(n));
    CHECK(v->GetComponent(n, 0) == m.velocity_x(n));
    CHECK(v->GetComponent(n, 1) == m.velocity_y(n));
    CHECK(nid->GetTuple1(n) == n);
    max_v = std::max(max_v, std::abs(m.velocity_x(n)) + std::abs(m.velocity_y(n)));
  }
  CHECK(max_v > 0.0); // the cycle moved the unbalanced block: velocity is really exercised
  for (int z = 0; z < m.n_zones(); ++z) {
    CHECK(g->GetCellType(z) == VTK_QUAD);
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    g->GetCellPoints(z, npts, pts);
    REQUIRE(npts == 4);
    for (int k = 0; k < 4; ++k)
      CHECK(pts[k] == m.grid().zones[static_cast<std::size_t>(z)][static_cast<std::size_t>(k)]);
    const auto st = m.zone_stress(z);
    // Row-major 3x3, tension positive: xx xy 0 / xy yy 0 / 0 0 zz.
    CHECK(s->GetComponent(z, 0) == st.xx);
    CHECK(s->GetComponent(z, 1) == st.xy);
    CHECK(s->GetComponent(z, 2) == 0.0);
    CHECK(s->GetComponent(z, 3) == st.xy);
    CHECK(s->GetComponent(z, 4) == st.yy);
    CHECK(s->GetComponent(z, 8) == st.zz);
    CHECK(st.xx < 0.0); // the in-situ compression shows with the documented sign
    CHECK(ang->GetTuple1(z) == doctest::Approx(0.5235987755982988).epsilon(1e-15));
    CHECK(zid->GetTuple1(z) == z);
  }
  fs::remove_all(dir);
}

TEST_CASE("interface .vtp: nodes, segments, lever-rule node forces, tractions and signs") {
  const fs::path dir = fresh_dir("interface");
  // A 2 m x 1 m rectangle listed CLOCKWISE (the writer must find the outward normal itself).
  FakeGrid g;
  g.x = {{0, 0}, {0, 1}, {2, 1}, {2, 0}};
  g.v = {{1, 0}, {0, 2}, {-3, 0}, {0, -4}};
  FakeWalls w;
  w.contacts.resize(4);
  // Particles pressing out of the region with p = 5 MPa, plus a shear component on the top side.
  const double p = 5e6;
  w.contacts[0] = {{{0.0, 0.25}, {-p * 0.5, 0.0}, 1e9}, {{0.0, 0.75}, {-p * 0.5, 0.0}, 1e9}};
  w.contacts[1] = {{{0.5, 1.0}, {1e5, p * 2.0}, 1e9}};
  w.contacts[2] = {{{2.0, 0.5}, {p * 1.0, 0.0}, 1e9}};
  w.contacts[3] = {{{1.5, 0.0}, {0.0, -p * 2.0}, 1e9}};
  const std::vector<int> grid_nodes{7, 8, 9, 10};
  const fs::path file = dir / "interface_000000.vtp";
  write_interface_vtp(file, g, w, 0.25, grid_nodes);

  auto poly = read_vtp(file);
  REQUIRE(poly->GetNumberOfPoints() == 4);
  REQUIRE(poly->GetNumberOfLines() == 4);
  CHECK(time_value(poly) == 0.25);
  vtkPointData* pd = poly->GetPointData();
  vtkCellData* cd = poly->GetCellData();
  for (const char* name : {"force", "velocity", "node", "grid_node"})
    CHECK_MESSAGE(pd->GetArray(name) != nullptr, name);
  for (const char* name :
       {"traction", "normal_traction", "shear_traction", "n_contacts", "segment"})
    CHECK_MESSAGE(cd->GetArray(name) != nullptr, name);
  auto* tn = cd->GetArray("normal_traction");
  auto* ts = cd->GetArray("shear_traction");
  auto* nc = cd->GetArray("n_contacts");
  // Segment lengths 1, 2, 1, 2: every side carries p outward, i.e. +p in compression.
  for (vtkIdType s = 0; s < 4; ++s)
    CHECK(tn->GetTuple1(s) == doctest::Approx(p).epsilon(1e-14)); // round-off of sums/divisions
  CHECK(nc->GetTuple1(0) == 2);
  CHECK(nc->GetTuple1(1) == 1);
  // Top side: the counter-clockwise tangent runs along -x, so a force along +x is negative shear.
  CHECK(ts->GetTuple1(1) == doctest::Approx(-1e5 / 2.0).epsilon(1e-14));
  CHECK(ts->GetTuple1(0) == 0.0);
  CHECK(cd->GetArray("traction")->GetComponent(1, 0) == doctest::Approx(1e5 / 2.0));
  auto* f = pd->GetArray("force");
  // The node forces sum to the net load on the segments.
  double sum_x = 0.0, sum_y = 0.0;
  for (vtkIdType k = 0; k < 4; ++k)
    sum_x += f->GetComponent(k, 0), sum_y += f->GetComponent(k, 1);
  CHECK(sum_x == doctest::Approx(1e5).epsilon(1e-12)); // net force = the shear load only
  CHECK(std::abs(sum_y) < 1e-6 * p);                   // round-off of +-1e7 N/m sums
  // Lever rule at node 2 = (2, 1): the top contact sits at xi = 0.25 of segment 1 (node 1 -> 2),
  // so node 2 gets a quarter of it; the right side's contact at mid-segment gives it half.
  CHECK(f->GetComponent(2, 1) == doctest::Approx(0.25 * p * 2.0).epsilon(1e-14));
  CHECK(f->GetComponent(2, 0) == doctest::Approx(0.25 * 1e5 + 0.5 * p).epsilon(1e-14));
  CHECK(pd->GetArray("velocity")->GetComponent(3, 1) == -4.0);
  CHECK(pd->GetArray("grid_node")->GetTuple1(2) == 9);
  // Shared points: line k runs from node k to node k + 1 (mod 4).
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  poly->GetLines()->InitTraversal();
  for (vtkIdType s = 0; s < 4; ++s) {
    REQUIRE(poly->GetLines()->GetNextCell(npts, pts) != 0);
    REQUIRE(npts == 2);
    CHECK(pts[0] == s);
    CHECK(pts[1] == (s + 1) % 4);
  }
  // Mismatched views are an error naming the file.
  w.contacts.resize(3);
  CHECK_THROWS_WITH_AS(write_interface_vtp(dir / "bad.vtp", g, w, 0.0),
                       doctest::Contains("3 segments for 4 interface nodes"),
                       std::invalid_argument);
  fs::remove_all(dir);
}

TEST_CASE("grid series: .pvd entries match the files' TimeValue") {
  const fs::path dir = fresh_dir("series");
  continuum::ContinuumModel m = make_model();
  PvdSeries series(dir / "grid.pvd");
  const double times[3] = {0.0, 1.5e-3, 4.25e-3};
  for (int k = 0; k < 3; ++k) {
    const fs::path f = dir / "vtk" / numbered_file_name("grid", k, "vtu");
    fs::create_directories(f.parent_path());
    write_grid_vtu(f, m, times[k]);
    series.add(times[k], f);
    m.cycle(1);
  }
  const auto entries = PvdSeries::read(dir / "grid.pvd");
  REQUIRE(entries.size() == 3);
  for (int k = 0; k < 3; ++k) {
    const auto& e = entries[static_cast<std::size_t>(k)];
    CHECK(e.file == "vtk/" + numbered_file_name("grid", k, "vtu"));
    CHECK(e.time == times[k]);
    auto g = read_vtu(dir / e.file);
    CHECK(time_value(g) == e.time);
    CHECK(g->GetNumberOfCells() == m.n_zones());
  }
  fs::remove_all(dir);
}
