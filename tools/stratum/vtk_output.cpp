// VTK XML writers (see vtk_output.hpp). Appended raw binary, zlib-compressed: the smallest and
// fastest form the XML readers (and ParaView) accept.
#include "vtk_output.hpp"

#include "atomic_file.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkXMLWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>

namespace stratum::driver {

// ------------------------------------------------------------------------------------ VtkArrays

std::size_t VtkArrays::Array::n_tuples() const {
  const auto nc = static_cast<std::size_t>(n_components);
  switch (kind) {
  case Kind::float64:
    return f64.size() / nc;
  case Kind::int64:
    return i64.size() / nc;
  case Kind::int32:
    return i32.size() / nc;
  case Kind::uint8:
    return u8.size() / nc;
  }
  return 0;
}

VtkArrays::Array& VtkArrays::add(std::string name, Array::Kind kind, int n_components) {
  if (name.empty())
    throw std::invalid_argument("VTK output: an array needs a name");
  for (const auto& a : arrays_) {
    if (a.name == name)
      throw std::invalid_argument("VTK output: array '" + name + "' added twice");
  }
  Array a;
  a.name = std::move(name);
  a.kind = kind;
  a.n_components = n_components;
  arrays_.push_back(std::move(a));
  return arrays_.back();
}

void VtkArrays::add_scalars(std::string name, std::span<const double> values) {
  add(std::move(name), Array::Kind::float64, 1).f64.assign(values.begin(), values.end());
}

void VtkArrays::add_vectors(std::string name, std::span<const double> x, std::span<const double> y,
                            std::span<const double> z) {
  if (y.size() != x.size() || (!z.empty() && z.size() != x.size()))
    throw std::invalid_argument("VTK output: vector array '" + name +
                                "' has components of different lengths");
  auto& a = add(std::move(name), Array::Kind::float64, 3);
  a.f64.resize(3 * x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    a.f64[3 * i] = x[i];
    a.f64[3 * i + 1] = y[i];
    a.f64[3 * i + 2] = z.empty() ? 0.0 : z[i];
  }
}

void VtkArrays::add_symmetric_tensors_2d(std::string name, std::span<const double> xx,
                                         std::span<const double> yy, std::span<const double> xy,
                                         std::span<const double> zz) {
  const std::size_t n = xx.size();
  if (yy.size() != n || xy.size() != n || (!zz.empty() && zz.size() != n))
    throw std::invalid_argument("VTK output: tensor array '" + name +
                                "' has components of different lengths");
  auto& a = add(std::move(name), Array::Kind::float64, 9);
  a.f64.assign(9 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    double* t = &a.f64[9 * i];
    t[0] = xx[i];
    t[1] = xy[i];
    t[3] = xy[i];
    t[4] = yy[i];
    t[8] = zz.empty() ? 0.0 : zz[i];
  }
}

void VtkArrays::add_components(std::string name, std::span<const double> interleaved,
                               int n_components) {
  if (n_components < 1 || interleaved.size() % static_cast<std::size_t>(n_components) != 0)
    throw std::invalid_argument("VTK output: array '" + name + "' has " +
                                std::to_string(interleaved.size()) + " values, not a multiple of " +
                                std::to_string(n_components));
  add(std::move(name), Array::Kind::float64, n_components)
      .f64.assign(interleaved.begin(), interleaved.end());
}

void VtkArrays::add_ints(std::string name, std::span<const std::int64_t> values) {
  add(std::move(name), Array::Kind::int64, 1).i64.assign(values.begin(), values.end());
}

void VtkArrays::add_ints(std::string name, std::span<const std::int32_t> values) {
  add(std::move(name), Array::Kind::int32, 1).i32.assign(values.begin(), values.end());
}

void VtkArrays::add_codes(std::string name, std::span<const std::uint8_t> values) {
  add(std::move(name), Array::Kind::uint8, 1).u8.assign(values.begin(), values.end());
}

// ------------------------------------------------------------------------------------ writers

namespace {

template <typename VtkArray, typename T>
vtkSmartPointer<vtkDataArray> make_array(const std::string& name, int nc, const std::vector<T>& v) {
  auto arr = vtkSmartPointer<VtkArray>::New();
  arr->SetName(name.c_str());
  arr->SetNumberOfComponents(nc);
  arr->SetNumberOfTuples(static_cast<vtkIdType>(v.size() / static_cast<std::size_t>(nc)));
  if (!v.empty())
    std::memcpy(arr->GetPointer(0), v.data(), v.size() * sizeof(T));
  return arr;
}

void attach(vtkDataSetAttributes* target, const VtkArrays& arrays, std::size_t n_tuples,
            const std::filesystem::path& file, const char* what) {
  for (const auto& a : arrays.arrays()) {
    if (a.n_tuples() != n_tuples)
      throw std::invalid_argument("VTK output " + file.string() + ": " + what + " array '" +
                                  a.name + "' has " + std::to_string(a.n_tuples()) +
                                  " tuples, expected " + std::to_string(n_tuples));
    vtkSmartPointer<vtkDataArray> arr;
    using K = VtkArrays::Array::Kind;
    switch (a.kind) {
    case K::float64:
      arr = make_array<vtkDoubleArray>(a.name, a.n_components, a.f64);
      break;
    case K::int64:
      arr = make_array<vtkTypeInt64Array>(a.name, a.n_components, a.i64);
      break;
    case K::int32:
      arr = make_array<vtkIntArray>(a.name, a.n_components, a.i32);
      break;
    case K::uint8:
      arr = make_array<vtkUnsignedCharArray>(a.name, a.n_components, a.u8);
      break;
    }
    target->AddArray(arr);
  }
  auto find = [&](const std::string& name) {
    for (const auto& a : arrays.arrays())
      if (a.name == name)
        return;
    throw std::invalid_argument("VTK output " + file.string() + ": active array '" + name +
                                "' was not added");
  };
  if (!arrays.active_scalars().empty()) {
    find(arrays.active_scalars());
    target->SetActiveScalars(arrays.active_scalars().c_str());
  }
  if (!arrays.active_vectors().empty()) {
    find(arrays.active_vectors());
    target->SetActiveVectors(arrays.active_vectors().c_str());
  }
}

void add_time(vtkDataObject* data, double time, const std::filesystem::path& file) {
  if (!std::isfinite(time))
    throw std::invalid_argument("VTK output " + file.string() + ": TimeValue is not finite");
  vtkNew<vtkDoubleArray> tv;
  tv->SetName("TimeValue");
  tv->SetNumberOfTuples(1);
  tv->SetValue(0, time);
  data->GetFieldData()->AddArray(tv);
}

void configure(vtkXMLWriter* w) {
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();
  w->SetCompressorTypeToZLib();
}

template <typename Writer> void write_data(const std::filesystem::path& file, vtkDataObject* data) {
  write_file_atomically(file, [&](const std::filesystem::path& temp) {
    vtkNew<Writer> w;
    w->SetFileName(temp.c_str());
    w->SetInputData(data);
    configure(w);
    if (w->Write() != 1)
      throw std::runtime_error("VTK output: cannot write " + file.string() +
                               " (VTK writer failed; disk full or directory not writable?)");
  });
}

void check_same(std::size_t a, std::size_t b, const std::filesystem::path& file, const char* what) {
  if (a != b)
    throw std::invalid_argument("VTK output " + file.string() + ": " + what + " lengths differ (" +
                                std::to_string(a) + " vs " + std::to_string(b) + ")");
}

} // namespace

void write_points_vtp(const std::filesystem::path& file, std::span<const double> x,
                      std::span<const double> y, const VtkArrays& point_data, double time) {
  check_same(x.size(), y.size(), file, "x and y");
  const auto n = static_cast<vtkIdType>(x.size());
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n);
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(n, n);
  for (vtkIdType i = 0; i < n; ++i) {
    pts->SetPoint(i, x[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(i)], 0.0);
    verts->InsertNextCell(1, &i);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetVerts(verts);
  attach(poly->GetPointData(), point_data, x.size(), file, "point");
  add_time(poly, time, file);
  write_data<vtkXMLPolyDataWriter>(file, poly);
}

void write_segments_vtp(const std::filesystem::path& file, std::span<const double> x0,
                        std::span<const double> y0, std::span<const double> x1,
                        std::span<const double> y1, const VtkArrays& cell_data, double time) {
  check_same(x0.size(), y0.size(), file, "x0 and y0");
  check_same(x0.size(), x1.size(), file, "x0 and x1");
  check_same(x0.size(), y1.size(), file, "x0 and y1");
  const auto n = static_cast<vtkIdType>(x0.size());
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(2 * n);
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(n, 2 * n);
  for (vtkIdType i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    pts->SetPoint(2 * i, x0[s], y0[s], 0.0);
    pts->SetPoint(2 * i + 1, x1[s], y1[s], 0.0);
    const vtkIdType ids[2] = {2 * i, 2 * i + 1};
    lines->InsertNextCell(2, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetLines(lines);
  attach(poly->GetCellData(), cell_data, x0.size(), file, "cell");
  add_time(poly, time, file);
  write_data<vtkXMLPolyDataWriter>(file, poly);
}

void write_lines_vtp(const std::filesystem::path& file, std::span<const double> x,
                     std::span<const double> y, std::span<const std::int64_t> lines,
                     const VtkArrays& point_data, const VtkArrays& cell_data, double time) {
  check_same(x.size(), y.size(), file, "x and y");
  if (lines.size() % 2 != 0)
    throw std::invalid_argument("VTK output " + file.string() + ": line connectivity has " +
                                std::to_string(lines.size()) + " entries, not a multiple of 2");
  const auto n_points = static_cast<vtkIdType>(x.size());
  const auto n_lines = static_cast<vtkIdType>(lines.size() / 2);
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n_points);
  for (vtkIdType i = 0; i < n_points; ++i)
    pts->SetPoint(i, x[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(i)], 0.0);
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(n_lines, 2 * n_lines);
  for (vtkIdType c = 0; c < n_lines; ++c) {
    vtkIdType ids[2];
    for (int k = 0; k < 2; ++k) {
      const std::int64_t id = lines[static_cast<std::size_t>(2 * c + k)];
      if (id < 0 || id >= n_points)
        throw std::invalid_argument("VTK output " + file.string() + ": line " + std::to_string(c) +
                                    " refers to point " + std::to_string(id) + " of " +
                                    std::to_string(n_points));
      ids[k] = static_cast<vtkIdType>(id);
    }
    cells->InsertNextCell(2, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetLines(cells);
  attach(poly->GetPointData(), point_data, x.size(), file, "point");
  attach(poly->GetCellData(), cell_data, static_cast<std::size_t>(n_lines), file, "cell");
  add_time(poly, time, file);
  write_data<vtkXMLPolyDataWriter>(file, poly);
}

void write_quad_grid_vtu(const std::filesystem::path& file, std::span<const double> node_x,
                         std::span<const double> node_y, std::span<const std::int64_t> quads,
                         const VtkArrays& point_data, const VtkArrays& cell_data, double time) {
  check_same(node_x.size(), node_y.size(), file, "node_x and node_y");
  if (quads.size() % 4 != 0)
    throw std::invalid_argument("VTK output " + file.string() + ": quad connectivity has " +
                                std::to_string(quads.size()) + " entries, not a multiple of 4");
  const auto n_nodes = static_cast<vtkIdType>(node_x.size());
  const auto n_cells = static_cast<vtkIdType>(quads.size() / 4);
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n_nodes);
  for (vtkIdType i = 0; i < n_nodes; ++i)
    pts->SetPoint(i, node_x[static_cast<std::size_t>(i)], node_y[static_cast<std::size_t>(i)], 0.0);
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(n_cells, 4 * n_cells);
  for (vtkIdType c = 0; c < n_cells; ++c) {
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) {
      const std::int64_t id = quads[static_cast<std::size_t>(4 * c + k)];
      if (id < 0 || id >= n_nodes)
        throw std::invalid_argument("VTK output " + file.string() + ": quad " + std::to_string(c) +
                                    " refers to node " + std::to_string(id) + " of " +
                                    std::to_string(n_nodes));
      ids[k] = static_cast<vtkIdType>(id);
    }
    cells->InsertNextCell(4, ids);
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(pts);
  grid->SetCells(VTK_QUAD, cells);
  attach(grid->GetPointData(), point_data, node_x.size(), file, "point");
  attach(grid->GetCellData(), cell_data, static_cast<std::size_t>(n_cells), file, "cell");
  add_time(grid, time, file);
  write_data<vtkXMLUnstructuredGridWriter>(file, grid);
}

std::string numbered_file_name(std::string_view stem, std::int64_t index, std::string_view ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%06lld", static_cast<long long>(index));
  std::string name(stem);
  name += buf;
  if (!ext.empty() && ext.front() != '.')
    name += '.';
  name += ext;
  return name;
}

// ------------------------------------------------------------------------------------ PvdSeries

PvdSeries::PvdSeries(std::filesystem::path pvd_file) : path_(std::move(pvd_file)) {}

PvdSeries PvdSeries::resume(std::filesystem::path pvd_file, double up_to_time) {
  PvdSeries s(std::move(pvd_file));
  std::error_code ec;
  if (!std::filesystem::exists(s.path_, ec))
    return s;
  for (auto& e : read(s.path_)) {
    if (e.time <= up_to_time)
      s.entries_.push_back(std::move(e));
  }
  return s;
}

void PvdSeries::add(double time, const std::filesystem::path& data_file) {
  if (!std::isfinite(time))
    throw std::invalid_argument("PVD series " + path_.string() + ": time is not finite");
  const auto dir = std::filesystem::absolute(path_).parent_path();
  auto rel = std::filesystem::absolute(data_file).lexically_normal().lexically_relative(dir);
  if (rel.empty())
    rel = data_file;
  entries_.push_back({time, rel.generic_string()});
  rewrite();
}

namespace {
std::string xml_attr(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += c;
    }
  }
  return out;
}
} // namespace

void PvdSeries::rewrite() const {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
     << "  <Collection>\n";
  char buf[40];
  for (const auto& e : entries_) {
    // %.17g: the time must match the TimeValue inside the file exactly.
    std::snprintf(buf, sizeof buf, "%.17g", e.time);
    os << "    <DataSet timestep=\"" << buf << "\" group=\"\" part=\"0\" file=\""
       << xml_attr(e.file) << "\"/>\n";
  }
  os << "  </Collection>\n</VTKFile>\n";
  write_file_atomically(path_, os.str());
}

std::vector<PvdSeries::Entry> PvdSeries::read(const std::filesystem::path& pvd_file) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(pvd_file.c_str());
  // The parser logs its own error to stderr; we throw a clearer one instead.
  const int warnings = vtkObject::GetGlobalWarningDisplay();
  vtkObject::GlobalWarningDisplayOff();
  const int parsed = parser->Parse();
  vtkObject::SetGlobalWarningDisplay(warnings);
  if (parsed != 1 || !parser->GetRootElement())
    throw std::runtime_error(pvd_file.string() + ": not a readable .pvd (XML parse failed)");
  vtkXMLDataElement* root = parser->GetRootElement();
  const char* type = root->GetAttribute("type");
  if (std::strcmp(root->GetName(), "VTKFile") != 0 || !type || std::strcmp(type, "Collection") != 0)
    throw std::runtime_error(pvd_file.string() + ": not a .pvd (no VTKFile of type Collection)");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  if (!coll)
    throw std::runtime_error(pvd_file.string() + ": .pvd without a Collection element");
  std::vector<Entry> out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = coll->GetNestedElement(i);
    if (std::strcmp(e->GetName(), "DataSet") != 0)
      continue;
    const char* ts = e->GetAttribute("timestep");
    const char* f = e->GetAttribute("file");
    if (!ts || !f)
      throw std::runtime_error(pvd_file.string() + ": DataSet " + std::to_string(i) +
                               " lacks timestep or file");
    char* end = nullptr;
    const double t = std::strtod(ts, &end);
    if (end == ts)
      throw std::runtime_error(pvd_file.string() + ": DataSet " + std::to_string(i) +
                               " has timestep '" + ts + "', not a number");
    out.push_back({t, f});
  }
  return out;
}

} // namespace stratum::driver
