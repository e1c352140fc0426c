// Case files: TOML (toml++ 3.3) with explicit units, validated key by key (issue 4 "Driver and case
// files", issue 7 "Workflow"). See case_file.hpp for the contract.
#include "case_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

namespace stratum::driver {

namespace {

// Larger than any physical input of this code in SI (per-area stiffness ~1e13 Pa/m is the largest),
// so a bigger magnitude is a typo (a wrong exponent) that would overflow products like k*A*dt^2.
constexpr double max_magnitude = 1e30;

struct UnitDef {
  std::string_view name;
  double factor;
};

// Units per dimension; the first entry is the SI unit. "N/m" is both a stiffness (per metre of
// thickness in 2D) and a force per length: the dimension asked for decides.
const std::vector<UnitDef>& units_of(Dim dim) {
  static const std::map<Dim, std::vector<UnitDef>> table{
      {Dim::dimensionless, {{"", 1.0}, {"%", 0.01}}},
      {Dim::length,
       {{"m", 1.0}, {"mm", 1e-3}, {"cm", 1e-2}, {"um", 1e-6}, {"\u00b5m", 1e-6}, {"km", 1e3}}},
      {Dim::stress, {{"Pa", 1.0}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}}},
      {Dim::stiffness_per_area,
       {{"Pa/m", 1.0},
        {"kPa/m", 1e3},
        {"MPa/m", 1e6},
        {"GPa/m", 1e9},
        {"N/m3", 1.0},
        {"N/m^3", 1.0}}},
      {Dim::stiffness, {{"N/m", 1.0}, {"kN/m", 1e3}, {"MN/m", 1e6}, {"GN/m", 1e9}, {"N/m/m", 1.0}}},
      {Dim::angle,
       {{"rad", 1.0}, {"deg", std::numbers::pi / 180.0}, {"\u00b0", std::numbers::pi / 180.0}}},
      {Dim::velocity,
       {{"m/s", 1.0},
        {"mm/s", 1e-3},
        {"cm/s", 1e-2},
        {"um/s", 1e-6},
        {"mm/min", 1e-3 / 60.0},
        {"m/min", 1.0 / 60.0}}},
      {Dim::time,
       {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"\u00b5s", 1e-6}, {"min", 60.0}, {"h", 3600.0}}},
      {Dim::density,
       {{"kg/m3", 1.0}, {"kg/m^3", 1.0}, {"g/cm3", 1e3}, {"g/cm^3", 1e3}, {"t/m3", 1e3}}},
      {Dim::force_per_length, {{"N/m", 1.0}, {"kN/m", 1e3}, {"MN/m", 1e6}}},
      {Dim::strain_rate, {{"1/s", 1.0}, {"/s", 1.0}, {"1/ms", 1e3}}},
  };
  return table.at(dim);
}

constexpr Dim all_dims[] = {Dim::dimensionless,      Dim::length,     Dim::stress,
                            Dim::stiffness_per_area, Dim::stiffness,  Dim::angle,
                            Dim::velocity,           Dim::time,       Dim::density,
                            Dim::force_per_length,   Dim::strain_rate};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())))
    s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    s.remove_suffix(1);
  return s;
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::vector<std::string> split_key(std::string_view key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    std::size_t dot = key.find('.', start);
    parts.emplace_back(key.substr(start, dot == std::string_view::npos ? key.npos : dot - start));
    if (dot == std::string_view::npos)
      break;
    start = dot + 1;
  }
  return parts;
}

bool valid_bare_key(std::string_view part) {
  return !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::table:
    return "a table";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a number";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::date:
  case toml::node_type::time:
  case toml::node_type::date_time:
    return "a date/time";
  default:
    return "nothing";
  }
}

// TOML text of a value. Written here rather than by toml++'s printer, which prints 0.7 as
// 0.69999999999999996: floats use the shortest text that reads back to the same double.
void print_value(std::ostream& os, const toml::node& n);

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string toml_key(std::string_view k) {
  return valid_bare_key(k) ? std::string(k) : toml_string(k);
}

