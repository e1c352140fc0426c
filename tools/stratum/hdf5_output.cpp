// HDF5 results files and checkpoints (see hdf5_output.hpp).
#include "hdf5_output.hpp"

#include "atomic_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>

namespace stratum::driver {

namespace {

static_assert(sizeof(hid_t) == sizeof(std::int64_t), "hid_t is stored as int64 in Hdf5Reader");

// HDF5 prints its error stack to stderr by default; we report our own clear messages instead.
class SilenceHdf5Errors {
public:
  SilenceHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~SilenceHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  SilenceHdf5Errors(const SilenceHdf5Errors&) = delete;
  SilenceHdf5Errors& operator=(const SilenceHdf5Errors&) = delete;

private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0)
      closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

private:
  hid_t id_;
  Closer closer_;
};

void check(herr_t status, const std::string& what) {
  if (status < 0)
    throw Hdf5Error(what);
}

hid_t link_creation_with_parents() {
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  return lcpl;
}

void write_dataset(hid_t parent, const std::string& name, hid_t mem_type, const void* data,
                   std::vector<hsize_t> dims, const std::string& file) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle lcpl(link_creation_with_parents(), H5Pclose);
  Handle ds(
      H5Dcreate2(parent, name.c_str(), mem_type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!ds.ok())
    throw Hdf5Error(file + ": cannot create dataset '" + name + "'");
  hsize_t n = 1;
  for (auto d : dims)
    n *= d;
  if (n > 0)
    check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
          file + ": cannot write dataset '" + name + "'");
}

Handle string_type(std::size_t length) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  // Fixed length with a terminating NUL: readable by h5py and h5dump; length 0 is not allowed.
  H5Tset_size(t.get(), length + 1);
  H5Tset_strpad(t.get(), H5T_STR_NULLTERM);
  return t;
}

void write_string_attribute(hid_t obj, const std::string& name, const std::string& value,
                            const std::string& file) {
  Handle type = string_type(value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  if (!attr.ok())
    throw Hdf5Error(file + ": cannot create attribute '" + name + "'");
  check(H5Awrite(attr.get(), type.get(), value.c_str()),
        file + ": cannot write attribute '" + name + "'");
}

template <typename T>
void write_scalar_attribute(hid_t obj, const std::string& name, hid_t type, T value,
                            const std::string& file) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok())
    throw Hdf5Error(file + ": cannot create attribute '" + name + "'");
  check(H5Awrite(attr.get(), type, &value), file + ": cannot write attribute '" + name + "'");
}

void write_string_dataset(hid_t parent, const std::string& name, const std::string& value,
                          const std::string& file) {
  Handle type = string_type(value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle lcpl(link_creation_with_parents(), H5Pclose);
  Handle ds(H5Dcreate2(parent, name.c_str(), type.get(), space.get(), lcpl.get(), H5P_DEFAULT,
                       H5P_DEFAULT),
            H5Dclose);
  if (!ds.ok())
    throw Hdf5Error(file + ": cannot create dataset '" + name + "'");
  check(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.c_str()),
        file + ": cannot write dataset '" + name + "'");
}

void validate_name(const std::string& name, const char* what) {
  bool ok = !name.empty() && name.front() != '/' && name.back() != '/' &&
            name.find("//") == std::string::npos && name.find('.') != 0;
  if (!ok)
    throw std::invalid_argument(std::string(what) + " name '" + name +
                                "' is not a relative HDF5 path (a/b/c)");
}

// FNV-1a 64: small, stable across platforms, enough to detect accidental damage (not an attack).
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ULL;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ULL;
    }
  }
  void add(const std::string& s) {
    const std::uint64_t n = s.size();
    add(&n, sizeof n);
    add(s.data(), s.size());
  }
};

// The size of the file that holds an object [bytes] (0 when unknown). Damaged metadata can claim
// any size; no dataset or string of ours is larger than its file (contiguous, uncompressed), so a
// larger claim is corruption, reported before it becomes a huge allocation (issue 9).
hsize_t file_size_of(hid_t obj) {
  Handle f(H5Iget_file_id(obj), H5Fclose);
  hsize_t size = 0;
  if (f.ok() && H5Fget_filesize(f.get(), &size) < 0)
    size = 0;
  return size;
}

