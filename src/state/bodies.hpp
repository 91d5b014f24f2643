#pragma once
// Rigid bodies as a struct of arrays, beside the particle store: a body's
// centre of mass, orientation, momenta and the force and torque on it. The
// body's surface is made of particles of the store (a clump's spheres, a
// superquadric's bounding sphere), which carry the body's index in
// Particles::body and their place in the body frame in Particles::body_offset;
// the neighbour list and the wall loop find their contacts as for any sphere.
//
// Orientation q maps body-frame vectors to the world (core/quaternion.hpp).
// The body frame is the principal frame: the inertia tensor there is
// diag(inertia). The rotational momentum is kept as the conjugate momentum of
// the quaternion, p = 2 q (0, L_body), as the NO_SQUISH integrator of Miller
// et al. (2002) and LAMMPS's fix rigid/nve do (sim/rigid_body_verlet.hpp).
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/quaternion.hpp"
#include "io/binary_io.hpp"
#include "shape/superquadric.hpp"

namespace demix {

struct Bodies {
  std::vector<std::int64_t> id;   // the stable name a user sees (shared with particle ids)
  std::vector<int> species;
  std::vector<int> shape;         // the species' shape template (index into Simulation's shapes)
  std::vector<double> scale;      // lengths relative to the template (sizes by volume-equivalent diameter)
  std::vector<double> mass, volume;
  std::vector<double> radius_eq;  // volume-equivalent radius (3 V / 4 pi)^(1/3), kept: a cube root per contact cost
  std::vector<Vec3> inertia;      // principal moments, body frame (kg m^2)
  std::vector<Vec3> x, v;         // centre of mass and its velocity
  std::vector<Quaternion> q;      // body -> world
  std::vector<std::array<double, 4>> conj;  // conjugate momentum p = 2 q (0, L_body)
  std::vector<Vec3> omega;        // angular velocity, world frame (from conj, after each kick)
  std::vector<Vec3> force, torque;  // world frame; torque about the centre of mass
  // A superquadric body's shape, scaled (its one particle is its bounding
  // sphere); the default for other bodies.
  std::vector<std::uint8_t> is_superquadric;
  std::vector<Superquadric> superquadric;

  std::size_t size() const { return x.size(); }

  // The body's angular momentum in the world frame, L = R(q) L_body.
  Vec3 angular_momentum(std::size_t b) const {
    const Quaternion p{conj[b][0], conj[b][1], conj[b][2], conj[b][3]};
    return rotate(q[b], (conjugate(q[b]) * p).vec() * 0.5);
  }

  // Append a body; returns its index. omega is the world-frame angular velocity.
  std::size_t add(std::int64_t bid, int sp, int shp, double scl, double m, double vol, Vec3 principal, Vec3 pos, Quaternion orient,
                  Vec3 vel, Vec3 w) {
    id.push_back(bid);
    species.push_back(sp);
    shape.push_back(shp);
    scale.push_back(scl);
    mass.push_back(m);
    volume.push_back(vol);
    radius_eq.push_back(std::cbrt(3 * vol / (4 * std::numbers::pi)));
    inertia.push_back(principal);
    x.push_back(pos);
    v.push_back(vel);
    q.push_back(orient);
    const Vec3 wb = rotate_inverse(orient, w);
    const Vec3 lb{principal.x * wb.x, principal.y * wb.y, principal.z * wb.z};
    const Quaternion p = orient * Quaternion{0, lb.x, lb.y, lb.z};
    conj.push_back({2 * p.w, 2 * p.x, 2 * p.y, 2 * p.z});
    omega.push_back(w);
    force.push_back({});
    torque.push_back({});
    is_superquadric.push_back(0);
    superquadric.push_back({});
    return x.size() - 1;
  }

  // f(array) for every per-body array: what compacting and renumbering move.
  template <class F>
  void each_array(F&& f) {
    f(id); f(species); f(shape); f(scale); f(mass); f(volume); f(radius_eq); f(inertia); f(x); f(v); f(q); f(conj); f(omega);
    f(force); f(torque); f(is_superquadric); f(superquadric);
  }

  // Keep only bodies with keep[b], in order. Returns the old -> new map (-1: removed).
  std::vector<std::int64_t> compact(const std::vector<char>& keep) {
    std::vector<std::int64_t> map(size(), -1);
    std::size_t n = 0;
    for (std::size_t b = 0; b < size(); ++b)
      if (keep[b]) map[b] = static_cast<std::int64_t>(n++);
    each_array([&](auto& a) {
      for (std::size_t b = 0; b < map.size(); ++b)
        if (map[b] >= 0) a[static_cast<std::size_t>(map[b])] = a[b];
      a.resize(n);
    });
    return map;
  }

  // Renumber: new body k is old body order[k] (a permutation). Returns the
  // old -> new map.
  std::vector<std::int64_t> permute(const std::vector<std::int64_t>& order) {
    std::vector<std::int64_t> map(size());
    for (std::size_t k = 0; k < order.size(); ++k) map[static_cast<std::size_t>(order[k])] = static_cast<std::int64_t>(k);
    each_array([&](auto& a) {
      auto copy = a;
      for (std::size_t k = 0; k < order.size(); ++k) a[k] = copy[static_cast<std::size_t>(order[k])];
    });
    return map;
  }

  void save(BinaryWriter& w) const {
    w.put_vector(id); w.put_vector(species); w.put_vector(shape); w.put_vector(scale); w.put_vector(mass); w.put_vector(volume);
    w.put_vector(radius_eq);
    w.put_vector(inertia); w.put_vector(x); w.put_vector(v); w.put_vector(q); w.put_vector(conj);
    w.put_vector(omega); w.put_vector(force); w.put_vector(torque);
    w.put_vector(is_superquadric); w.put_vector(superquadric);
  }
  void load(BinaryReader& r) {
    r.get_vector(id); r.get_vector(species); r.get_vector(shape); r.get_vector(scale); r.get_vector(mass); r.get_vector(volume);
    r.get_vector(radius_eq);
    r.get_vector(inertia); r.get_vector(x); r.get_vector(v); r.get_vector(q); r.get_vector(conj);
    r.get_vector(omega); r.get_vector(force); r.get_vector(torque);
    r.get_vector(is_superquadric); r.get_vector(superquadric);
  }
};

}  // namespace demix
