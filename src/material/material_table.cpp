#include "material/material_table.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>

namespace demix {

const char* to_string(NormalLaw law) { return law == NormalLaw::HertzMindlin ? "hertz_mindlin" : "linear"; }
const char* to_string(RollingLaw law) {
  switch (law) {
    case RollingLaw::None:
      return "none";
    case RollingLaw::ConstantTorque:
      return "constant_torque";
    case RollingLaw::Epsd:
      return "epsd";
  }
  return "?";
}

MaterialTable::MaterialTable(std::vector<Species> species) : species_(std::move(species)) {}

int MaterialTable::add_species(const Species& s) {
  species_.push_back(s);
  return count() - 1;
}

int MaterialTable::find(const std::string& name) const {
  for (int i = 0; i < count(); ++i)
    if (species_[i].name == name) return i;
  return -1;
}

void MaterialTable::set_pair(int a, int b, const PairInput& p) {
  const int n = count();
  if (static_cast<int>(inputs_.size()) != n * n) {
    inputs_.assign(n * n, PairInput{});
    has_input_.assign(n * n, 0);
  }
  inputs_[a * n + b] = inputs_[b * n + a] = p;
  has_input_[a * n + b] = has_input_[b * n + a] = 1;
}

const PairInput& MaterialTable::input(int a, int b) const {
  const int n = count();
  if (static_cast<int>(has_input_.size()) == n * n && has_input_[a * n + b]) return inputs_[a * n + b];
  return default_;
}

double effective_youngs(const Species& a, const Species& b) {
  return 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

double effective_shear(const Species& a, const Species& b) {
  return 1.0 / (2 * (2 - a.poisson_ratio) * (1 + a.poisson_ratio) / a.youngs_modulus +
                2 * (2 - b.poisson_ratio) * (1 + b.poisson_ratio) / b.youngs_modulus);
}

double rayleigh_time(double radius, const Species& s) {
  const double g = s.youngs_modulus / (2 * (1 + s.poisson_ratio));
  return std::numbers::pi * radius * std::sqrt(s.density / g) / (0.1631 * s.poisson_ratio + 0.8766);
}

namespace {

// The same to the bit (not ==, which takes -0 for 0): a shared law must give
// every contact the numbers its own would have.
bool same_bits(const PairParams& a, const PairParams& b) {
  auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  return a.law == b.law && a.rolling == b.rolling && bits(a.e_star) == bits(b.e_star) &&
         bits(a.g_star) == bits(b.g_star) && bits(a.beta) == bits(b.beta) && bits(a.friction) == bits(b.friction) &&
         bits(a.rolling_friction) == bits(b.rolling_friction) && bits(a.rolling_damping) == bits(b.rolling_damping) &&
         bits(a.stiffness) == bits(b.stiffness) && bits(a.collision_time) == bits(b.collision_time) &&
         bits(a.kt_ratio) == bits(b.kt_ratio) && bits(a.log_e) == bits(b.log_e) &&
         bits(a.gt_over_gn) == bits(b.gt_over_gn);
}

}  // namespace

void MaterialTable::finalize() {
  const int n = count();
  laws_.clear();
  law_id_.assign(n * n, 0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const PairInput& in = input(a, b);
      PairParams p;
      p.law = in.law;
      p.rolling = in.rolling;
      p.e_star = effective_youngs(species_[a], species_[b]);
      p.g_star = effective_shear(species_[a], species_[b]);
      p.log_e = std::log(in.restitution);
      // Tsuji et al. (1992) / EDEM: beta = ln e / sqrt(ln^2 e + pi^2).
      p.beta = p.log_e / std::sqrt(p.log_e * p.log_e + std::numbers::pi * std::numbers::pi);
      p.friction = in.friction;
      p.rolling_friction = in.rolling_friction;
      p.rolling_damping = in.rolling_damping;
      p.stiffness = in.stiffness;
      p.collision_time = in.collision_time;
      p.kt_ratio = in.tangential_stiffness_ratio;
      p.gt_over_gn = std::sqrt(4 * p.g_star / p.e_star);
      int id = 0;
      while (id < law_count() && !same_bits(laws_[id], p)) ++id;
      if (id == law_count()) laws_.push_back(p);
      law_id_[a * n + b] = id;
    }
}

}  // namespace demix
