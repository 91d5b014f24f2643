#pragma once
// The bulk flow that carries the mixture in a continuum model: a volume flux
// through every face of the grid, divergence-free by construction, and the
// shear rate in every cell (for the shear-driven segregation and diffusion of
// Fan et al. 2014).
//
// Two kinds. A kinematic flow (`Mixture`) moves space: the flux of species k
// through a face is U phi_k, phi_k its partial volume fraction upstream, so
// empty space flows like material and a free surface descends with the flow
// (a silo emptying from the top). A flow taken from DEM (`Solid`) moves solid
// volume: the flux of species k is F c_k, c_k its concentration upstream, and
// the solid fraction stays where the DEM had it (a drum's bed).
//
// Divergence-free faces: fluxes built from a stream function at the cell
// corners telescope around every cell (the sum over a cell's faces cancels to
// round-off), and fluxes coarse-grained from DEM are made so by a projection
// (project_divergence_free).
#include <functional>
#include <string>
#include <vector>

#include "continuum/grid.hpp"

namespace demix::continuum {

enum class FlowKind { None, Mixture, Solid };

struct Flow {
  FlowKind kind = FlowKind::None;
  std::vector<double> fx, fz;      // face volume fluxes (m^3/s), positive along +x and +z
  std::vector<double> shear_rate;  // per cell (1/s); empty: zero everywhere
  // The rising direction per cell (unit (x, z)); empty: the transport's `up` everywhere.
  std::vector<double> up_x, up_z;
  // A time table that scales the fluxes and shear rates (a discharge whose rate
  // changes): linear between the points, constant beyond them; empty: 1.
  std::vector<double> scale_time, scale_value;
  double scale(double t) const;
  // Or a discharge held at a solid volume rate (m^3/s, a time table like the
  // scale's): the fluxes are scaled at every step so that what leaves through
  // the open faces is this rate, up to `scale_cap` times the fluxes as built
  // (a silo nearly empty cannot keep its rate).
  std::vector<double> outflow_time, outflow_rate;
  double scale_cap = 10;
  double target_outflow(double t) const;
};

// Faces from a stream function at the cell corners, psi(x, z). Cartesian:
// u = d psi/dz, w = -d psi/dx (m^2/s), fluxes times the depth. Axisymmetric:
// Stokes's stream function, r u_z = d psi/dr, r u_r = -d psi/dz (m^3/s per
// radian), fluxes times 2 pi. Faces touching a masked-out cell get zero flux.
Flow stream_function_flow(const Grid& g, const std::function<double(double, double)>& psi, FlowKind kind);

// Chute or channel flow along +x with a profile u(z) over the depth
// z in [z0, z0 + H] (Gray & Thornton 2005's chute): uniform u = u_surface,
// linear u = u_base + (u_surface - u_base) s, or Bagnold's
// u = u_surface (1 - (1 - s)^(3/2)), s = (z - z0)/H. The shear rate is du/dz.
enum class ChuteProfile { Uniform, Linear, Bagnold };
Flow chute_flow(const Grid& g, ChuteProfile profile, double u_surface, double u_base);

// The kinematic model of Nedderman & Tuzun (1979) in an axisymmetric silo:
// the downward velocity v obeys dv/dz = B (1/r) d/dr (r dv/dr) upward from
// the outlet (z = z_outlet, v uniform inside r_outlet), the radial velocity is
// u_r = B dv/dr. The container's radius R(z) (the silo wall) closes the
// domain; at every height v is scaled so that the volume flux is `rate`
// (m^3/s). The stream function then gives the faces, so the field is
// divergence-free. Marched upward by implicit Euler steps in z (Thomas
// algorithm) on `substeps` steps per cell row. Shear rate: the magnitude
// of the strain rate, sqrt(2 D:D), from the face velocities.
struct SiloShape {
  double z_outlet = 0;          // outlet plane (m)
  double r_outlet = 0.02;       // outlet radius (m)
  double radius = 0.15;         // cylinder radius (m)
  double hopper_half_angle_deg = 0;  // 0: flat bottom; else a cone from r_outlet
  double top = 1;               // top of the cylinder (m)
  double wall_radius(double z) const;  // R(z); 0 below the outlet plane
};
Flow nedderman_tuzun_flow(const Grid& g, const SiloShape& s, double B, double rate, int substeps = 8);

// A DEM velocity field, cell by cell (solid fraction and velocity components
// in x and z), turned into face fluxes of solid volume F = Phi u . n A
// (averaged from the two cells), then made divergence-free by the smallest
// correction: F <- F - grad(chi), with div grad(chi) = div F solved by
// conjugate gradients over the masked cells (zero correction through closed
// faces). Returns the relative divergence left (max over cells of |div F| /
// the largest cell throughput) in `residual`.
Flow projected_flow(const Grid& g, const std::vector<double>& solid_fraction, const std::vector<double>& ux,
                    const std::vector<double>& uz, const std::vector<double>& shear_rate, double* residual = nullptr);

// Per cell, the unit direction across the local flow on the side of `up`
// (Gray & Thornton 2005 and Fan et al. 2014 segregate normal to the flow):
// perpendicular to the cell's mean velocity from its faces; `up` itself
// where the speed is below a thousandth of the largest.
void set_rising_across_flow(const Grid& g, Flow& f, double up_x, double up_z);

// Net outflow of each cell (m^3/s) under the fluxes (for the tests and the
// projection): sum of face fluxes leaving the cell minus those entering.
std::vector<double> divergence(const Grid& g, const Flow& f);

}  // namespace demix::continuum