std::string read_string_from(hid_t obj, bool is_attribute, const std::string& what) {
  Handle type(is_attribute ? H5Aget_type(obj) : H5Dget_type(obj), H5Tclose);
  if (!type.ok() || H5Tget_class(type.get()) != H5T_STRING)
    throw Hdf5Error(what + " is not a string");
  // One string: a damaged dataspace claiming several would make the read overrun the buffer.
  Handle space(is_attribute ? H5Aget_space(obj) : H5Dget_space(obj), H5Sclose);
  if (!space.ok() || H5Sget_simple_extent_npoints(space.get()) != 1)
    throw Hdf5Error(what + " is not a single string (corrupt)");
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    char* p = nullptr;
    herr_t st = is_attribute ? H5Aread(obj, mem.get(), &p)
                             : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p);
    if (st < 0)
      throw Hdf5Error(what + ": cannot read the string");
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0 || size > file_size_of(obj))
    throw Hdf5Error(what + ": a string of " + std::to_string(size) +
                    " bytes cannot be in this file (corrupt)");
  std::string buf(size, '\0');
  herr_t st = is_attribute ? H5Aread(obj, type.get(), buf.data())
                           : H5Dread(obj, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
  if (st < 0)
    throw Hdf5Error(what + ": cannot read the string");
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

} // namespace

// ------------------------------------------------------------------------------------ ResultsFile

ResultsFile::ResultsFile(std::filesystem::path path) : path_(std::move(path)) {}

const std::vector<double>& ResultsFile::history(const std::string& column) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == column)
      return history_[i];
  throw std::out_of_range("ResultsFile: no history column '" + column + "'");
}

void ResultsFile::set_meta(std::string resolved_case_toml, std::uint64_t seed) {
  resolved_case_ = std::move(resolved_case_toml);
  seed_ = seed;
}

void ResultsFile::define_history(std::vector<Column> columns) {
  if (n_rows_ > 0 || !columns_.empty()) {
    // After resume() the same columns may be defined again (the scenario's normal start-up).
    bool same = columns.size() == columns_.size();
    for (std::size_t i = 0; same && i < columns.size(); ++i)
      same = columns[i].name == columns_[i].name && columns[i].unit == columns_[i].unit;
    if (same)
      return;
    if (n_rows_ > 0)
      throw std::logic_error("ResultsFile " + path_.string() +
                             ": history columns differ from those of the rows already stored");
  }
  for (std::size_t i = 0; i < columns.size(); ++i) {
    validate_name(columns[i].name, "history column");
    for (std::size_t j = 0; j < i; ++j)
      if (columns[j].name == columns[i].name)
        throw std::invalid_argument("ResultsFile: history column '" + columns[i].name +
                                    "' defined twice");
  }
  columns_ = std::move(columns);
  history_.assign(columns_.size(), {});
}

