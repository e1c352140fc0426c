// ctest-labels: unit robustness
// VTK output (issue 7 test 1): write with our writers, read back with VTK's XML readers (what
// ParaView uses): array names, component and tuple counts, values, TimeValue, the .pvd entries; and
// (test 3) a process killed while writing leaves the previous .vtp and .pvd readable.
#include <doctest/doctest.h>

#include "vtk_output.hpp"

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

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const char* name) {
  fs::path d = fs::temp_directory_path() /
               (std::string("stratum_vtk_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

} // namespace

TEST_CASE("particles .vtp: vertex cells, every array type, active scalar, TimeValue") {
  const fs::path dir = fresh_dir("points");
  const std::size_t n = 10;
  std::vector<double> x(n), y(n), r(n), vx(n), vy(n);
  std::vector<std::int64_t> id(n);
  std::vector<std::int32_t> nc(n);
  std::vector<std::uint8_t> code(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 1e-3 * static_cast<double>(i);
    y[i] = -2e-3 * static_cast<double>(i);
    r[i] = 2.5e-4 + 1e-6 * static_cast<double>(i);
    vx[i] = 0.1 * static_cast<double>(i);
    vy[i] = -1.0 / (1.0 + static_cast<double>(i));
    id[i] = 1000 + static_cast<std::int64_t>(i);
    nc[i] = static_cast<std::int32_t>(i % 5);
    code[i] = static_cast<std::uint8_t>(i % 3);
  }
  VtkArrays a;
  a.add_scalars("radius", r);
  a.add_ints("id", std::span<const std::int64_t>(id));
  a.add_vectors("velocity", vx, vy);
  a.add_ints("n_contacts", std::span<const std::int32_t>(nc));
  a.add_codes("model", code);
  a.set_active_scalars("radius");
  const double time = 1.2345678901234567e-3;
  const fs::path file = dir / "particles_000003.vtp";
  write_points_vtp(file, x, y, a, time);

  const std::string raw = slurp(file);
  CHECK(raw.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos);
  CHECK(raw.find("format=\"appended\"") != std::string::npos);

  auto poly = read_vtp(file);
  REQUIRE(poly->GetNumberOfPoints() == static_cast<vtkIdType>(n));
  CHECK(poly->GetNumberOfVerts() == static_cast<vtkIdType>(n));
  CHECK(poly->GetNumberOfLines() == 0);
  CHECK(time_value(poly) == time); // exact: stored as a double
  vtkPointData* pd = poly->GetPointData();
  CHECK(pd->GetNumberOfArrays() == 5);
  REQUIRE(pd->GetScalars() != nullptr);
  CHECK(std::string(pd->GetScalars()->GetName()) == "radius");
  auto* vel = pd->GetArray("velocity");
  REQUIRE(vel != nullptr);
  CHECK(vel->GetNumberOfComponents() == 3);
  CHECK(pd->GetArray("id")->GetDataType() == VTK_TYPE_INT64);
  CHECK(pd->GetArray("n_contacts")->GetDataType() == VTK_INT);
  CHECK(pd->GetArray("model")->GetDataType() == VTK_UNSIGNED_CHAR);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<vtkIdType>(i);
    double p[3];
    poly->GetPoint(k, p);
    // Binary output: every value reads back exactly.
    CHECK(p[0] == x[i]);
    CHECK(p[1] == y[i]);
    CHECK(p[2] == 0.0);
    CHECK(pd->GetArray("radius")->GetTuple1(k) == r[i]);
    CHECK(vel->GetComponent(k, 0) == vx[i]);
    CHECK(vel->GetComponent(k, 1) == vy[i]);
    CHECK(vel->GetComponent(k, 2) == 0.0);
    CHECK(pd->GetArray("id")->GetTuple1(k) == static_cast<double>(id[i]));
    CHECK(pd->GetArray("n_contacts")->GetTuple1(k) == static_cast<double>(nc[i]));
    CHECK(pd->GetArray("model")->GetTuple1(k) == static_cast<double>(code[i]));
  }
  fs::remove_all(dir);
}

TEST_CASE("segments .vtp: one line cell per segment with cell arrays") {
  const fs::path dir = fresh_dir("segments");
  const std::vector<double> x0{0, 1, 2}, y0{0, 0, 0}, x1{1, 2, 3}, y1{1, 1, -1};
  const std::vector<double> fn{-10.0, 0.0, 25.5}, fs_{1.0, 2.0, 3.0};
  const std::vector<std::uint8_t> state{0, 1, 2};
  VtkArrays c;
  c.add_scalars("normal_force", fn);
  c.add_scalars("shear_force", fs_);
  c.add_codes("bond_state", state);
  const fs::path file = dir / "contacts.vtp";
  write_segments_vtp(file, x0, y0, x1, y1, c, 0.5);
  auto poly = read_vtp(file);
  CHECK(poly->GetNumberOfPoints() == 6);
  REQUIRE(poly->GetNumberOfLines() == 3);
  CHECK(poly->GetNumberOfVerts() == 0);
  CHECK(time_value(poly) == 0.5);
  vtkCellData* cd = poly->GetCellData();
  CHECK(cd->GetNumberOfArrays() == 3);
  for (vtkIdType k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    CHECK(cd->GetArray("normal_force")->GetTuple1(k) == fn[i]);
    CHECK(cd->GetArray("shear_force")->GetTuple1(k) == fs_[i]);
    CHECK(cd->GetArray("bond_state")->GetTuple1(k) == static_cast<double>(state[i]));
    double a[3], b[3];
    poly->GetPoint(2 * k, a);
    poly->GetPoint(2 * k + 1, b);
    CHECK(a[0] == x0[i]);
    CHECK(b[1] == y1[i]);
  }
  fs::remove_all(dir);
}

TEST_CASE("quad grid .vtu: VTK_QUAD cells, point vectors, 3x3 stress tensor, cell scalars") {
  const fs::path dir = fresh_dir("grid");
  // 3 x 2 nodes, 2 quads, counter-clockwise.
  const std::vector<double> nx{0, 1, 2, 0, 1, 2}, ny{0, 0, 0, 1, 1, 1};
  const std::vector<std::int64_t> quads{0, 1, 4, 3, 1, 2, 5, 4};
  const std::vector<double> ux{0, 1e-6, 2e-6, 0, 1e-6, 2e-6}, uy(6, -3e-7);
  const std::vector<double> sxx{-1e6, -2e6}, syy{3e5, 4e5}, sxy{1e4, -1e4}, szz{5.0, 6.0};
  const std::vector<double> angle{0.0, 0.7853981633974483};
  VtkArrays pd;
  pd.add_vectors("displacement", ux, uy);
  VtkArrays cd;
  cd.add_symmetric_tensors_2d("stress", sxx, syy, sxy, szz);
  cd.add_scalars("material_angle", angle);
  cd.add_components("stress_2x2", std::vector<double>{1, 2, 2, 3, 4, 5, 5, 6}, 4);
  const fs::path file = dir / "grid_000000.vtu";
  write_quad_grid_vtu(file, nx, ny, quads, pd, cd, 2.0);

  auto r = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  r->SetFileName(file.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  REQUIRE(g->GetNumberOfPoints() == 6);
  REQUIRE(g->GetNumberOfCells() == 2);
  CHECK(g->GetCellType(0) == VTK_QUAD);
  CHECK(g->GetCellType(1) == VTK_QUAD);
  CHECK(time_value(g) == 2.0);
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  g->GetCellPoints(1, npts, pts);
  REQUIRE(npts == 4);
  CHECK(pts[0] == 1);
  CHECK(pts[2] == 5);
  auto* u = g->GetPointData()->GetArray("displacement");
  REQUIRE(u != nullptr);
  CHECK(u->GetNumberOfComponents() == 3);
  CHECK(u->GetComponent(2, 0) == 2e-6);
  auto* s = g->GetCellData()->GetArray("stress");
  REQUIRE(s != nullptr);
  REQUIRE(s->GetNumberOfComponents() == 9);
  // Row-major symmetric 3x3: xx xy xz / yx yy yz / zx zy zz.
  CHECK(s->GetComponent(1, 0) == -2e6);
  CHECK(s->GetComponent(1, 1) == -1e4);
  CHECK(s->GetComponent(1, 3) == -1e4);
  CHECK(s->GetComponent(1, 4) == 4e5);
  CHECK(s->GetComponent(1, 8) == 6.0);
  CHECK(s->GetComponent(1, 2) == 0.0);
  CHECK(g->GetCellData()->GetArray("material_angle")->GetTuple1(1) == angle[1]);
  CHECK(g->GetCellData()->GetArray("stress_2x2")->GetNumberOfComponents() == 4);
  fs::remove_all(dir);
}

TEST_CASE("the .pvd series lists every output with its time; resume drops later outputs") {
  const fs::path dir = fresh_dir("pvd");
  fs::create_directories(dir / "vtk");
  PvdSeries series(dir / "particles.pvd");
  const std::vector<double> x{0.0}, y{0.0}, r{1e-3};
  const double times[] = {0.0, 1e-4, 2.0000000000000001e-4};
  for (int i = 0; i < 3; ++i) {
    VtkArrays a;
    a.add_scalars("radius", r);
    const fs::path f = dir / "vtk" / numbered_file_name("particles", i, "vtp");
    write_points_vtp(f, x, y, a, times[i]);
    series.add(times[i], f);
    // After every output the .pvd on disk lists exactly the outputs so far.
    CHECK(PvdSeries::read(dir / "particles.pvd").size() == static_cast<std::size_t>(i + 1));
  }
  const auto entries = PvdSeries::read(dir / "particles.pvd");
  REQUIRE(entries.size() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(entries[static_cast<std::size_t>(i)].time == times[i]); // %.17g: exact
    const fs::path data = dir / entries[static_cast<std::size_t>(i)].file;
    CHECK(time_value(read_vtp(data)) == times[i]); // .pvd time matches the file's TimeValue
  }
  CHECK(entries[1].file == "vtk/particles_000001.vtp");

  PvdSeries resumed = PvdSeries::resume(dir / "particles.pvd", 1e-4);
  CHECK(resumed.entries().size() == 2);
  CHECK(PvdSeries::resume(dir / "none.pvd", 1.0).entries().empty());
  std::ofstream(dir / "bad.pvd") << "<html></html>";
  CHECK_THROWS_WITH_AS(PvdSeries::read(dir / "bad.pvd"), doctest::Contains("not a .pvd"),
                       std::runtime_error);
  std::ofstream(dir / "broken.pvd") << "<VTKFile type=\"Collection\"><Coll";
  CHECK_THROWS_AS(PvdSeries::read(dir / "broken.pvd"), std::runtime_error);
  fs::remove_all(dir);
}

TEST_CASE("bad arrays are errors that name the array") {
  const fs::path dir = fresh_dir("errors");
  const std::vector<double> x{0, 1}, y{0, 1}, three{1, 2, 3};
  VtkArrays a;
  a.add_scalars("radius", three);
  CHECK_THROWS_WITH_AS(write_points_vtp(dir / "a.vtp", x, y, a, 0.0),
                       doctest::Contains("point array 'radius' has 3 tuples, expected 2"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(a.add_scalars("radius", three), doctest::Contains("added twice"),
                       std::invalid_argument);
  CHECK_THROWS_AS(a.add_vectors("v", x, three), std::invalid_argument);
  CHECK_THROWS_AS(a.add_components("t", three, 2), std::invalid_argument);
  VtkArrays b;
  b.set_active_scalars("missing");
  CHECK_THROWS_WITH_AS(write_points_vtp(dir / "b.vtp", x, y, b, 0.0),
                       doctest::Contains("active array 'missing'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      write_points_vtp(dir / "c.vtp", x, y, VtkArrays{}, std::numeric_limits<double>::quiet_NaN()),
      doctest::Contains("TimeValue is not finite"), std::invalid_argument);
  const std::vector<std::int64_t> bad_quad{0, 1, 2, 7};
  CHECK_THROWS_WITH_AS(write_quad_grid_vtu(dir / "g.vtu", three, three, bad_quad, {}, {}, 0.0),
                       doctest::Contains("quad 0 refers to node 7 of 3"), std::invalid_argument);
  CHECK(fs::is_empty(dir)); // nothing half-written
  CHECK(numbered_file_name("cracks", 42, "vtp") == "cracks_000042.vtp");
  fs::remove_all(dir);
}

TEST_CASE("a process killed while writing .vtp and .pvd leaves both readable") {
  const fs::path dir = fresh_dir("kill");
  const fs::path vtp = dir / "particles.vtp";
  const std::size_t n_small = 10, n_large = 50000;
  auto write_one = [&](std::size_t n, double time) {
    std::vector<double> x(n, 1.0), y(n, 2.0), r(n, 3.0);
    VtkArrays a;
    a.add_scalars("radius", r);
    write_points_vtp(vtp, x, y, a, time);
  };
  write_one(n_small, 0.0);
  PvdSeries series(dir / "particles.pvd");
  series.add(0.0, vtp);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // Rewrites both files as fast as it can until killed; one large file takes a few ms.
    for (int i = 1;; ++i) {
      write_one(i % 2 ? n_large : n_small, static_cast<double>(i));
      series.add(static_cast<double>(i), vtp);
    }
  }
  // Wait until the child has rewritten both files a few times, then kill it at an arbitrary moment
  // (a large file takes ~40 ms, so 37 ms later it is most likely inside a write).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto e = PvdSeries::read(dir / "particles.pvd");
    if (!e.empty() && e.back().time >= 4.0)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(37));
  ::kill(child, SIGKILL);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));
  auto poly = read_vtp(vtp);
  const vtkIdType n = poly->GetNumberOfPoints();
  CHECK((n == static_cast<vtkIdType>(n_small) || n == static_cast<vtkIdType>(n_large)));
  REQUIRE(poly->GetPointData()->GetArray("radius") != nullptr);
  CHECK(poly->GetPointData()->GetArray("radius")->GetNumberOfTuples() == n);
  const double t = time_value(poly);
  CHECK((static_cast<vtkIdType>(t) % 2 == 1) == (n == static_cast<vtkIdType>(n_large)));
  const auto entries = PvdSeries::read(dir / "particles.pvd");
  REQUIRE(!entries.empty());
  MESSAGE("rewrites before the kill: " << entries.back().time << " (.vtp at time " << t << ")");
  CHECK(entries.back().time >= t - 1.0); // the .pvd is rewritten right after each data file
  fs::remove_all(dir);
}
