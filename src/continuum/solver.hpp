#pragma once
// Finite-volume solver of advection, segregation and diffusion of N species
// of a granular mixture (N >= 2), on a Grid with a Flow:
//
//   d phi_k/dt + div(F c_k) + div(Phi sum_j s_kj c_k c_j e) - div(Phi D grad c_k) = 0
//
// phi_k = partial volume fraction of species k (its solid volume per unit
// volume), Phi = sum_k phi_k the solid fraction, c_k = phi_k / Phi the
// concentrations (summing to one). The segregation flux is Gray & Ancey's
// (2011) multi-component form: species k drifts along the unit direction e
// ("up") relative to species j at the velocity s_kj c_j, with s_jk = -s_kj;
// for two species it is Gray & Thornton's (2005) S phi (1 - phi). Each
// s_kj = velocity + shear_coefficient * gamma_dot, so that Fan et al.'s
// (2014) shear-driven form w = S gamma_dot (1 - c) is shear_coefficient = S,
// and study 001's segregation velocity (percolation plus kinetic sieving) is
// velocity + shear_coefficient * gamma_dot. The diffusivity is
// D = diffusion + diffusion_shear * gamma_dot * dbar^2, dbar = sum_k c_k d_k
// (Fan et al. 2014: diffusion_shear = 0.042).
//
// Discretisation (docs/continuum.md): cell averages, fluxes through faces.
// Advection is upwind in c; the segregation flux through a face takes the
// rising species from the cell below the face and the sinking one from the
// cell above (the product c_k^below c_j^above vanishes when either is
// absent, which keeps every c_k in [0, 1]); diffusion is central. Scheme
// `upwind`: cell values, forward Euler, first order. Scheme `muscl`: face
// values reconstructed with van Leer's limiter, SSP Runge-Kutta 2 (Shu &
// Osher 1988), second order on smooth profiles. Every face flux is added to
// one cell and subtracted from the other, and the pair fluxes of each
// species pair cancel, so the volume of each species is conserved to
// round-off (what leaves through open faces is counted in `outflow`). The
// time step keeps every phi_k >= 0: dt <= cfl Phi V / (sum of the cell's
// outgoing rate coefficients).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "continuum/flow.hpp"
#include "continuum/grid.hpp"

namespace demix::continuum {

struct PairSegregation {
  int rising = 0, sinking = 1;    // species indices: `rising` moves along e relative to `sinking`
  double velocity = 0;            // m/s
  double shear_coefficient = 0;   // m: adds shear_coefficient * gamma_dot (m/s)
};

struct Transport {
  int species = 2;
  std::vector<double> diameter;      // m, per species (for dbar); empty: only diffusion_shear = 0 allowed
  std::vector<PairSegregation> pairs;
  double diffusion = 0;              // m^2/s
  double diffusion_shear = 0;        // (-): D += diffusion_shear * gamma_dot * dbar^2
  double up_x = 0, up_z = 1;         // unit direction e of the rising species
};

enum class Scheme { Upwind, Muscl };

struct SolverOptions {
  Scheme scheme = Scheme::Upwind;
  // Fraction of the positivity-preserving step; 0: 0.9 for upwind (forward
  // Euler keeps phi >= 0 up to 1), 0.45 for muscl (the reconstructed face
  // values reach twice the cell's, and Runge-Kutta's stages each need the bound).
  double cfl = 0;
  double max_dt = std::numeric_limits<double>::infinity();
  double fixed_dt = 0; // > 0: this step (capped by the positivity bound all the same)
  int threads = 1;     // threads (core/parallel.hpp); any count gives the same bits
};

class Solver {
 public:
  Solver(Grid g, Flow f, Transport t, SolverOptions o);

  // Partial volume fractions per species, each a vector over the cells.
  void set_state(const std::vector<std::vector<double>>& phi);
  // What enters through open faces where the flow comes in: partial volume
  // fractions per species (all zero: empty space, as above a silo's charge).
  void set_inflow(std::vector<double> phi_in);
  void advance_to(double t);

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  const Grid& grid() const { return grid_; }
  const Flow& flow() const { return flow_; }
  const Transport& transport() const { return transport_; }
  int species() const { return ns_; }
  double phi(int species, int c) const { return phi_[c * ns_ + species]; }
  double solid_fraction(int c) const;
  double concentration(int species, int c) const;
  // Solid volume of each species in the domain, and what left and entered
  // through open faces (m^3; Cartesian grids: times their depth).
  std::vector<double> volumes() const;
  const std::vector<double>& outflow() const { return outflow_; }
  const std::vector<double>& inflowed() const { return inflowed_; }

 private:
  struct OpenFace {   // on the edge of the domain or of the mask, crossed by the flow
    int c;
    double outflux;   // base volume flux out of the domain (< 0: in)
    int side;         // 0 west, 1 east, 2 south, 3 north: which face values of c
  };
  template <int NS>
  void rates(const std::vector<double>& phi, double t);
  template <int NS>
  void reconstruct(const std::vector<double>& phi);
  template <int NS>
  void step(double t_end);

  Grid grid_;
  Flow flow_;
  Transport transport_;
  SolverOptions options_;
  int ns_ = 2;
  std::vector<double> area_x_, area_z_;  // face areas by column
  std::vector<std::uint8_t> inside_;
  std::vector<OpenFace> open_;
  // Per cell, species interleaved (c * ns + k).
  std::vector<double> phi_, stage_, rate_, conc_;
  std::vector<double> capacity_;  // per cell: outgoing rate per unit concentration, any species
  std::vector<double> face_[4];  // face values west, east, south, north (muscl)
  std::vector<double> total_, volume_, dbar_;
  std::vector<double> inflow_, outflow_, inflowed_, out_rate_, in_rate_;
  double dt_limit_ = 0;
  double time_ = 0;
  std::int64_t steps_ = 0;
};

}  // namespace demix::continuum
