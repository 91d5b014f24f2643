#pragma once
// Species (materials) and the table of interaction parameters for every pair
// of species. Walls carry a species too, so particle-wall pairs live in the same
// table as particle-particle pairs: study 003's 15 parameters (mu_s, mu_r, e for
// pellet-pellet, sinter-sinter, pellet-sinter, pellet-geometry,
// sinter-geometry) are five rows of it.
#include <string>
#include <vector>

namespace demix {

struct Species {
  std::string name;
  double density = 0;         // kg/m^3 (0 allowed for wall-only species)
  double youngs_modulus = 0;  // Pa
  double poisson_ratio = 0;   // -
};

enum class NormalLaw { HertzMindlin, Linear };
enum class RollingLaw { None, ConstantTorque, Epsd };

const char* to_string(NormalLaw law);
const char* to_string(RollingLaw law);

// What a user writes for a pair (or for the default).
struct PairInput {
  NormalLaw law = NormalLaw::HertzMindlin;
  double restitution = 0.5;
  double friction = 0.5;  // sliding (Coulomb) coefficient mu_s
  RollingLaw rolling = RollingLaw::None;
  double rolling_friction = 0.0;  // mu_r
  double rolling_damping = 0.3;   // eta_r of Ai et al. (2011) model C
  // Linear law only: a stiffness, or a collision time from which each contact
  // derives its stiffness from its own effective mass.
  double stiffness = 0;                           // N/m
  double collision_time = 0;                      // s
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_t / k_n
};

// Precomputed constants for the inner loop.
struct PairParams {
  NormalLaw law = NormalLaw::HertzMindlin;
  RollingLaw rolling = RollingLaw::None;
  double e_star = 0, g_star = 0;  // effective Young's and shear moduli
  double beta = 0;                // ln e / sqrt(ln^2 e + pi^2), negative
  double friction = 0, rolling_friction = 0, rolling_damping = 0;
  double stiffness = 0, collision_time = 0, kt_ratio = 0;
  double log_e = 0;
  double gt_over_gn = 0;  // sqrt(4 G* / E*): Hertz tangential over normal damping
};

class MaterialTable {
 public:
  explicit MaterialTable(std::vector<Species> species = {});

  int add_species(const Species& s);
  int find(const std::string& name) const;  // -1 when absent
  const Species& species(int i) const { return species_[i]; }
  int count() const { return static_cast<int>(species_.size()); }

  void set_default(const PairInput& p) { default_ = p; }
  void set_pair(int a, int b, const PairInput& p);
  // Resolve inputs into PairParams for all pairs; call after the last change.
  void finalize();

  // Pairs of species whose parameters are the same to the bit share one law
  // (a bidisperse mixture of one material: every particle pair), so that the
  // contact loops can broadcast it to a whole SIMD group without gathering
  // (pair_batch.hpp, wall_batch.hpp). pair() returns that shared object.
  const PairParams& pair(int a, int b) const { return laws_[law_id_[a * count() + b]]; }
  int law_id(int a, int b) const { return law_id_[a * count() + b]; }
  const PairParams& law(int id) const { return laws_[id]; }
  int law_count() const { return static_cast<int>(laws_.size()); }
  const PairInput& input(int a, int b) const;

 private:
  std::vector<Species> species_;
  PairInput default_;
  std::vector<int> has_input_;
  std::vector<PairInput> inputs_;
  std::vector<PairParams> laws_;  // the distinct laws
  std::vector<int> law_id_;       // species pair a * count() + b -> its law in laws_
};

// Effective moduli of two bodies in contact (Johnson 1985; as used by EDEM and
// LIGGGHTS): 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2,
// 1/G* = 2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2.
double effective_youngs(const Species& a, const Species& b);
double effective_shear(const Species& a, const Species& b);

// Rayleigh time step for a sphere (e.g. Li, Xu & Thornton 2005):
// T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), with G = E / (2 (1 + nu)).
double rayleigh_time(double radius, const Species& s);

}  // namespace demix