void print_value(std::ostream& os, const toml::node& n) {
  if (auto f = n.as_floating_point()) {
    const double v = f->get();
    if (std::isnan(v)) {
      os << "nan";
    } else if (std::isinf(v)) {
      os << (v < 0 ? "-inf" : "inf");
    } else {
      char buf[40];
      auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
      std::string t(buf, end);
      // TOML needs a '.' or an exponent to read a float back as a float.
      if (t.find_first_of(".en") == std::string::npos)
        t += ".0";
      os << t;
    }
  } else if (auto s = n.as_string()) {
    os << toml_string(s->get());
  } else if (auto a = n.as_array()) {
    os << '[';
    for (std::size_t i = 0; i < a->size(); ++i) {
      os << (i ? ", " : "");
      print_value(os, *a->get(i));
    }
    os << ']';
  } else if (auto t = n.as_table()) {
    os << '{';
    bool first = true;
    for (auto&& [k, v] : *t) {
      os << (first ? "" : ", ") << toml_key(k.str()) << " = ";
      print_value(os, v);
      first = false;
    }
    os << '}';
  } else {
    n.visit([&os](auto&& v) { os << v; });
  }
}

// Tables as [a.b] sections: plain values first, then the sub-tables, recursively.
void print_table(std::ostream& os, const toml::table& t, const std::string& prefix) {
  for (auto&& [k, v] : t) {
    if (v.is_table())
      continue;
    os << toml_key(k.str()) << " = ";
    print_value(os, v);
    os << '\n';
  }
  for (auto&& [k, v] : t) {
    if (!v.is_table())
      continue;
    const std::string path = prefix.empty() ? toml_key(k.str()) : prefix + "." + toml_key(k.str());
    const toml::table& sub = *v.as_table();
    // A table holding only sub-tables needs no header of its own ([rock] before [rock.flat_joint]).
    const bool only_tables = !sub.empty() && std::all_of(sub.begin(), sub.end(), [](auto&& kv) {
      return kv.second.is_table();
    });
    if (!only_tables)
      os << "\n[" << path << "]\n";
    print_table(os, sub, path);
  }
}

// The value as the user wrote it, for messages: strings without quotes ("-5 MPa"), the rest as
// TOML.
std::string render(const toml::node& n) {
  if (auto s = n.as_string())
    return s->get();
  if (auto f = n.as_floating_point())
    return format_number(f->get());
  std::ostringstream os;
  print_value(os, n);
  std::string text = os.str();
  if (text.size() > 80)
    text = text.substr(0, 77) + "...";
  return text;
}

std::string range_text(const Range& r, double factor, std::string_view unit) {
  auto b = [&](double v) {
    std::string t = format_number(v / factor);
    if (!unit.empty() && unit != "1") // "1": a dimensionless number has no unit to show
      t += " " + std::string(unit);
    return t;
  };
  const bool no_lo = r.lo <= -1e299;
  const bool no_hi = r.hi >= 1e299;
  if (no_lo && no_hi)
    return "any value";
  if (no_hi)
    return std::string(r.lo_open ? "> " : ">= ") + b(r.lo);
  if (no_lo)
    return std::string(r.hi_open ? "< " : "<= ") + b(r.hi);
  return std::string("in ") + (r.lo_open ? "(" : "[") + b(r.lo) + ", " + b(r.hi) +
         (r.hi_open ? ")" : "]");
}

// The smallest non-zero magnitude in SI that is plausible for an input of this code written as a
// bare number (no unit), or 0 when every magnitude is. A rock stress, strength, modulus or
// stiffness below 1 kPa (resp. 1 kPa/m, 1 kN/m) and a density below 100 kg/m3 are not inputs of a
// rock model: "tensile_strength = 50" or "density = 2.6" is a forgotten unit (MPa, g/cm3), which
// would otherwise run silently as 50 Pa or 2.6 kg/m3. Writing the unit ("50 Pa") means it.
double smallest_plausible_bare(Dim dim) {
  switch (dim) {
  case Dim::stress:
  case Dim::stiffness_per_area:
  case Dim::stiffness:
  case Dim::force_per_length:
    return 1e3;
  case Dim::density:
    return 100.0;
  default:
    return 0.0;
  }
}

