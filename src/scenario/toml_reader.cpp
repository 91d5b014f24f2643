#include "scenario/toml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fmt/format.h"
#include "fmt/ranges.h"

namespace demix {

double number_of(const toml::node& n) {
  // An integer beyond 2^53 has no exact double, and toml++ then gives no
  // value<double>(); take the integer as it is.
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.as_floating_point()->get();
}

std::string describe(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string()) {
    s << '"' << n.as_string()->get() << '"';
  } else if (n.is_table()) {
    s << "a table";
  } else if (n.is_array()) {
    s << *n.as_array();
  } else {
    n.visit([&](auto&& v) { s << v; });
  }
  return s.str();
}

TomlReader::TomlReader(const toml::table& table, std::string path, std::string file)
    : table_(table), path_(std::move(path)), file_(std::move(file)) {}

std::string TomlReader::qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

SourcePlace TomlReader::place(const std::string& key) const {
  SourcePlace p;
  p.file = file_;
  p.key = key.empty() ? path_ : qualified(key);
  const toml::node* n = key.empty() ? &table_ : table_.get(key);
  if (n) {
    p.line = static_cast<int>(n->source().begin.line);
    p.column = static_cast<int>(n->source().begin.column);
  } else {
    p.line = static_cast<int>(table_.source().begin.line);
    p.column = static_cast<int>(table_.source().begin.column);
  }
  return p;
}

void TomlReader::fail(const std::string& key, const std::string& message) const {
  throw InputError(place(key), message);
}

void TomlReader::fail_here(const std::string& message) const {
  // Errors about the table as a whole are mostly "exactly one of these keys":
  // a misspelling of one of them is the likelier cause.
  for (auto&& [k, v] : table_) {
    const std::string key(k.str());
    if (read_.count(key) || asked_.count(key)) continue;
    const std::string meant = nearest_key(key, std::vector<std::string>(asked_.begin(), asked_.end()));
    if (!meant.empty()) unknown(key, fmt::format("did you mean '{}'? (without it: {})", meant, message));
  }
  throw InputError(place(""), message);
}

std::vector<std::string> TomlReader::offered(const std::vector<std::string>& also_valid) const {
  std::set<std::string> keys(read_.begin(), read_.end());
  keys.insert(asked_.begin(), asked_.end());
  keys.insert(also_valid.begin(), also_valid.end());
  std::vector<std::string> out;
  for (const std::string& k : keys)
    if (!withheld_.count(k)) out.push_back(k);
  return out;
}

std::string TomlReader::misspelling_of(const std::string& wanted) const {
  std::string best;
  std::size_t best_d = 0;
  for (auto&& [k, v] : table_) {
    const std::string key(k.str());
    if (read_.count(key) || asked_.count(key)) continue;
    if (nearest_key(key, {wanted}).empty()) continue;
    const std::size_t d = edit_distance(key, wanted);
    if (best.empty() || d < best_d) best = key, best_d = d;
  }
  return best;
}

void TomlReader::unknown(const std::string& key, const std::string& why,
                         const std::vector<std::string>& also_valid) const {
  const toml::node& v = *table_.get(key);
  if (!why.empty()) fail(key, fmt::format("unknown key (value {}); {}", describe(v), why));
  const std::vector<std::string> valid = offered(also_valid);
  const std::string meant = nearest_key(key, valid);
  const std::string list = valid.empty() ? std::string("(none)") : fmt::format("{}", fmt::join(valid, ", "));
  if (!meant.empty())
    fail(key, fmt::format("unknown key (value {}); did you mean '{}'? (valid keys here are: {})", describe(v), meant,
                          list));
  fail(key, fmt::format("unknown key (value {}); valid keys here are: {}", describe(v), list));
  throw std::logic_error("unreachable");
}

