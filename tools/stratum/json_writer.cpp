// Streaming JSON writer (see json_writer.hpp).
#include "json_writer.hpp"

#include "atomic_file.hpp"

#include <cmath>
#include <cstdio>

namespace stratum::driver {

std::string json_quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
    case '"':
      out += "\\\"";
      break;
    case '\\':
      out += "\\\\";
      break;
    case '\n':
      out += "\\n";
      break;
    case '\r':
      out += "\\r";
      break;
    case '\t':
      out += "\\t";
      break;
    case '\b':
      out += "\\b";
      break;
    case '\f':
      out += "\\f";
      break;
    default:
      if (c < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out += buf;
      } else {
        out += ch;
      }
    }
  }
  out += '"';
  return out;
}

std::string JsonWriter::path_text() const {
  std::string p;
  for (const auto& k : keys_)
    p += k;
  if (have_key_)
    p += (p.empty() ? "" : ".") + pending_key_;
  return p.empty() ? std::string("(root)") : p;
}

std::string JsonWriter::child_label() const {
  // Built with += : GCC 12 reports a false -Wrestrict for "literal" + std::string here.
  std::string label;
  if (stack_.empty())
    return label;
  if (stack_.back().is_object) {
    if (keys_.size() > 1)
      label += '.';
    label += pending_key_;
  } else {
    label += '[';
    label += std::to_string(stack_.back().n_items - 1);
    label += ']';
  }
  return label;
}

void JsonWriter::newline_indent() {
  out_ += '\n';
  out_.append(2 * stack_.size(), ' ');
}

void JsonWriter::before_value() {
  if (done_)
    throw std::logic_error("JsonWriter: a second value after the complete document");
  if (stack_.empty())
    return;
  Level& top = stack_.back();
  if (top.is_object && !have_key_)
    throw std::logic_error("JsonWriter: a value inside an object needs a key first (at " +
                           path_text() + ")");
  if (!top.is_object) {
    if (top.n_items > 0)
      out_ += top.inline_items ? ", " : ",";
    if (!top.inline_items)
      newline_indent();
  }
  ++top.n_items;
  have_key_ = false;
}

JsonWriter& JsonWriter::key(std::string_view name) {
  if (stack_.empty() || !stack_.back().is_object)
    throw std::logic_error("JsonWriter: key '" + std::string(name) + "' outside an object");
  if (have_key_)
    throw std::logic_error("JsonWriter: key '" + std::string(name) + "' after key '" +
                           pending_key_ + "' without a value");
  Level& top = stack_.back();
  if (top.n_items > 0)
    out_ += ',';
  newline_indent();
  out_ += json_quote(name);
  out_ += ": ";
  have_key_ = true;
  pending_key_ = std::string(name);
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  before_value();
  keys_.push_back(child_label());
  out_ += '{';
  stack_.push_back({true});
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  before_value();
  keys_.push_back(child_label());
  out_ += '[';
  stack_.push_back({false});
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  if (stack_.empty() || !stack_.back().is_object || have_key_)
    throw std::logic_error("JsonWriter: end_object without a matching begin_object (at " +
                           path_text() + ")");
  const bool empty = stack_.back().n_items == 0;
  stack_.pop_back();
  keys_.pop_back();
  if (!empty)
    newline_indent();
  out_ += '}';
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  if (stack_.empty() || stack_.back().is_object)
    throw std::logic_error("JsonWriter: end_array without a matching begin_array (at " +
                           path_text() + ")");
  const bool empty = stack_.back().n_items == 0;
  const bool inl = stack_.back().inline_items;
  stack_.pop_back();
  keys_.pop_back();
  if (!empty && !inl)
    newline_indent();
  out_ += ']';
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  if (!std::isfinite(v)) {
    std::string where = path_text();
    if (!stack_.empty() && !stack_.back().is_object)
      where += "[" + std::to_string(stack_.back().n_items) + "]";
    throw std::invalid_argument("JSON output: " + where + " = " + (std::isnan(v) ? "nan" : "inf") +
                                ": not a finite number (JSON has no NaN/Infinity)");
  }
  before_value();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out_ += buf;
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t v) {
  before_value();
  out_ += std::to_string(v);
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::uint64_t v) {
  before_value();
  out_ += std::to_string(v);
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(bool v) {
  before_value();
  out_ += v ? "true" : "false";
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view v) {
  before_value();
  out_ += json_quote(v);
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::null() {
  before_value();
  out_ += "null";
  if (stack_.empty())
    done_ = true;
  return *this;
}

JsonWriter& JsonWriter::field(std::string_view name, std::span<const double> values) {
  key(name);
  begin_array();
  stack_.back().inline_items = true;
  for (double v : values)
    value(v);
  return end_array();
}

JsonWriter& JsonWriter::field(std::string_view name, std::span<const std::int64_t> values) {
  key(name);
  begin_array();
  stack_.back().inline_items = true;
  for (auto v : values)
    value(v);
  return end_array();
}

JsonWriter& JsonWriter::field(std::string_view name, const std::vector<std::string>& values) {
  key(name);
  begin_array();
  stack_.back().inline_items = true;
  for (const auto& v : values)
    value(std::string_view(v));
  return end_array();
}

std::string JsonWriter::str() const {
  if (!stack_.empty() || !done_)
    throw std::logic_error("JsonWriter: document incomplete (" + std::to_string(stack_.size()) +
                           " open object/array)");
  return out_;
}

void JsonWriter::save(const std::filesystem::path& path) const {
  write_file_atomically(path, str() + "\n");
}

} // namespace stratum::driver