// The reason a bare number is taken for a forgotten unit, or "" when it is plausible.
std::string missing_unit_reason(double v, Dim dim) {
  const double lo = smallest_plausible_bare(dim);
  if (v == 0.0 || !(std::abs(v) < lo))
    return "";
  return "a number without a unit is in " + std::string(si_unit(dim)) + ", and " +
         format_number(v) + " " + std::string(si_unit(dim)) +
         " is implausibly small (non-zero, < " + format_number(lo) + " " +
         std::string(si_unit(dim)) +
         "): the unit is probably missing; write it (accepted: " + accepted_units(dim) + ")";
}

// "; line 3: name = \"ba" — the line of a syntax error as written, so the message shows the key
// even when the parser stopped inside its value (a truncated file). Control bytes are escaped, long
// lines cut; "" when the line does not exist or is empty.
std::string quoted_line(std::string_view text, std::size_t line) {
  std::size_t start = 0;
  for (std::size_t l = 1; l < line; ++l) {
    start = text.find('\n', start);
    if (start == std::string_view::npos)
      return "";
    ++start;
  }
  const std::size_t end = std::min(text.find('\n', start), text.size());
  const std::string_view raw = trim(text.substr(start, end - start));
  if (raw.empty())
    return "";
  // Bytes >= 0x80 are shown as they are only when the line is valid UTF-8 (µm, °), else escaped.
  bool utf8 = true;
  for (std::size_t i = 0; i < raw.size() && utf8;) {
    const auto u = static_cast<unsigned char>(raw[i]);
    const std::size_t n = u < 0x80           ? 1
                          : (u >> 5) == 0x6  ? 2
                          : (u >> 4) == 0xe  ? 3
                          : (u >> 3) == 0x1e ? 4
                                             : 0;
    utf8 = n > 0 && i + n <= raw.size();
    for (std::size_t k = 1; utf8 && k < n; ++k)
      utf8 = (static_cast<unsigned char>(raw[i + k]) >> 6) == 0x2;
    i += n;
  }
  std::string shown;
  for (char ch : raw.substr(0, 80)) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f || (u >= 0x80 && !utf8)) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      shown += buf;
    } else {
      shown += ch;
    }
  }
  if (raw.size() > 80)
    shown += "...";
  return "; line " + std::to_string(line) + ": " + shown;
}

bool in_range(double v, const Range& r) {
  if (r.lo_open ? !(v > r.lo) : !(v >= r.lo))
    return false;
  if (r.hi_open ? !(v < r.hi) : !(v <= r.hi))
    return false;
  return true;
}

} // namespace

std::string_view dim_name(Dim dim) {
  switch (dim) {
  case Dim::dimensionless:
    return "dimensionless number";
  case Dim::length:
    return "length";
  case Dim::stress:
    return "stress";
  case Dim::stiffness_per_area:
    return "stiffness per area";
  case Dim::stiffness:
    return "stiffness";
  case Dim::angle:
    return "angle";
  case Dim::velocity:
    return "velocity";
  case Dim::time:
    return "time";
  case Dim::density:
    return "density";
  case Dim::force_per_length:
    return "force per length";
  case Dim::strain_rate:
    return "strain rate";
  }
  return "quantity";
}

std::string_view si_unit(Dim dim) {
  const auto& u = units_of(dim).front().name;
  return u.empty() ? std::string_view("1") : u;
}

std::string accepted_units(Dim dim) {
  std::string out;
  for (const auto& u : units_of(dim)) {
    if (u.name.empty())
      continue;
    if (!out.empty())
      out += ", ";
    out += u.name;
  }
  return out.empty() ? std::string("no unit") : out;
}

