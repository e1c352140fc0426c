#pragma once
// VTK XML writers for ParaView (issue 7 "VTK for ParaView"): binary, zlib-compressed .vtp/.vtu
// files and .pvd time series. These are generic — arrays in, file out; the adapters that fill the
// arrays from particles, contacts, cracks, walls and the grid live next to their libraries' data
// (dem_vtk.cpp, ...). Array names are public API and are listed in docs/output.md.
//
// Every file is written through write_file_atomically (temp + fsync + rename), so a run killed
// during output leaves the previous file complete, and carries a one-tuple field-data array
// `TimeValue` [s] that ParaView uses as the time of the data set.
//
// 2D data: points get z = 0; 2-component vectors are stored with 3 components (z = 0) because
// ParaView's Glyph and Warp filters expect 3; 2D stress tensors are stored as full symmetric 3x3
// (9 components, row major: xx xy xz yx yy yz zx zy zz) which ParaView recognises as a tensor.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stratum::driver {

/// Named per-point or per-cell arrays for one VTK data set. Every array must have the tuple count
/// of the data set it is written with (checked at write time, error names the array).
class VtkArrays {
public:
  /// One double per tuple.
  void add_scalars(std::string name, std::span<const double> values);
  /// A vector per tuple from structure-of-arrays components; z empty means 0 (2D).
  void add_vectors(std::string name, std::span<const double> x, std::span<const double> y,
                   std::span<const double> z = {});
  /// A symmetric 2D stress/strain tensor per tuple, stored as 3x3 (9 components); szz empty = 0.
  void add_symmetric_tensors_2d(std::string name, std::span<const double> xx,
                                std::span<const double> yy, std::span<const double> xy,
                                std::span<const double> zz = {});
  /// n_components doubles per tuple, interleaved (e.g. 4 for a 2x2 tensor xx xy yx yy).
  void add_components(std::string name, std::span<const double> interleaved, int n_components);
  /// Integer scalars (ids, counts, steps). Stored as Int64 / Int32 / UInt8 arrays.
  void add_ints(std::string name, std::span<const std::int64_t> values);
  void add_ints(std::string name, std::span<const std::int32_t> values);
  void add_codes(std::string name, std::span<const std::uint8_t> values);
  /// The array ParaView colours by and glyphs scale by by default (e.g. `radius`).
  void set_active_scalars(std::string name) { active_scalars_ = std::move(name); }
  void set_active_vectors(std::string name) { active_vectors_ = std::move(name); }

  struct Array {
    enum class Kind { float64, int64, int32, uint8 } kind = Kind::float64;
    std::string name;
    int n_components = 1;
    std::vector<double> f64;
    std::vector<std::int64_t> i64;
    std::vector<std::int32_t> i32;
    std::vector<std::uint8_t> u8;
    std::size_t n_tuples() const;
  };
  const std::vector<Array>& arrays() const { return arrays_; }
  const std::string& active_scalars() const { return active_scalars_; }
  const std::string& active_vectors() const { return active_vectors_; }
  bool empty() const { return arrays_.empty(); }

private:
  Array& add(std::string name, Array::Kind kind, int n_components);
  std::vector<Array> arrays_;
  std::string active_scalars_;
  std::string active_vectors_;
};

/// A point set (.vtp, one vertex cell per point): particles, interface nodes.
void write_points_vtp(const std::filesystem::path& file, std::span<const double> x,
                      std::span<const double> y, const VtkArrays& point_data, double time);

/// Independent line segments (.vtp, one line cell per segment, two own points each): contacts
/// between centres, cracks, walls. `cell_data` has one tuple per segment.
void write_segments_vtp(const std::filesystem::path& file, std::span<const double> x0,
                        std::span<const double> y0, std::span<const double> x1,
                        std::span<const double> y1, const VtkArrays& cell_data, double time);

/// Lines between shared points (.vtp): `lines` holds 2 point indices per line cell. Point data
/// has one tuple per point, cell data one per line (the coupling interface: nodes and segments).
void write_lines_vtp(const std::filesystem::path& file, std::span<const double> x,
                     std::span<const double> y, std::span<const std::int64_t> lines,
                     const VtkArrays& point_data, const VtkArrays& cell_data, double time);

/// An unstructured quadrilateral grid (.vtu, VTK_QUAD cells): `quads` holds 4 node indices per cell
/// in counter-clockwise order.
void write_quad_grid_vtu(const std::filesystem::path& file, std::span<const double> node_x,
                         std::span<const double> node_y, std::span<const std::int64_t> quads,
                         const VtkArrays& point_data, const VtkArrays& cell_data, double time);

/// "stem_000012.ext": zero-padded so files sort by output index.
std::string numbered_file_name(std::string_view stem, std::int64_t index, std::string_view ext);

/// A ParaView .pvd collection (time series). add() appends an entry and rewrites the .pvd
/// atomically, so after every output the .pvd is complete and lists only files that exist.
class PvdSeries {
public:
  struct Entry {
    double time = 0.0;
    std::string file; ///< relative to the .pvd's directory
  };
  /// A new, empty series at `pvd_file` (nothing is written until the first add()).
  explicit PvdSeries(std::filesystem::path pvd_file);
  /// Continues an existing series after a restart: keeps the entries with time <= up_to_time
  /// (outputs written after the checkpoint are dropped, they will be rewritten). A missing file is
  /// an empty series; a file that is not a .pvd is an error.
  static PvdSeries resume(std::filesystem::path pvd_file, double up_to_time);
  /// Appends (time, data_file) and rewrites the .pvd. `data_file` is a path as written (absolute or
  /// relative to the working directory); it is stored relative to the .pvd directory.
  void add(double time, const std::filesystem::path& data_file);
  const std::vector<Entry>& entries() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }
  /// The entries of a .pvd file (VTK's XML parser). Throws std::runtime_error when unreadable.
  static std::vector<Entry> read(const std::filesystem::path& pvd_file);

private:
  void rewrite() const;
  std::filesystem::path path_;
  std::vector<Entry> entries_;
};

} // namespace stratum::driver
