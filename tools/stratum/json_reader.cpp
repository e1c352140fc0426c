// JSON reader (see json_reader.hpp).
#include "json_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace stratum::driver {

class JsonParser {
public:
  JsonParser(std::string_view text, const std::string& source) : s_(text), source_(source) {}

  JsonValue document() {
    JsonValue v = value(0);
    skip_space();
    if (pos_ != s_.size())
      fail("text after the end of the document");
    return v;
  }

private:
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(source_ + ": offset " + std::to_string(pos_) + ": " + why);
  }
  void skip_space() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\r' || s_[pos_] == '\t'))
      ++pos_;
  }
  bool eat(char c) {
    skip_space();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c))
      fail(std::string("expected '") + c + "'");
  }
  void literal(std::string_view word) {
    if (s_.substr(pos_, word.size()) != word)
      fail("unexpected character");
    pos_ += word.size();
  }

  JsonValue value(int depth) {
    // Deeper than anything the driver writes; a guard against stack exhaustion on foreign files.
    if (depth > 64)
      fail("nested too deeply");
    skip_space();
    if (pos_ >= s_.size())
      fail("unexpected end of the document (truncated file?)");
    JsonValue v;
    const char c = s_[pos_];
    if (c == '{') {
      ++pos_;
      v.type_ = JsonValue::Type::object;
      if (eat('}'))
        return v;
      do {
        skip_space();
        std::string key = string();
        expect(':');
        v.members_.emplace_back(std::move(key), value(depth + 1));
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++pos_;
      v.type_ = JsonValue::Type::array;
      if (eat(']'))
        return v;
      do
        v.items_.push_back(value(depth + 1));
      while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.type_ = JsonValue::Type::string;
      v.text_ = string();
    } else if (c == 't' || c == 'f') {
      v.type_ = JsonValue::Type::boolean;
      v.bool_ = c == 't';
      literal(c == 't' ? "true" : "false");
    } else if (c == 'n') {
      literal("null");
    } else {
      v.type_ = JsonValue::Type::number;
      const std::size_t start = pos_;
      while (pos_ < s_.size() &&
             std::string_view("+-0123456789.eE").find(s_[pos_]) != std::string_view::npos)
        ++pos_;
      if (pos_ == start)
        fail("unexpected character");
      v.text_ = std::string(s_.substr(start, pos_ - start));
    }
    return v;
  }

  static void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string string() {
    if (pos_ >= s_.size() || s_[pos_] != '"')
      fail("expected a string");
    ++pos_;
    std::string out;
    for (;;) {
      if (pos_ >= s_.size())
        fail("unterminated string (truncated file?)");
      const char c = s_[pos_++];
      if (c == '"')
        return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size())
        fail("unterminated string");
      const char e = s_[pos_++];
      switch (e) {
      case '"':
      case '\\':
      case '/':
        out += e;
        break;
      case 'n':
        out += '\n';
        break;
      case 'r':
        out += '\r';
        break;
      case 't':
        out += '\t';
        break;
      case 'b':
        out += '\b';
        break;
      case 'f':
        out += '\f';
        break;
      case 'u': {
        if (pos_ + 4 > s_.size())
          fail("short \\u escape");
        const std::string hex(s_.substr(pos_, 4));
        char* end = nullptr;
        const unsigned long cp = std::strtoul(hex.c_str(), &end, 16);
        if (end != hex.c_str() + 4)
          fail("bad \\u escape");
        pos_ += 4;
        append_utf8(out, static_cast<unsigned>(cp));
        break;
      }
      default:
        fail("bad escape in a string");
      }
    }
  }

  std::string_view s_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

JsonValue JsonValue::parse(std::string_view text, const std::string& source) {
  return JsonParser(text, source).document();
}

bool JsonValue::has(std::string_view key) const {
  for (const auto& [k, v] : members_)
    if (k == key)
      return true;
  return false;
}

const JsonValue& JsonValue::at(std::string_view key) const {
  if (type_ != Type::object)
    throw std::runtime_error("JSON: '" + std::string(key) + "' looked up in a non-object");
  for (const auto& [k, v] : members_)
    if (k == key)
      return v;
  throw std::runtime_error("JSON: missing key '" + std::string(key) + "'");
}

const std::vector<JsonValue>& JsonValue::items() const {
  if (type_ != Type::array)
    throw std::runtime_error("JSON: an array was expected");
  return items_;
}

double JsonValue::number() const {
  if (type_ != Type::number)
    throw std::runtime_error("JSON: a number was expected");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text_.c_str(), &end);
  // ERANGE also flags subnormal results, which %.17g writes and which are valid: only an
  // overflow to infinity is an error.
  if (end != text_.c_str() + text_.size() || (errno == ERANGE && std::isinf(v)))
    throw std::runtime_error("JSON: '" + text_ + "' is not a finite number");
  return v;
}

std::int64_t JsonValue::integer() const {
  if (type_ != Type::number)
    throw std::runtime_error("JSON: an integer was expected");
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text_.c_str(), &end, 10);
  if (end != text_.c_str() + text_.size() || errno == ERANGE)
    throw std::runtime_error("JSON: '" + text_ + "' is not an integer");
  return v;
}

bool JsonValue::boolean() const {
  if (type_ != Type::boolean)
    throw std::runtime_error("JSON: true or false was expected");
  return bool_;
}

const std::string& JsonValue::text() const {
  if (type_ != Type::string)
    throw std::runtime_error("JSON: a string was expected");
  return text_;
}

} // namespace stratum::driver