std::string format_quantity(double value_si, Dim dim) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", value_si);
  const std::string_view unit = si_unit(dim);
  return unit == "1" ? std::string(buf) : std::string(buf) + " " + std::string(unit);
}

namespace {
// "a stress", "an angle": for messages.
std::string a_dim(Dim dim) {
  const std::string_view n = dim_name(dim);
  const bool vowel = std::string_view("aeiou").find(n.front()) != std::string_view::npos;
  return (vowel ? "an " : "a ") + std::string(n);
}
} // namespace

ParsedQuantity parse_quantity_with_unit(std::string_view text, Dim dim) {
  std::string_view s = trim(text);
  if (s.empty())
    throw std::invalid_argument("empty value; expected " + a_dim(dim) + " (" + accepted_units(dim) +
                                ")");
  // The number: from_chars also takes "inf"/"nan"/hex, which are not inputs, so demand a digit.
  std::size_t pos = 0;
  bool negative = false;
  if (s[0] == '+' || s[0] == '-') {
    negative = s[0] == '-';
    pos = 1;
  }
  if (pos >= s.size() || !(std::isdigit(static_cast<unsigned char>(s[pos])) || s[pos] == '.'))
    throw std::invalid_argument("'" + std::string(s) + "' does not start with a number");
  double number = 0.0;
  auto [end, ec] =
      std::from_chars(s.data() + pos, s.data() + s.size(), number, std::chars_format::general);
  if (ec == std::errc::result_out_of_range)
    throw std::invalid_argument("number '" + std::string(s) + "' is out of the range of a double");
  if (ec != std::errc())
    throw std::invalid_argument("'" + std::string(s) + "' is not a number");
  if (negative)
    number = -number;
  std::string_view unit =
      trim(std::string_view(end, static_cast<std::size_t>(s.data() + s.size() - end)));
  if (unit.empty()) {
    ParsedQuantity q; // a bare number is SI
    q.value_si = number;
    return q;
  }
  for (const auto& u : units_of(dim)) {
    if (u.name == unit) {
      if (!std::isfinite(number * u.factor))
        throw std::invalid_argument("'" + std::string(s) +
                                    "' overflows a double in SI: implausibly large; check the "
                                    "exponent and the unit");
      ParsedQuantity q;
      q.value_si = number * u.factor;
      q.factor = u.factor;
      q.unit = std::string(unit);
      return q;
    }
  }
  // A unit of another dimension is the likely mistake ("MPa" for a length): say which it is.
  for (Dim other : all_dims) {
    if (other == dim)
      continue;
    for (const auto& u : units_of(other)) {
      if (!u.name.empty() && u.name == unit)
        throw std::invalid_argument("unit '" + std::string(unit) + "' is " + a_dim(other) +
                                    " unit, expected " + a_dim(dim) + " (" + accepted_units(dim) +
                                    ")");
    }
  }
  if (dim == Dim::dimensionless)
    throw std::invalid_argument("unexpected unit '" + std::string(unit) +
                                "': this is a dimensionless number");
  throw std::invalid_argument("unknown unit '" + std::string(unit) + "' for " + a_dim(dim) +
                              " (accepted: " + accepted_units(dim) + ", or a bare number in " +
                              std::string(si_unit(dim)) + ")");
}

double parse_quantity(std::string_view text, Dim dim) {
  return parse_quantity_with_unit(text, dim).value_si;
}

// ---------------------------------------------------------------------------------------------

struct Case::Impl {
  std::string name;
  toml::table root;     // the file plus the overrides
  toml::table resolved; // root plus every default that was used
  std::set<std::string> used;
  std::set<std::string> skipped;
  std::map<std::string, std::string> overrides; // key -> "key=value" as given

  const toml::node* find(std::string_view key) const { return find_in(root, key); }

  static const toml::node* find_in(const toml::table& t, std::string_view key) {
    const toml::node* n = &t;
    for (const auto& part : split_key(key)) {
      const auto* tbl = n->as_table();
      if (!tbl)
        return nullptr;
      n = tbl->get(part);
      if (!n)
        return nullptr;
    }
    return n;
  }

