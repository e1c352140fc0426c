#pragma once
// A small streaming JSON writer for summary.json (issue 4: every run writes DIR/summary.json).
// Numbers are written with %.17g so a double survives the round trip bit for bit; NaN and infinity
// have no JSON spelling and are rejected with an error naming the key path (a NaN in a summary is
// a bug upstream that must not be hidden as null). Output is indented; arrays of scalars written
// with field(key, span) stay on one line so long per-angle lists remain readable.
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace stratum::driver {

class JsonWriter {
public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  /// The key of the next value; only inside an object.
  JsonWriter& key(std::string_view name);

  JsonWriter& value(double v);
  JsonWriter& value(std::int64_t v);
  /// Any other integer type (int, long long, std::size_t, ...); bool keeps its own overload.
  template <std::integral T>
  requires(!std::same_as<T, bool>) JsonWriter& value(T v) {
    if constexpr (std::is_signed_v<T>)
      return value(static_cast<std::int64_t>(v));
    else
      return value(static_cast<std::uint64_t>(v));
  }
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& value(const std::string& v) { return value(std::string_view(v)); }
  JsonWriter& null();

  /// key + value in one call.
  template <typename T> JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }
  /// key + a one-line array of numbers or strings.
  JsonWriter& field(std::string_view name, std::span<const double> values);
  JsonWriter& field(std::string_view name, const std::vector<double>& values) {
    return field(name, std::span<const double>(values));
  }
  JsonWriter& field(std::string_view name, std::span<const std::int64_t> values);
  JsonWriter& field(std::string_view name, const std::vector<std::int64_t>& values) {
    return field(name, std::span<const std::int64_t>(values));
  }
  JsonWriter& field(std::string_view name, const std::vector<std::string>& values);

  /// The document; throws std::logic_error when an object or array is still open.
  std::string str() const;
  /// Writes str() + "\n" to `path` atomically.
  void save(const std::filesystem::path& path) const;

private:
  struct Level {
    bool is_object;
    std::size_t n_items = 0;
    bool inline_items = false;
  };
  void before_value();
  std::string path_text() const;
  std::string child_label() const;
  void newline_indent();

  std::string out_;
  std::vector<Level> stack_;
  std::vector<std::string> keys_; // path for messages: one entry per level (key or index)
  bool have_key_ = false;
  std::string pending_key_;
  bool done_ = false;
};

/// `text` as a JSON string literal with quotes, escaping '"', '\\' and control characters
/// (non-ASCII UTF-8 passes through unchanged, which JSON allows).
std::string json_quote(std::string_view text);

} // namespace stratum::driver