void ResultsFile::append_history(std::span<const double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("ResultsFile: history row has " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  for (std::size_t i = 0; i < row.size(); ++i)
    history_[i].push_back(row[i]);
  ++n_rows_;
}

void ResultsFile::set_final(const std::string& name, std::span<const double> values,
                            std::string unit, int n_components) {
  validate_name(name, "final-state field");
  if (n_components < 1 || values.size() % static_cast<std::size_t>(n_components) != 0)
    throw std::invalid_argument("ResultsFile: field '" + name + "' has " +
                                std::to_string(values.size()) + " values, not a multiple of " +
                                std::to_string(n_components));
  Field f;
  f.f64.assign(values.begin(), values.end());
  f.n_components = n_components;
  f.unit = std::move(unit);
  final_[name] = std::move(f);
}

void ResultsFile::set_final(const std::string& name, std::span<const std::int64_t> values,
                            std::string unit) {
  validate_name(name, "final-state field");
  Field f;
  f.i64.assign(values.begin(), values.end());
  f.is_int = true;
  f.unit = std::move(unit);
  final_[name] = std::move(f);
}

void ResultsFile::write() const {
  const std::string file = path_.string();
  write_file_atomically(path_, [&](const std::filesystem::path& temp) {
    SilenceHdf5Errors quiet;
    Handle f(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!f.ok())
      throw Hdf5Error(file + ": cannot create the HDF5 file");
    {
      Handle meta(H5Gcreate2(f.get(), "meta", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      write_string_attribute(meta.get(), "format", std::string(format_tag), file);
      write_scalar_attribute(meta.get(), "format_version", H5T_NATIVE_INT64, format_version, file);
      write_string_attribute(meta.get(), "code_version", code_version(), file);
      write_scalar_attribute(meta.get(), "seed", H5T_NATIVE_UINT64, seed_, file);
      write_string_dataset(meta.get(), "resolved_case", resolved_case_, file);
    }
    {
      Handle hist(H5Gcreate2(f.get(), "history", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      std::string joined;
      for (std::size_t i = 0; i < columns_.size(); ++i)
        joined += (i ? "\n" : "") + columns_[i].name;
      write_string_attribute(hist.get(), "columns", joined, file);
      for (std::size_t i = 0; i < columns_.size(); ++i) {
        write_dataset(hist.get(), columns_[i].name, H5T_NATIVE_DOUBLE, history_[i].data(),
                      {history_[i].size()}, file);
        Handle ds(H5Dopen2(hist.get(), columns_[i].name.c_str(), H5P_DEFAULT), H5Dclose);
        write_string_attribute(ds.get(), "unit", columns_[i].unit, file);
      }
    }
    {
      Handle fin(H5Gcreate2(f.get(), "final", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      for (const auto& [name, field] : final_) {
        if (field.is_int) {
          write_dataset(fin.get(), name, H5T_NATIVE_INT64, field.i64.data(), {field.i64.size()},
                        file);
        } else if (field.n_components == 1) {
          write_dataset(fin.get(), name, H5T_NATIVE_DOUBLE, field.f64.data(), {field.f64.size()},
                        file);
        } else {
          const auto nc = static_cast<hsize_t>(field.n_components);
          write_dataset(fin.get(), name, H5T_NATIVE_DOUBLE, field.f64.data(),
                        {field.f64.size() / nc, nc}, file);
        }
        Handle ds(H5Dopen2(fin.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
        write_string_attribute(ds.get(), "unit", field.unit, file);
      }
    }
    check(H5Fflush(f.get(), H5F_SCOPE_GLOBAL), file + ": cannot flush the HDF5 file");
  });
}

ResultsFile ResultsFile::resume(const std::filesystem::path& path, double max_step) {
  ResultsFile rf(path);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return rf;
  const std::string name = path.string();
  Hdf5Reader r(path);
  if (!r.has_attribute("/meta", "format") || r.string_attribute("/meta", "format") != format_tag)
    throw Hdf5Error(name + ": not a Stratum results file (no /meta format 'stratum-results')");
  if (r.int_attribute("/meta", "format_version") != format_version)
    throw Hdf5Error(name + ": results format version " +
                    std::to_string(r.int_attribute("/meta", "format_version")) +
                    ", this build writes version " + std::to_string(format_version));
  rf.resolved_case_ = r.string_dataset("/meta/resolved_case");
  rf.seed_ = static_cast<std::uint64_t>(r.int_attribute("/meta", "seed"));
  // The column order (the order of the rows' values) is kept in the /history attribute `columns`,
  // since HDF5 lists datasets in name order.
  std::vector<Column> columns;
  std::vector<std::vector<double>> values;
  if (r.has("/history")) {
    std::vector<std::string> names;
    const std::string joined = r.string_attribute("/history", "columns");
    std::size_t start = 0;
    while (start < joined.size()) {
      std::size_t end = joined.find('\n', start);
      if (end == std::string::npos)
        end = joined.size();
      names.push_back(joined.substr(start, end - start));
      start = end + 1;
    }
    for (const auto& n : names) {
      const std::string p = "/history/" + n;
      columns.push_back({n, r.string_attribute(p, "unit")});
      values.push_back(r.doubles(p));
    }
  }
  std::size_t n_keep = 0;
  if (!values.empty()) {
    // The step column decides: "step" if present, else the first column.
    std::size_t key = 0;
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i].name == "step")
        key = i;
    while (n_keep < values[key].size() && values[key][n_keep] <= max_step)
      ++n_keep;
    for (const auto& v : values)
      if (v.size() != values[key].size())
        throw Hdf5Error(name + ": history columns of different lengths (damaged)");
    for (auto& v : values)
      v.resize(n_keep);
  }
  rf.columns_ = std::move(columns);
  rf.history_ = std::move(values);
  rf.n_rows_ = n_keep;
  if (r.has("/final")) {
    for (const auto& p : r.dataset_paths("/final")) {
      const std::string field = p.substr(std::string("/final/").size());
      SilenceHdf5Errors quiet;
      Handle ds(H5Dopen2(r.file_, p.c_str(), H5P_DEFAULT), H5Dclose);
      Handle t(H5Dget_type(ds.get()), H5Tclose);
      const std::string unit = r.string_attribute(p, "unit");
      if (H5Tget_class(t.get()) == H5T_INTEGER) {
        rf.set_final(field, std::span<const std::int64_t>(r.ints(p)), unit);
      } else {
        std::vector<std::uint64_t> shape;
        const auto v = r.doubles(p, &shape);
        rf.set_final(field, v, unit, shape.size() == 2 ? static_cast<int>(shape[1]) : 1);
      }
    }
  }
  return rf;
}

// ------------------------------------------------------------------------------------ Hdf5Reader

Hdf5Reader::Hdf5Reader(const std::filesystem::path& file) : path_(file) {
  SilenceHdf5Errors quiet;
  const std::string name = file.string();
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw Hdf5Error(name + ": is a directory, not an HDF5 file");
  if (!std::filesystem::is_regular_file(file, ec))
    throw Hdf5Error(name + ": no such file");
  const htri_t is_h5 = H5Fis_hdf5(file.c_str());
  if (is_h5 <= 0)
    throw Hdf5Error(name + ": not an HDF5 file (no HDF5 signature; a foreign or damaged file)");
  file_ = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0)
    throw Hdf5Error(name + ": cannot open the HDF5 file (truncated or corrupt)");
}

Hdf5Reader::~Hdf5Reader() {
  if (file_ >= 0)
    H5Fclose(file_);
}

bool Hdf5Reader::has(const std::string& object_path) const {
  SilenceHdf5Errors quiet;
  if (object_path == "/")
    return true;
  // Each parent must exist for H5Lexists to be meaningful.
  std::size_t pos = 0;
  while (true) {
    pos = object_path.find('/', pos + 1);
    const std::string prefix = object_path.substr(0, pos);
    if (!prefix.empty() && prefix != "/" && H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) <= 0)
      return false;
    if (pos == std::string::npos)
      return true;
  }
}

namespace {

struct OpenedDataset {
  Handle ds;
  std::vector<hsize_t> dims;
  std::size_t n = 1;
};

std::unique_ptr<OpenedDataset> open_dataset(hid_t file, const std::string& path,
                                            const std::string& where) {
  auto od = std::make_unique<OpenedDataset>(
      OpenedDataset{Handle(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose), {}, 1});
  if (!od->ds.ok())
    throw Hdf5Error(where + ": no dataset '" + path + "'");
  Handle space(H5Dget_space(od->ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0)
    throw Hdf5Error(where + ": dataset '" + path + "' has an unreadable shape (corrupt)");
  od->dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), od->dims.data(), nullptr);
  Handle type(H5Dget_type(od->ds.get()), H5Tclose);
  const hsize_t element = type.ok() ? std::max<hsize_t>(1, H5Tget_size(type.get())) : 1;
  const hsize_t max_elements = file_size_of(od->ds.get()) / element;
  for (auto d : od->dims) {
    if (d > 0 && od->n > max_elements / d)
      throw Hdf5Error(where + ": dataset '" + path +
                      "' claims more elements than the file can hold (corrupt)");
    od->n *= static_cast<std::size_t>(d);
  }
  return od;
}

// Checks the stored type so that, e.g., an int64 dataset is never silently read as doubles.
void expect_type(hid_t ds, H5T_class_t cls, std::size_t size, bool is_signed,
                 const std::string& what, const char* expected) {
  Handle t(H5Dget_type(ds), H5Tclose);
  const bool ok = t.ok() && H5Tget_class(t.get()) == cls && H5Tget_size(t.get()) == size &&
                  (cls != H5T_INTEGER || (H5Tget_sign(t.get()) == H5T_SGN_2) == is_signed);
  if (!ok)
    throw Hdf5Error(what + " is not " + expected);
}

} // namespace

std::vector<double> Hdf5Reader::doubles(const std::string& dataset,
                                        std::vector<std::uint64_t>* shape) const {
  SilenceHdf5Errors quiet;
  auto od = open_dataset(file_, dataset, path_.string());
  expect_type(od->ds.get(), H5T_FLOAT, 8, true, path_.string() + ": dataset '" + dataset + "'",
              "float64");
  std::vector<double> v(od->n);
  if (od->n > 0)
    check(H5Dread(od->ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          path_.string() + ": cannot read dataset '" + dataset + "' (corrupt)");
  if (shape)
    shape->assign(od->dims.begin(), od->dims.end());
  return v;
}

std::vector<std::int64_t> Hdf5Reader::ints(const std::string& dataset) const {
  SilenceHdf5Errors quiet;
  auto od = open_dataset(file_, dataset, path_.string());
  expect_type(od->ds.get(), H5T_INTEGER, 8, true, path_.string() + ": dataset '" + dataset + "'",
              "int64");
  std::vector<std::int64_t> v(od->n);
  if (od->n > 0)
    check(H5Dread(od->ds.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          path_.string() + ": cannot read dataset '" + dataset + "' (corrupt)");
  return v;
}

std::vector<std::uint8_t> Hdf5Reader::bytes(const std::string& dataset) const {
  SilenceHdf5Errors quiet;
  auto od = open_dataset(file_, dataset, path_.string());
  expect_type(od->ds.get(), H5T_INTEGER, 1, false, path_.string() + ": dataset '" + dataset + "'",
              "uint8");
  std::vector<std::uint8_t> v(od->n);
  if (od->n > 0)
    check(H5Dread(od->ds.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          path_.string() + ": cannot read dataset '" + dataset + "' (corrupt)");
  return v;
}

std::string Hdf5Reader::string_dataset(const std::string& dataset) const {
  SilenceHdf5Errors quiet;
  Handle ds(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok())
    throw Hdf5Error(path_.string() + ": no dataset '" + dataset + "'");
  return read_string_from(ds.get(), false, path_.string() + ": dataset '" + dataset + "'");
}

bool Hdf5Reader::has_attribute(const std::string& object_path, const std::string& name) const {
  SilenceHdf5Errors quiet;
  if (!has(object_path))
    return false;
  return H5Aexists_by_name(file_, object_path.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::string Hdf5Reader::string_attribute(const std::string& object_path,
                                         const std::string& name) const {
  SilenceHdf5Errors quiet;
  const std::string what = path_.string() + ": attribute '" + name + "' of '" + object_path + "'";
  if (!has_attribute(object_path, name))
    throw Hdf5Error(what + " is missing");
  Handle a(H5Aopen_by_name(file_, object_path.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.ok())
    throw Hdf5Error(what + " cannot be opened");
  return read_string_from(a.get(), true, what);
}

std::int64_t Hdf5Reader::int_attribute(const std::string& object_path,
                                       const std::string& name) const {
  SilenceHdf5Errors quiet;
  const std::string what = path_.string() + ": attribute '" + name + "' of '" + object_path + "'";
  if (!has_attribute(object_path, name))
    throw Hdf5Error(what + " is missing");
  Handle a(H5Aopen_by_name(file_, object_path.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  Handle t(H5Aget_type(a.get()), H5Tclose);
  if (!t.ok() || H5Tget_class(t.get()) != H5T_INTEGER)
    throw Hdf5Error(what + " is not an integer");
  std::int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), what + " cannot be read");
  return v;
}

std::vector<std::string> Hdf5Reader::dataset_paths(const std::string& group) const {
  SilenceHdf5Errors quiet;
  std::vector<std::string> out;
  Handle g(H5Oopen(file_, group.c_str(), H5P_DEFAULT), H5Oclose);
  if (!g.ok())
    throw Hdf5Error(path_.string() + ": no group '" + group + "'");
  struct Ctx {
    std::vector<std::string>* out;
    std::string prefix;
  } ctx{&out, group == "/" ? std::string("/") : group + "/"};
  auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    auto* c = static_cast<Ctx*>(data);
    if (info->type == H5O_TYPE_DATASET)
      c->out->push_back(c->prefix + name);
    return 0;
  };
  if (H5Ovisit(g.get(), H5_INDEX_NAME, H5_ITER_INC, visit, &ctx) < 0)
    throw Hdf5Error(path_.string() + ": cannot list the objects of '" + group + "' (corrupt)");
  std::sort(out.begin(), out.end());
  return out;
}

// ------------------------------------------------------------------------------------ Checkpoint

void Checkpoint::put(const std::string& name, std::vector<double> values) {
  validate_name(name, "checkpoint dataset");
  Entry e;
  e.kind = Entry::Kind::f64;
  e.f64 = std::move(values);
  data_[name] = std::move(e);
}

void Checkpoint::put(const std::string& name, std::vector<std::int64_t> values) {
  validate_name(name, "checkpoint dataset");
  Entry e;
  e.kind = Entry::Kind::i64;
  e.i64 = std::move(values);
  data_[name] = std::move(e);
}

void Checkpoint::put(const std::string& name, std::vector<std::uint8_t> values) {
  validate_name(name, "checkpoint dataset");
  Entry e;
  e.kind = Entry::Kind::u8;
  e.u8 = std::move(values);
  data_[name] = std::move(e);
}

void Checkpoint::set_attribute(const std::string& name, std::string value) {
  validate_name(name, "checkpoint attribute");
  attributes_[name] = std::move(value);
}

bool Checkpoint::has(const std::string& name) const {
  return data_.count(name) > 0;
}

const Checkpoint::Entry& Checkpoint::entry(const std::string& name, Entry::Kind kind) const {
  static const char* kind_names[] = {"float64", "int64", "uint8"};
  auto it = data_.find(name);
  if (it == data_.end())
    throw Hdf5Error(origin_ + ": missing dataset '" + name +
                    "' (written by another version or scenario?)");
  if (it->second.kind != kind)
    throw Hdf5Error(origin_ + ": dataset '" + name + "' is " +
                    kind_names[static_cast<int>(it->second.kind)] + ", expected " +
                    kind_names[static_cast<int>(kind)]);
  return it->second;
}

const std::vector<double>& Checkpoint::doubles(const std::string& name) const {
  return entry(name, Entry::Kind::f64).f64;
}
const std::vector<std::int64_t>& Checkpoint::ints(const std::string& name) const {
  return entry(name, Entry::Kind::i64).i64;
}
const std::vector<std::uint8_t>& Checkpoint::bytes(const std::string& name) const {
  return entry(name, Entry::Kind::u8).u8;
}

const std::string& Checkpoint::attribute(const std::string& name) const {
  auto it = attributes_.find(name);
  if (it == attributes_.end())
    throw Hdf5Error(origin_ + ": missing attribute '" + name + "'");
  return it->second;
}

std::vector<std::string> Checkpoint::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : data_)
    out.push_back(k);
  return out;
}

std::vector<std::string> Checkpoint::attribute_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : attributes_)
    out.push_back(k);
  return out;
}

std::uint64_t Checkpoint::content_hash() const {
  Fnv1a h;
  for (const auto& [name, e] : data_) {
    h.add(name);
    const auto kind = static_cast<std::uint8_t>(e.kind);
    h.add(&kind, 1);
    switch (e.kind) {
    case Entry::Kind::f64:
      h.add(std::string(reinterpret_cast<const char*>(e.f64.data()), e.f64.size() * 8));
      break;
    case Entry::Kind::i64:
      h.add(std::string(reinterpret_cast<const char*>(e.i64.data()), e.i64.size() * 8));
      break;
    case Entry::Kind::u8:
      h.add(std::string(reinterpret_cast<const char*>(e.u8.data()), e.u8.size()));
      break;
    }
  }
  for (const auto& [name, value] : attributes_) {
    h.add(name);
    h.add(value);
  }
  return h.h;
}

void Checkpoint::save(const std::filesystem::path& file) const {
  const std::string fname = file.string();
  write_file_atomically(file, [&](const std::filesystem::path& temp) {
    SilenceHdf5Errors quiet;
    Handle f(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!f.ok())
      throw Hdf5Error(fname + ": cannot create the checkpoint file");
    Handle root(H5Gopen2(f.get(), "/", H5P_DEFAULT), H5Gclose);
    write_string_attribute(root.get(), "format", std::string(format_tag), fname);
    write_scalar_attribute(root.get(), "format_version", H5T_NATIVE_INT64, format_version, fname);
    write_string_attribute(root.get(), "code_version", code_version(), fname);
    write_scalar_attribute(root.get(), "content_hash", H5T_NATIVE_UINT64, content_hash(), fname);
    Handle data(H5Gcreate2(f.get(), "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    for (const auto& [name, e] : data_) {
      switch (e.kind) {
      case Entry::Kind::f64:
        write_dataset(data.get(), name, H5T_NATIVE_DOUBLE, e.f64.data(), {e.f64.size()}, fname);
        break;
      case Entry::Kind::i64:
        write_dataset(data.get(), name, H5T_NATIVE_INT64, e.i64.data(), {e.i64.size()}, fname);
        break;
      case Entry::Kind::u8:
        write_dataset(data.get(), name, H5T_NATIVE_UINT8, e.u8.data(), {e.u8.size()}, fname);
        break;
      }
    }
    Handle attrs(H5Gcreate2(f.get(), "attributes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 H5Gclose);
    for (const auto& [name, value] : attributes_)
      write_string_dataset(attrs.get(), name, value, fname);
    check(H5Fflush(f.get(), H5F_SCOPE_GLOBAL), fname + ": cannot flush the checkpoint");
  });
}

Checkpoint Checkpoint::load(const std::filesystem::path& file) {
  const std::string fname = file.string();
  Hdf5Reader r(file); // not HDF5 / truncated -> Hdf5Error naming the file
  if (!r.has_attribute("/", "format"))
    throw Hdf5Error(fname + ": an HDF5 file but not a Stratum checkpoint (no 'format' attribute)");
  const std::string tag = r.string_attribute("/", "format");
  if (tag != format_tag)
    throw Hdf5Error(fname + ": not a Stratum checkpoint (format '" + tag + "', expected '" +
                    std::string(format_tag) + "')");
  const std::int64_t version = r.int_attribute("/", "format_version");
  if (version != format_version)
    throw Hdf5Error(fname + ": checkpoint format version " + std::to_string(version) +
                    ", this build of stratum reads version " + std::to_string(format_version));
  Checkpoint c;
  c.origin_ = fname;
  // Checkpoints written before the code version was compared all have it; a file without one is
  // reported as of an unknown version (checkpoint_state.cpp refuses it unless told).
  c.written_by_ = r.has_attribute("/", "code_version") ? r.string_attribute("/", "code_version")
                                                       : std::string("unknown");
  if (r.has("/data")) {
    for (const auto& p : r.dataset_paths("/data")) {
      const std::string name = p.substr(std::string("/data/").size());
      SilenceHdf5Errors quiet;
      Handle ds(H5Dopen2(r.file_, p.c_str(), H5P_DEFAULT), H5Dclose);
      Handle t(H5Dget_type(ds.get()), H5Tclose);
      if (!t.ok())
        throw Hdf5Error(fname + ": dataset '" + name + "' has an unreadable type (corrupt)");
      const auto cls = H5Tget_class(t.get());
      const auto size = H5Tget_size(t.get());
      if (cls == H5T_FLOAT && size == 8)
        c.put(name, r.doubles(p));
      else if (cls == H5T_INTEGER && size == 8)
        c.put(name, r.ints(p));
      else if (cls == H5T_INTEGER && size == 1)
        c.put(name, r.bytes(p));
      else
        throw Hdf5Error(fname + ": dataset '" + name + "' has a type a checkpoint never holds");
    }
  }
  if (r.has("/attributes")) {
    for (const auto& p : r.dataset_paths("/attributes"))
      c.attributes_[p.substr(std::string("/attributes/").size())] = r.string_dataset(p);
  }
  std::uint64_t stored = 0;
  {
    SilenceHdf5Errors quiet;
    Handle a(H5Aopen_by_name(r.file_, "/", "content_hash", H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!a.ok() || H5Aread(a.get(), H5T_NATIVE_UINT64, &stored) < 0)
      throw Hdf5Error(fname + ": checkpoint without a readable content_hash (corrupt)");
  }
  if (stored != c.content_hash())
    throw Hdf5Error(fname + ": checkpoint is damaged: the content hash does not match the data");
  return c;
}

} // namespace stratum::driver