  // Puts value at key inside t, creating intermediate tables. Returns false when a segment is not
  // a table.
  template <typename T> static bool put(toml::table& t, std::string_view key, T&& value) {
    auto parts = split_key(key);
    toml::table* cur = &t;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      toml::node* n = cur->get(parts[i]);
      if (!n) {
        cur->insert(parts[i], toml::table{});
        n = cur->get(parts[i]);
      }
      cur = n->as_table();
      if (!cur)
        return false;
    }
    cur->insert_or_assign(parts.back(), std::forward<T>(value));
    return true;
  }

  void record_default(std::string_view key, auto&& value) {
    if (!find_in(resolved, key))
      put(resolved, key, std::forward<decltype(value)>(value));
  }
};

Case::Case() : impl_(std::make_unique<Impl>()) {}
Case::Case(Case&&) noexcept = default;
Case& Case::operator=(Case&&) noexcept = default;
Case::Case(const Case& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Case::~Case() = default;

Case Case::load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file, std::ios::binary);
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw CaseError(file.string() + ": is a directory, expected a TOML case file");
  if (!in)
    throw CaseError(file.string() +
                    ": cannot open the case file: " + std::generic_category().message(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  return from_string(buf.str(), file.string(), overrides);
}

Case Case::from_string(std::string_view text, std::string name,
                       const std::vector<std::string>& overrides) {
  Case c;
  c.impl_->name = std::move(name);
  const std::string& file = c.impl_->name;
  if (text.find('\0') != std::string_view::npos) {
    // toml++ stops at a NUL; a binary file must not pass as a short valid one.
    std::size_t line =
        1 + static_cast<std::size_t>(std::count(
                text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find('\0')), '\n'));
    throw CaseError(file + ":" + std::to_string(line) +
                    ": TOML syntax error: NUL byte (this is a binary file, not a TOML case file)");
  }
  try {
    c.impl_->root = toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw CaseError(
        file + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column) +
        ": TOML syntax error: " + std::string(e.description()) + quoted_line(text, src.begin.line));
  }
  if (c.impl_->root.empty())
    throw CaseError(file + ":1: the case file has no keys (empty file?)");

  for (const auto& ov : overrides) {
    const auto eq = ov.find('=');
    if (eq == std::string::npos)
      throw CaseError(file + ": --set " + ov + ": expected key.path=value");
    std::string key(trim(std::string_view(ov).substr(0, eq)));
    std::string value(trim(std::string_view(ov).substr(eq + 1)));
    for (const auto& part : split_key(key)) {
      if (!valid_bare_key(part))
        throw CaseError(file + ": --set " + ov + ": '" + key +
                        "' is not a key path (letters, digits, '_' and '-' separated by '.')");
    }
    if (value.empty())
      throw CaseError(file + ": --set " + ov + ": empty value");
    // The value is TOML when it parses as TOML (number, bool, array, quoted string); otherwise it
    // is a string, which is what a quantity such as 50 MPa is.
    bool ok = false;
    try {
      toml::table tmp = toml::parse("v = " + value);
      if (toml::node* n = tmp.get("v")) {
        n->visit([&](auto&& v) { ok = Impl::put(c.impl_->root, key, v); });
      }
    } catch (const toml::parse_error&) {
      ok = Impl::put(c.impl_->root, key, value);
    }
    if (!ok)
      throw CaseError(file + ": --set " + ov + ": a parent of '" + key + "' is not a table");
    c.impl_->overrides[key] = ov;
  }
  c.impl_->resolved = c.impl_->root;
  return c;
}

const std::string& Case::name() const {
  return impl_->name;
}

bool Case::has(std::string_view key) const {
  return impl_->find(key) != nullptr;
}

const toml::node* Case::node(std::string_view key) const {
  return impl_->find(key);
}

