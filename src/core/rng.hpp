#pragma once
// Seeded random numbers with results that do not depend on the standard
// library's distribution implementations: same scenario and seed, same run.
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>

namespace demix {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  // The engine's full state as text (the standard's portable form), for checkpoints.
  std::string state() const {
    std::ostringstream s;
    s << engine_;
    return s.str();
  }
  void set_state(const std::string& text) {
    std::istringstream s(text);
    s >> engine_;
  }
  // Standard normal by Box-Muller (one value per call; simple and portable).
  double normal() {
    double u = uniform();
    while (u <= 0) u = uniform();
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * 3.14159265358979323846 * uniform());
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace demix
