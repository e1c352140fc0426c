#pragma once
// HDF5 results files and checkpoint containers (issue 7 "HDF5"), serial HDF5 C API.
//
// Both are kept in memory and rewritten whole through write_file_atomically on every save, so a
// run killed during output leaves the previous file complete (issue 7 test 3). Histories are a few
// doubles per output, so rewriting them costs little next to the simulation.
//
// Results file layout (docs/output.md):
//   /meta            attributes format = "stratum-results", format_version, code_version, seed;
//                    dataset resolved_case (string: the case with every default filled in)
//   /history/<name>  1-D float64, one entry per output row, attribute unit
//   /final/<name>    float64 (n) or (n, n_components) or int64 (n), attribute unit
// Checkpoint layout:
//   /                attributes format = "stratum-checkpoint", format_version, code_version
//                    (code_version.hpp: version + git commit of the build that wrote it),
//                    content_hash (FNV-1a 64 of every dataset and attribute, detects damage)
//   /data/<name>     float64 / int64 / uint8 1-D datasets (name may contain '/' for groups)
//   /attributes/<n>  string datasets (resolved case, rng state text, ...)
#include "code_version.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace stratum::driver {

/// An HDF5 file that cannot be read as what it should be; what() names the file and the reason.
class Hdf5Error : public std::runtime_error {
public:
  explicit Hdf5Error(const std::string& message) : std::runtime_error(message) {}
};

class ResultsFile {
public:
  static constexpr std::string_view format_tag = "stratum-results";
  static constexpr std::int64_t format_version = 1;

  struct Column {
    std::string name;
    std::string unit; ///< SI unit text ("s", "Pa", "J", "1")
  };

  explicit ResultsFile(std::filesystem::path path);
  /// Continues a results file after a restart: reads its meta, history columns (with units) and
  /// final fields, and keeps the history rows whose `step` column (else the first column) is
  /// <= max_step.
  /// A missing file gives an empty ResultsFile. Throws Hdf5Error for a file that is not a results
  /// file of this format version.
  static ResultsFile resume(const std::filesystem::path& path, double max_step);
  /// The resolved case text and the random seed, stored under /meta with the code version.
  void set_meta(std::string resolved_case_toml, std::uint64_t seed);
  /// The history columns, once, before the first row (e.g. step, time, unbalanced_ratio, ...).
  void define_history(std::vector<Column> columns);
  /// One row: a value per column, in the order of define_history.
  void append_history(std::span<const double> row);
  /// A final-state field; values hold n_components interleaved doubles per entry.
  void set_final(const std::string& name, std::span<const double> values, std::string unit,
                 int n_components = 1);
  void set_final(const std::string& name, std::span<const std::int64_t> values,
                 std::string unit = "1");
  /// Rewrites the whole file atomically.
  void write() const;

  std::size_t n_history_rows() const { return n_rows_; }
  const std::vector<Column>& history_columns() const { return columns_; }
  /// The values of one history column (throws std::out_of_range for an unknown name).
  const std::vector<double>& history(const std::string& column) const;
  const std::filesystem::path& path() const { return path_; }

private:
  struct Field {
    std::vector<double> f64;
    std::vector<std::int64_t> i64;
    bool is_int = false;
    int n_components = 1;
    std::string unit;
  };
  std::filesystem::path path_;
  std::string resolved_case_;
  std::uint64_t seed_ = 0;
  std::vector<Column> columns_;
  std::vector<std::vector<double>> history_; // per column
  std::size_t n_rows_ = 0;
  std::map<std::string, Field> final_;
};

/// Read access to any HDF5 file (tests, restart, tools). Every failure is an Hdf5Error naming the
/// file and the object.
class Hdf5Reader {
public:
  explicit Hdf5Reader(const std::filesystem::path& file);
  ~Hdf5Reader();
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;

  bool has(const std::string& object_path) const;
  /// A float64 dataset; shape receives its dimensions when not null.
  std::vector<double> doubles(const std::string& dataset,
                              std::vector<std::uint64_t>* shape = nullptr) const;
  std::vector<std::int64_t> ints(const std::string& dataset) const;
  std::vector<std::uint8_t> bytes(const std::string& dataset) const;
  /// A scalar string dataset.
  std::string string_dataset(const std::string& dataset) const;
  /// A string attribute of an object ("/" for the file).
  std::string string_attribute(const std::string& object_path, const std::string& name) const;
  std::int64_t int_attribute(const std::string& object_path, const std::string& name) const;
  bool has_attribute(const std::string& object_path, const std::string& name) const;
  /// Paths of every dataset under a group, recursively, sorted.
  std::vector<std::string> dataset_paths(const std::string& group = "/") const;
  const std::filesystem::path& path() const { return path_; }

private:
  friend class Checkpoint;  // reads dataset types and the hash attribute directly
  friend class ResultsFile; // reads dataset types on resume
  std::filesystem::path path_;
  std::int64_t file_ = -1; // hid_t
};

/// A generic checkpoint: named arrays and string attributes. The scenario decides what goes in
/// (particles, contacts with history, walls, grid, rng state, step, time, resolved case).
class Checkpoint {
public:
  static constexpr std::string_view format_tag = "stratum-checkpoint";
  static constexpr std::int64_t format_version = 1;

  void put(const std::string& name, std::vector<double> values);
  void put(const std::string& name, std::vector<std::int64_t> values);
  void put(const std::string& name, std::vector<std::uint8_t> values);
  void set_attribute(const std::string& name, std::string value);

  bool has(const std::string& name) const;
  /// Throws Hdf5Error naming the checkpoint and the entry when it is absent or of another type.
  const std::vector<double>& doubles(const std::string& name) const;
  const std::vector<std::int64_t>& ints(const std::string& name) const;
  const std::vector<std::uint8_t>& bytes(const std::string& name) const;
  const std::string& attribute(const std::string& name) const;
  std::vector<std::string> names() const;
  std::vector<std::string> attribute_names() const;

  /// Writes the checkpoint atomically.
  void save(const std::filesystem::path& file) const;
  /// Reads and verifies a checkpoint: not HDF5, truncated, foreign (no or another format tag),
  /// another format version, or damaged content (hash mismatch) each give a clear Hdf5Error.
  static Checkpoint load(const std::filesystem::path& file);
  /// FNV-1a 64 over all entries in name order (what content_hash stores).
  std::uint64_t content_hash() const;
  /// The code version of the build that wrote a loaded checkpoint (its root attribute
  /// code_version; "unknown" when absent); this build's code_version() for one made in memory.
  const std::string& written_by_version() const { return written_by_; }

private:
  struct Entry {
    std::vector<double> f64;
    std::vector<std::int64_t> i64;
    std::vector<std::uint8_t> u8;
    enum class Kind { f64, i64, u8 } kind = Kind::f64;
  };
  const Entry& entry(const std::string& name, Entry::Kind kind) const;
  std::map<std::string, Entry> data_;
  std::map<std::string, std::string> attributes_;
  std::string origin_ = "checkpoint"; // file name for messages once loaded
  std::string written_by_ = code_version();
};

} // namespace stratum::driver
