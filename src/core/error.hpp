#pragma once
// Errors a user can act on. An InputError carries where the bad input is
// (file:line:column and the key) so that every layer can report it the same way.
#include <stdexcept>
#include <string>

namespace demix {

struct SourcePlace {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;  // dotted path, e.g. "stage[2].end.time"
};

class InputError : public std::runtime_error {
 public:
  InputError(SourcePlace place, const std::string& message)
      : std::runtime_error(format(place, message)), place_(std::move(place)) {}
  const SourcePlace& place() const { return place_; }

 private:
  static std::string format(const SourcePlace& p, const std::string& m) {
    std::string s = p.file;
    if (p.line > 0) {
      s.append(":").append(std::to_string(p.line)).append(":").append(std::to_string(p.column));
    }
    if (!s.empty()) s += ": ";
    if (!p.key.empty()) {
      s.append("key '").append(p.key).append("': ");
    }
    s.append(m);
    return s;
  }
  SourcePlace place_;
};

// A run that cannot go on (a particle that cannot be placed, a non-finite value).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Output that could not be written (full disk, unwritable folder): the state
// is still good, so a run that stops on it tries to leave a checkpoint.
class OutputError : public RunError {
 public:
  using RunError::RunError;
};

}  // namespace demix
