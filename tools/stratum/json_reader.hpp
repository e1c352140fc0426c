#pragma once
// A small JSON reader for the files the driver writes itself with JsonWriter (per-specimen result
// files, issue 10: resume and the MPI gather). Numbers keep their text, so a double written with
// %.17g reads back bit for bit and an integer is read as an integer. Errors name the source, the
// byte offset and the reason (a truncated or foreign file is reported, never half-read).
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace stratum::driver {

class JsonValue {
public:
  enum class Type { null, boolean, number, string, array, object };

  Type type() const { return type_; }
  bool has(std::string_view key) const;
  /// The member `key` of an object; throws std::runtime_error naming the key when it is missing.
  const JsonValue& at(std::string_view key) const;
  const std::vector<JsonValue>& items() const; ///< an array's elements
  double number() const;
  std::int64_t integer() const;
  bool boolean() const;
  const std::string& text() const; ///< a string's value

  /// Parses a whole document; throws std::runtime_error "<source>: offset N: <reason>".
  static JsonValue parse(std::string_view text, const std::string& source);

private:
  friend class JsonParser;
  Type type_ = Type::null;
  bool bool_ = false;
  std::string text_; // string value, or a number's text
  std::vector<JsonValue> items_;
  std::vector<std::pair<std::string, JsonValue>> members_;
};

} // namespace stratum::driver