std::size_t edit_distance(const std::string& a_in, const std::string& b_in) {
  // Optimal string alignment (Damerau's transposition, each substring edited once).
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string a = lower(a_in), b = lower(b_in);
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string nearest_key(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = 0;
  for (const std::string& c : candidates) {
    const std::size_t allowed = c.size() <= 4 ? 1 : c.size() <= 8 ? 2 : 3;
    const std::size_t d = edit_distance(key, c);
    if (d > allowed || (!best.empty() && d >= best_d)) continue;
    best = c;
    best_d = d;
  }
  return best;
}

bool TomlReader::has(const std::string& key) const {
  asked_.insert(key);
  return table_.contains(key);
}

void TomlReader::withhold(const std::vector<std::string>& keys) const { withheld_.insert(keys.begin(), keys.end()); }

const toml::node* TomlReader::node(const std::string& key) const {
  read_.insert(key);
  return table_.get(key);
}

const toml::node& TomlReader::get(const std::string& key) const {
  const toml::node* n = node(key);
  if (!n) {
    // A misspelt required key looks missing: name the misspelling where it is.
    const std::string typo = misspelling_of(key);
    if (!typo.empty()) unknown(typo, fmt::format("did you mean '{}'? ('{}' is required here and missing)", key, key));
    fail(key, "is required but missing");
  }
  return *n;
}

void TomlReader::require(const std::string& key) const { (void)get(key); }

double TomlReader::number(const std::string& key) const {
  const toml::node& n = get(key);
  if (!n.is_number()) fail(key, fmt::format("expected a number, found {}", describe(n)));
  const double v = number_of(n);
  if (!std::isfinite(v)) fail(key, fmt::format("must be a finite number, found {}", describe(n)));
  return v;
}

double TomlReader::number(const std::string& key, double fallback) const {
  return has(key) ? number(key) : (read_.insert(key), fallback);
}

std::optional<double> TomlReader::maybe_number(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return number(key);
}

std::int64_t TomlReader::integer(const std::string& key, std::int64_t fallback) const {
  if (!has(key)) return read_.insert(key), fallback;
  const toml::node& n = get(key);
  if (!n.is_integer()) fail(key, fmt::format("expected an integer, found {}", describe(n)));
  return *n.value<std::int64_t>();
}

bool TomlReader::boolean(const std::string& key, bool fallback) const {
  if (!has(key)) return read_.insert(key), fallback;
  const toml::node& n = get(key);
  if (!n.is_boolean()) fail(key, fmt::format("expected true or false, found {}", describe(n)));
  return *n.value<bool>();
}

std::string TomlReader::string(const std::string& key) const {
  const toml::node& n = get(key);
  if (!n.is_string()) fail(key, fmt::format("expected a string, found {}", describe(n)));
  return n.as_string()->get();
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : (read_.insert(key), fallback);
}

std::string TomlReader::choice(const std::string& key, const std::vector<std::string>& allowed,
                               const std::string& fallback) const {
  const std::string v = fallback.empty() ? string(key) : string(key, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  fail(key, fmt::format("\"{}\" is not valid; expected one of: {}", v, fmt::join(allowed, ", ")));
  return v;
}

std::vector<double> TomlReader::numbers(const std::string& key) const {
  const toml::node& n = get(key);
  const toml::array* a = n.as_array();
  if (!a) fail(key, fmt::format("expected an array of numbers, found {}", describe(n)));
  std::vector<double> out;
  for (const auto& e : *a) {
    if (!e.is_number()) fail(key, fmt::format("expected an array of numbers, found element {}", describe(e)));
    const double v = number_of(e);
    if (!std::isfinite(v)) fail(key, fmt::format("must hold finite numbers, found {}", describe(e)));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> TomlReader::strings(const std::string& key) const {
  const toml::node& n = get(key);
  const toml::array* a = n.as_array();
  if (!a) fail(key, fmt::format("expected an array of strings, found {}", describe(n)));
  std::vector<std::string> out;
  for (const auto& e : *a) {
    if (!e.is_string()) fail(key, fmt::format("expected an array of strings, found element {}", describe(e)));
    out.push_back(e.as_string()->get());
  }
  return out;
}

Vec3 TomlReader::vec3(const std::string& key) const {
  const std::vector<double> v = numbers(key);
  if (v.size() != 3) fail(key, fmt::format("expected three numbers [x, y, z], found {}", describe(get(key))));
  return {v[0], v[1], v[2]};
}

Vec3 TomlReader::vec3(const std::string& key, Vec3 fallback) const {
  return has(key) ? vec3(key) : (read_.insert(key), fallback);
}

std::optional<TomlReader> TomlReader::table(const std::string& key) const {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (!n->is_table()) fail(key, fmt::format("expected a table, found {}", describe(*n)));
  return TomlReader(*n->as_table(), qualified(key), file_);
}

std::vector<TomlReader> TomlReader::tables(const std::string& key) const {
  std::vector<TomlReader> out;
  const toml::node* n = node(key);
  if (!n) return out;
  if (n->is_table()) {  // a single [key] where [[key]] was meant is accepted as one entry
    out.emplace_back(*n->as_table(), qualified(key) + "[0]", file_);
    return out;
  }
  const toml::array* a = n->as_array();
  if (!a) fail(key, fmt::format("expected one or more tables ([[{}]]), found {}", key, describe(*n)));
  int i = 0;
  for (const auto& e : *a) {
    if (!e.is_table()) fail(key, fmt::format("expected tables, found element {}", describe(e)));
    out.emplace_back(*e.as_table(), fmt::format("{}[{}]", qualified(key), i++), file_);
  }
  return out;
}

void TomlReader::positive(const std::string& key, double v) const {
  if (!(v > 0)) fail(key, fmt::format("must be positive, found {}", v));
}

void TomlReader::non_negative(const std::string& key, double v) const {
  if (!(v >= 0)) fail(key, fmt::format("must be zero or positive, found {}", v));
}

void TomlReader::in_range(const std::string& key, double v, double lo, bool lo_open, double hi, bool hi_open) const {
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok)
    fail(key, fmt::format("{} is outside the valid range {}{}, {}{}", v, lo_open ? "(" : "[", lo, hi,
                          hi_open ? ")" : "]"));
}

void TomlReader::finish(const std::vector<std::string>& also_valid) const {
  for (auto&& [k, v] : table_) {
    const std::string key(k.str());
    if (read_.count(key)) continue;
    if (std::find(also_valid.begin(), also_valid.end(), key) != also_valid.end()) continue;
    unknown(key, "", also_valid);
  }
}

}  // namespace demix
