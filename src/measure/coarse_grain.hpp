#pragma once
// Coarse-grained continuum fields from particles (docs/measures.md,
// "coarse_grain"): solid fraction, density, each species' share of the solid
// volume, velocity, shear rate and (Cartesian grids, optionally) stress, as
// cell averages on a grid, accumulated over the samples of a time window.
//
// The method is that of Weinhart et al. (2012, "From discrete particles to
// continuum fields near a boundary") as MercuryDPM's MercuryCG implements
// it: each particle's mass is spread by a Gaussian of standard deviation w
// cut off at c = 3 w by default, normalised over what is left. Here the
// kernel is integrated over each cell (a cell average, not a point value),
// and normalised over its whole support, so the cells' masses add up to the
// particles' mass to round-off. Cartesian grids: the kernel is a product of
// truncated 1D Gaussians along the resolved axes (those with more than one
// cell), integrated by erf differences; along an averaged axis (one cell) a
// particle counts when its centre lies in the slab. Axisymmetric (r, z)
// grids: the kernel is the 3D Gaussian averaged over the azimuth, whose
// radial part is Rice's distribution (r/w^2) exp(-(r^2 + r_i^2)/(2 w^2))
// I0(r r_i / w^2), integrated over each ring by Gauss-Legendre quadrature,
// so that a uniform bed reads uniform up to the axis.
//
// Fields: density = mass / cell volume; solid fraction = particle volume /
// cell volume; velocity = momentum / mass (Goldhirsch 2010's choice, which
// conserves mass and momentum); the cell's position is its particles'
// mass-weighted centroid, at which the velocity is exact for any linear
// velocity field. The velocity gradient is the least-squares fit of the
// neighbouring cells' velocities against their centroids, so a rigid
// rotation gives zero shear rate and a simple shear its rate, for any
// packing. Shear rate: sqrt(2 D':D'), D' the deviatoric part of the strain
// rate D = (grad v + grad v^T)/2 (cylindrical components on r-z grids).
// Stress (compressive positive): kinetic sum_i m_i v'_i v'_i W_i / V, v' the
// velocity relative to the cell's mean, plus contact sum_c f_c (x) b_c / V
// spread along the branch vector b (from the partner's centre or the wall's
// contact point to the particle's centre; Weinhart et al. 2012's line
// integral, by 4-point Gauss-Legendre). The contact census records normal
// forces only, so the contact part holds the normal forces' share.
#include <array>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "measure/snapshot.hpp"

namespace demix {

enum class CgGeometry { Cartesian, Axisymmetric };
enum class CgKernel { Gauss, Bins };

struct CoarseGrainSpec {
  CgGeometry geometry = CgGeometry::Cartesian;
  CgKernel kernel = CgKernel::Gauss;
  // Cartesian: the grid's lower corner and axes u, v, w (orthonormal), cells
  // and cell sizes along each; an axis with one cell is averaged over its slab.
  Vec3 origin;
  Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  int cells[3] = {1, 1, 1};
  double cell[3] = {0.01, 0.01, 0.01};
  // Axisymmetric: a point on the axis and its direction; r in [0, r_cells dr),
  // z (along the axis from base) in [z_min, z_min + z_cells dz).
  Vec3 base, axis{0, 0, 1};
  double z_min = 0;
  double width = 0.005;   // Gaussian standard deviation w (m)
  double cutoff = 3;      // in widths
  bool stress = false;    // Cartesian only
  double min_solid_fraction = 0.05;  // cells below it neither hold a velocity gradient nor lend to one
  double window = 0;      // s: samples averaged together (0: each sample alone)
  double start = 0;       // s: windows start here
  int species = 0;        // species in the scenario (all count in the solid fraction)
  bool resolved(int a) const { return cells[a] > 1; }
};

// One field: cell averages over the samples of a window. Cells in row-major
// order, u fastest (Cartesian: index iu + nu (iv + nv iw); axisymmetric:
// ir + nr iz). Velocities in the grid's axes (u, v, w) or (r, theta, z).
struct CgField {
  int count = 0;        // cells
  int samples = 0;
  std::vector<double> volume;          // cell volume (m^3)
  std::vector<double> density;         // kg/m^3
  std::vector<double> solid_fraction;
  std::vector<std::vector<double>> fraction;  // per species: share of the solid volume (nan where empty)
  std::vector<Vec3> velocity;          // m/s (nan where empty)
  std::vector<Vec3> centroid;          // resolved coordinates of the mass centroid (m)
  std::vector<double> shear_rate;      // 1/s (nan where no gradient)
  std::vector<std::array<double, 6>> stress;  // uu, vv, ww, uv, uw, vw (Pa), with stress = true
  double mass = 0;                     // sum of density * volume (kg)
};

class CoarseGrainer {
 public:
  CoarseGrainer(const CoarseGrainSpec& spec, int species);
  void add(const Snapshot& s);
  void clear();
  int samples() const { return samples_; }
  CgField field() const;
  const CoarseGrainSpec& spec() const { return spec_; }
  int cells() const { return n_; }
  // The cell's centre in grid coordinates (u, v, w) or (r, 0, z).
  Vec3 centre(int cell) const;
  // Accumulated sums, for checkpoints.
  std::vector<double> state() const;
  void set_state(const std::vector<double>& v, int samples);

 private:
  struct Weight {
    int cell;
    double w;
  };
  // The cells and kernel weights of a point (grid coordinates), normalised over the whole support.
  void weights(const Vec3& q, std::vector<Weight>& out) const;
  Vec3 grid_coordinates(const Vec3& x) const;
  Vec3 grid_velocity(const Vec3& x, const Vec3& v) const;
  void axis_weights(int a, double q, std::vector<std::pair<int, double>>& out) const;
  void radial_weights(double r, std::vector<std::pair<int, double>>& out) const;

  CoarseGrainSpec spec_;
  int species_ = 0, n_ = 0, samples_ = 0;
  // Sums over particles and samples, per cell.
  std::vector<double> mass_, pos_[3], mom_[3], kin_[6], con_[6];
  std::vector<std::vector<double>> vol_;  // per species
  mutable std::vector<Weight> scratch_;
};

}  // namespace demix