std::string Case::location(std::string_view key) const {
  // An override of a key or of any parent table counts as coming from --set.
  std::string k(key);
  while (true) {
    auto it = impl_->overrides.find(k);
    if (it != impl_->overrides.end())
      return impl_->name + " (--set " + it->second + ")";
    auto dot = k.rfind('.');
    if (dot == std::string::npos)
      break;
    k.resize(dot);
  }
  if (const toml::node* n = impl_->find(key)) {
    if (n->source().begin.line > 0)
      return impl_->name + ":" + std::to_string(n->source().begin.line);
  }
  return impl_->name;
}

void Case::fail(std::string_view key, std::string_view reason) const {
  if (const toml::node* n = impl_->find(key))
    throw CaseError(location(key) + ": " + std::string(key) + " = " + render(*n) + ": " +
                    std::string(reason));
  throw CaseError(location(key) + ": " + std::string(key) + ": " + std::string(reason));
}

double Case::quantity(std::string_view key, Dim dim, std::optional<double> default_value,
                      Range range) {
  impl_->used.insert(std::string(key));
  const toml::node* n = impl_->find(key);
  if (!n) {
    if (!default_value)
      fail(key, "required key is missing (" + a_dim(dim) + " in " + accepted_units(dim) + ")");
    impl_->record_default(key, *default_value);
    return *default_value;
  }
  ParsedQuantity q;
  if (auto i = n->as_integer()) {
    q.value_si = static_cast<double>(i->get());
  } else if (auto f = n->as_floating_point()) {
    q.value_si = f->get();
  } else if (auto s = n->as_string()) {
    try {
      q = parse_quantity_with_unit(s->get(), dim);
    } catch (const std::invalid_argument& e) {
      fail(key, e.what());
    }
  } else {
    fail(key, "expected " + a_dim(dim) + " (a number in " + std::string(si_unit(dim)) +
                  " or a string with a unit: " + accepted_units(dim) + "), got " + type_name(*n));
  }
  if (!std::isfinite(q.value_si))
    fail(key, "must be a finite number");
  if (std::abs(q.value_si) > max_magnitude)
    fail(key, "magnitude " + format_number(q.value_si) + " " + std::string(si_unit(dim)) +
                  " is implausibly large (> 1e30 in SI); check the exponent and the unit");
  if (q.unit.empty()) {
    if (const std::string why = missing_unit_reason(q.value_si, dim); !why.empty())
      fail(key, why);
  }
  if (!in_range(q.value_si, range)) {
    const bool user_unit = !q.unit.empty() && q.factor != 1.0;
    fail(key, "must be " + range_text(range, user_unit ? q.factor : 1.0,
                                      user_unit ? std::string_view(q.unit) : si_unit(dim)));
  }
  return q.value_si;
}

std::vector<double> Case::quantity_list(std::string_view key, Dim dim,
                                        std::optional<std::vector<double>> default_value,
                                        Range range) {
  impl_->used.insert(std::string(key));
  const toml::node* n = impl_->find(key);
  if (!n) {
    if (!default_value)
      fail(key, "required key is missing (a list of " + std::string(dim_name(dim)) + " values)");
    toml::array arr;
    for (double v : *default_value)
      arr.push_back(v);
    impl_->record_default(key, std::move(arr));
    return *default_value;
  }
  std::vector<double> out;
  auto one = [&](const toml::node& e, const std::string& label) {
    double v = 0.0;
    ParsedQuantity q;
    if (auto i = e.as_integer()) {
      q.value_si = static_cast<double>(i->get());
    } else if (auto f = e.as_floating_point()) {
      q.value_si = f->get();
    } else if (auto s = e.as_string()) {
      try {
        q = parse_quantity_with_unit(s->get(), dim);
      } catch (const std::invalid_argument& ex) {
        fail(key, label + ex.what());
      }
    } else {
      fail(key, label + "expected " + a_dim(dim) + ", got " + type_name(e));
    }
    v = q.value_si;
    if (!std::isfinite(v))
      fail(key, label + "must be a finite number");
    if (std::abs(v) > max_magnitude)
      fail(key, label + "magnitude is implausibly large (> 1e30 in SI)");
    if (q.unit.empty()) {
      if (const std::string why = missing_unit_reason(v, dim); !why.empty())
        fail(key, label + why);
    }
    if (!in_range(v, range)) {
      const bool user_unit = !q.unit.empty() && q.factor != 1.0;
      fail(key, label + "must be " +
                    range_text(range, user_unit ? q.factor : 1.0,
                               user_unit ? std::string_view(q.unit) : si_unit(dim)));
    }
    out.push_back(v);
  };
  if (auto arr = n->as_array()) {
    if (arr->empty())
      fail(key, "the list is empty");
    for (std::size_t i = 0; i < arr->size(); ++i)
      one(*arr->get(i), "element " + std::to_string(i) + ": ");
  } else {
    one(*n, "");
  }
  return out;
}

