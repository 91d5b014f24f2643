#pragma once
// Reading a TOML table key by key with errors that say where (file:line:col),
// which key, what was found and what would be valid. Every key read is marked;
// `finish()` turns any key left unread into an error, so a typo in a scenario
// file is never silently ignored.
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/vec3.hpp"

namespace demix {

class TomlReader {
 public:
  TomlReader(const toml::table& table, std::string path, std::string file);

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  bool has(const std::string& key) const { return table_.contains(key); }

  // Numbers (integers are accepted where a real is expected).
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  std::optional<double> maybe_number(const std::string& key) const;
  std::int64_t integer(const std::string& key, std::int64_t fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     const std::string& fallback) const;
  Vec3 vec3(const std::string& key) const;
  Vec3 vec3(const std::string& key, Vec3 fallback) const;
  std::vector<double> numbers(const std::string& key) const;
  std::vector<std::string> strings(const std::string& key) const;

  std::optional<TomlReader> table(const std::string& key) const;
  // Array of tables ([[key]] blocks or an inline array of tables).
  std::vector<TomlReader> tables(const std::string& key) const;
  const toml::node* node(const std::string& key) const;

  // Checks: raise InputError naming the key and value.
  void require(const std::string& key) const;
  void fail(const std::string& key, const std::string& message) const;
  [[noreturn]] void fail_here(const std::string& message) const;
  void positive(const std::string& key, double v) const;
  void non_negative(const std::string& key, double v) const;
  void in_range(const std::string& key, double v, double lo, bool lo_open, double hi, bool hi_open) const;

  // Raise an error for the first key that was never read.
  void finish(const std::vector<std::string>& also_valid = {}) const;

  SourcePlace place(const std::string& key) const;

 private:
  const toml::node& get(const std::string& key) const;
  std::string qualified(const std::string& key) const;

  const toml::table& table_;
  std::string path_;
  std::string file_;
  mutable std::set<std::string> read_;
};

// The value of a TOML number node (integer or float) as a double.
double number_of(const toml::node& n);
// Render a TOML value for an error message.
std::string describe(const toml::node& n);

}  // namespace demix
