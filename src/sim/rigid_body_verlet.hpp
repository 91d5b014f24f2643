#pragma once
// The integrator of rigid bodies, beside SphereVerlet: velocity Verlet for the
// centre of mass and the NO_SQUISH splitting for the rotation (Miller, Eleftheriou,
// Pattnaik, Ndirango, Newns & Martyna, J. Chem. Phys. 116, 8649 (2002); the scheme
// of LAMMPS's fix rigid/nve): symplectic and time-reversible, second order in
// dt, with the gyroscopic term of Euler's equations exact in each sub-rotation.
// One step, around the force parts:
//   first_half:  v += dt/2 F/M;  p += dt q (0, T_body);
//                free rotation: R3(dt/2) R2(dt/2) R1(dt) R2(dt/2) R3(dt/2);
//                x += dt v; the body's particles placed from (x, q)
//   gather:      F = M g + the particles' contact forces, T = their torques
//                about the centre of mass plus their lever arms' moments
//   second_half: v += dt/2 F/M;  p += dt q (0, T_body); the particles take the
//                body's velocity at their centres
// The body's particles are not moved by SphereVerlet: their kick factors are
// zero, so its kicks leave them as they are, and first_half overwrites its drift.
#include <cstdint>
#include <vector>

#include "neighbor/neighbor_list.hpp"
#include "state/bodies.hpp"
#include "state/particles.hpp"

namespace demix {

class RigidBodyVerlet {
 public:
  // Particles or bodies were added, removed or renumbered: the lists of each
  // body's particles are made again before they are next used.
  void particles_changed() { stale_ = true; }
  // Mass for each particle's weight: its mass for a free sphere, 0 for a
  // body's particle (the body adds its weight once). Null without bodies.
  const double* weight_masses(const Particles& p, const Bodies& b);

  bool first_half(Bodies& b, Particles& p, const NeighborList& nlist, double dt, int threads);
  void gather(Bodies& b, const Particles& p, Vec3 gravity, int threads);
  void second_half(Bodies& b, Particles& p, double dt, int threads);
  // The particles of body k: slots members()[start()[k]] .. members()[start()[k+1] - 1], ascending.
  const std::vector<std::int32_t>& start(const Particles& p, const Bodies& b) {
    refresh(p, b);
    return start_;
  }
  const std::vector<std::int32_t>& members() const { return members_; }

 private:
  void refresh(const Particles& p, const Bodies& b);
  // Positions, velocities and spins of body k's particles from the body.
  void place(const Bodies& b, Particles& p, std::size_t k) const;
  void set_velocities(const Bodies& b, Particles& p, std::size_t k) const;

  bool stale_ = true;
  std::vector<std::int32_t> start_, members_;  // CSR: each body's particle slots
  std::vector<double> weight_mass_;            // [particle]
  std::vector<std::uint8_t> centred_;          // [body] 1: one particle, at the body's centre
  std::vector<char> moved_;                    // [body]: a particle moved more than half the skin
};

// The NO_SQUISH free rotation of one body over dt (Miller et al. 2002, eq. 2.18
// and its sub-rotations), for tests and the integrator: q and the conjugate
// momentum p advanced together, the principal moments `inertia`.
void no_squish_rotate(Quaternion& q, std::array<double, 4>& p, const Vec3& inertia, double dt);

// The rotational half-step of bodies lo .. hi-1 (SIMD batches of kLanes
// bodies, the rest one by one, the same bits either way): the torque kick on
// the conjugate momentum, with `first` the free rotation, then the angular
// velocity. Used by first_half and second_half; public for tests.
void rotate_bodies(Bodies& b, std::size_t lo, std::size_t hi, double dt, bool first);

}  // namespace demix