std::int64_t Case::integer(std::string_view key, std::optional<std::int64_t> default_value,
                           std::int64_t lo, std::int64_t hi) {
  impl_->used.insert(std::string(key));
  const toml::node* n = impl_->find(key);
  if (!n) {
    if (!default_value)
      fail(key, "required key is missing (an integer)");
    impl_->record_default(key, *default_value);
    return *default_value;
  }
  std::int64_t v = 0;
  if (auto i = n->as_integer()) {
    v = i->get();
  } else if (auto f = n->as_floating_point()) {
    // 1e6 is a float in TOML; accept it when it is an exact integer.
    const double d = f->get();
    if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9.0e18)
      fail(key, "expected an integer");
    v = static_cast<std::int64_t>(d);
  } else {
    fail(key, "expected an integer, got " + type_name(*n));
  }
  if (v < lo || v > hi) {
    std::string r;
    if (lo == INT64_MIN)
      r = "<= " + std::to_string(hi);
    else if (hi == INT64_MAX)
      r = ">= " + std::to_string(lo);
    else
      r = "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    fail(key, "must be " + r);
  }
  return v;
}

std::vector<std::int64_t> Case::integer_list(std::string_view key,
                                             std::optional<std::vector<std::int64_t>> default_value,
                                             std::int64_t lo, std::int64_t hi) {
  impl_->used.insert(std::string(key));
  const toml::node* n = impl_->find(key);
  if (!n) {
    if (!default_value)
      fail(key, "required key is missing (a list of integers)");
    toml::array arr;
    for (auto v : *default_value)
      arr.push_back(v);
    impl_->record_default(key, std::move(arr));
    return *default_value;
  }
  std::vector<std::int64_t> out;
  auto one = [&](const toml::node& e, const std::string& label) {
    auto i = e.as_integer();
    if (!i)
      fail(key, label + "expected an integer, got " + type_name(e));
    if (i->get() < lo || i->get() > hi)
      fail(key, label + "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out.push_back(i->get());
  };
  if (auto arr = n->as_array()) {
    if (arr->empty())
      fail(key, "the list is empty");
    for (std::size_t i = 0; i < arr->size(); ++i)
      one(*arr->get(i), "element " + std::to_string(i) + ": ");
  } else {
    one(*n, "");
  }
  return out;
}

bool Case::boolean(std::string_view key, std::optional<bool> default_value) {
  impl_->used.insert(std::string(key));
  const toml::node* n = impl_->find(key);
  if (!n) {
    if (!default_value)
      fail(key, "required key is missing (true or false)");
    impl_->record_default(key, *default_value);
    return *default_value;
  }
  auto b = n->as_boolean();
  if (!b)
    fail(key, "expected true or false, got " + type_name(*n));
  return b->get();
}

std::string Case::string(std::string_view key, std::optional<std::string> default_value,
                         const std::vector<std::string>& choices) {
  impl_->used.insert(std::string(key));
  auto choice_list = [&] {
    std::string t;
    for (const auto& c : choices)
      t += (t.empty() ? "" : ", ") + c;
    return t;
  };
  const toml::node* n = impl_->find(key);
  if (!n) {
    if (!default_value)
      fail(key, choices.empty() ? std::string("required key is missing (a string)")
                                : "required key is missing (one of: " + choice_list() + ")");
    impl_->record_default(key, *default_value);
    return *default_value;
  }
  auto s = n->as_string();
  if (!s)
    fail(key, "expected a string, got " + type_name(*n));
  if (!choices.empty() && std::find(choices.begin(), choices.end(), s->get()) == choices.end())
    fail(key, "must be one of: " + choice_list());
  return s->get();
}

std::vector<std::string> Case::keys_under(std::string_view table_key) const {
  const toml::node* n = table_key.empty() ? &impl_->root : impl_->find(table_key);
  if (!n)
    return {};
  const auto* t = n->as_table();
  if (!t)
    fail(table_key, "expected a table, got " + type_name(*n));
  // toml++ keeps keys sorted; the file order is the order of their source lines (overrides, which
  // have no line, come last in key order).
  std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, std::string>> keys;
  for (auto&& [k, v] : *t) {
    std::uint32_t line = k.source().begin.line;
    keys.push_back(
        {{line == 0 ? UINT32_MAX : line, k.source().begin.column}, std::string(k.str())});
  }
  std::stable_sort(keys.begin(), keys.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  out.reserve(keys.size());
  for (auto& k : keys)
    out.push_back(std::move(k.second));
  return out;
}

void Case::skip(std::string_view key) {
  impl_->skipped.insert(std::string(key));
}

void Case::finish() const {
  std::vector<std::string> unknown;
  auto is_skipped = [&](const std::string& path) {
    std::string k = path;
    while (true) {
      if (impl_->skipped.count(k))
        return true;
      auto dot = k.rfind('.');
      if (dot == std::string::npos)
        return false;
      k.resize(dot);
    }
  };
  // Depth-first in file order so that the first unknown key reported is the first in the file.
  auto walk = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
    std::vector<std::pair<std::uint32_t, std::string>> keys;
    for (auto&& [k, v] : t)
      keys.push_back(
          {k.source().begin.line == 0 ? UINT32_MAX : k.source().begin.line, std::string(k.str())});
    std::stable_sort(keys.begin(), keys.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [line, k] : keys) {
      (void)line;
      const std::string path = prefix.empty() ? k : prefix + "." + k;
      const toml::node* n = t.get(k);
      if (impl_->used.count(path) || is_skipped(path))
        continue;
      if (const auto* sub = n->as_table()) {
        if (sub->empty())
          unknown.push_back(path);
        else
          self(self, *sub, path);
      } else {
        unknown.push_back(path);
      }
    }
  };
  walk(walk, impl_->root, "");
  if (unknown.empty())
    return;
  const std::string& key = unknown.front();
  std::string reason = "unknown key";
  std::size_t best = SIZE_MAX;
  std::string suggestion;
  for (const auto& u : impl_->used) {
    std::size_t d = edit_distance(u, key);
    if (d < best) {
      best = d;
      suggestion = u;
    }
  }
  // Up to a third of the key's length in edits is a typo rather than a different key.
  if (!suggestion.empty() && best <= std::max<std::size_t>(2, key.size() / 3))
    reason += " (did you mean '" + suggestion + "'?)";
  if (unknown.size() > 1)
    reason += "; " + std::to_string(unknown.size() - 1) + " more unknown key" +
              (unknown.size() > 2 ? "s" : "") + " after it";
  fail(key, reason);
}

std::string Case::resolved_toml() const {
  std::ostringstream os;
  os << "# Resolved case: " << impl_->name << " with every default filled in (SI units for\n"
     << "# defaults). Generated by stratum " << STRATUM_VERSION << ".\n";
  for (const auto& [k, v] : impl_->overrides)
    os << "# --set " << v << "\n";
  print_table(os, impl_->resolved, "");
  return os.str();
}

} // namespace stratum::driver
