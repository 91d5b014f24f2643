#include "sim/rigid_body_verlet.hpp"

#include <cmath>

#include "core/lanes.hpp"
#include "core/parallel.hpp"
#include "sim/body_rotation.hpp"

namespace demix {
namespace {

namespace br = body_rotation;
using Quat4 = std::array<double, 4>;

// +0 in every component (not -0: rotated, -0 need not stay +0).
bool is_positive_zero(const Vec3& v) {
  return v == Vec3{} && !std::signbit(v.x) && !std::signbit(v.y) && !std::signbit(v.z);
}

// Bodies are independent: a thread per range of bodies gives the same
// numbers as one thread.
template <class F>
void for_body_ranges(int threads, std::size_t n, F&& f) {
  const int t = n > 512 ? threads : 1;
  parallel_for(t, static_cast<std::size_t>(t), [&](std::size_t r) { f(n * r / t, n * (r + 1) / t); });
}

// The rotational half-steps of bodies lo .. hi-1: SIMD batches of kLanes
// bodies (body_rotation.hpp), the rest one by one; the same bits either way.
// first: the torque kick, the free rotation and the angular velocity (the
// start of a step); else the torque kick and the angular velocity (its end).
template <class T, class Load, class Store>
void rotation_half(bool first, double dt, Load load, Store store) {
  br::Quat<T> q, p;
  Vec3T<T> torque, inertia;
  load(q, p, torque, inertia);
  br::torque_kick(q, p, torque, dt);
  const Vec3T<T> inv4 = br::quarter_inverse(inertia);
  if (first) br::no_squish(q, p, inv4, dt);
  store(q, p, br::angular_velocity(q, p, inv4));
}

}  // namespace

void rotate_bodies(Bodies& b, std::size_t lo, std::size_t hi, double dt, bool first) {
  std::size_t k = lo;
  for (; k + kLanes <= hi; k += kLanes) {
    rotation_half<Lanes>(
        first, dt,
        [&](br::Quat<Lanes>& q, br::Quat<Lanes>& p, Vec3T<Lanes>& torque, Vec3T<Lanes>& inertia) {
          q = {Lanes([&](auto l) { return b.q[k + l].w; }), Lanes([&](auto l) { return b.q[k + l].x; }),
               Lanes([&](auto l) { return b.q[k + l].y; }), Lanes([&](auto l) { return b.q[k + l].z; })};
          p = {Lanes([&](auto l) { return b.conj[k + l][0]; }), Lanes([&](auto l) { return b.conj[k + l][1]; }),
               Lanes([&](auto l) { return b.conj[k + l][2]; }), Lanes([&](auto l) { return b.conj[k + l][3]; })};
          torque = gather_lanes([&](std::size_t l) { return &b.torque[k + l]; });
          inertia = gather_lanes([&](std::size_t l) { return &b.inertia[k + l]; });
        },
        [&](const br::Quat<Lanes>& q, const br::Quat<Lanes>& p, const Vec3T<Lanes>& omega) {
          for (std::size_t l = 0; l < kLanes; ++l) {
            b.q[k + l] = {q.w[l], q.x[l], q.y[l], q.z[l]};
            b.conj[k + l] = {p.w[l], p.x[l], p.y[l], p.z[l]};
          }
          scatter_lanes(
              omega, [&](std::size_t l) { return &b.omega[k + l]; }, kLanes);
        });
  }
  for (; k < hi; ++k) {
    rotation_half<double>(
        first, dt,
        [&](br::Quat<double>& q, br::Quat<double>& p, Vec3& torque, Vec3& inertia) {
          q = {b.q[k].w, b.q[k].x, b.q[k].y, b.q[k].z};
          p = {b.conj[k][0], b.conj[k][1], b.conj[k][2], b.conj[k][3]};
          torque = b.torque[k];
          inertia = b.inertia[k];
        },
        [&](const br::Quat<double>& q, const br::Quat<double>& p, const Vec3& omega) {
          b.q[k] = {q.w, q.x, q.y, q.z};
          b.conj[k] = {p.w, p.x, p.y, p.z};
          b.omega[k] = omega;
        });
  }
}

void no_squish_rotate(Quaternion& q, Quat4& p, const Vec3& inertia, double dt) {
  br::Quat<double> a{q.w, q.x, q.y, q.z}, m{p[0], p[1], p[2], p[3]};
  br::no_squish(a, m, br::quarter_inverse(inertia), dt);
  q = {a.w, a.x, a.y, a.z};
  p = {m.w, m.x, m.y, m.z};
}

void RigidBodyVerlet::refresh(const Particles& p, const Bodies& b) {
  if (!stale_ && weight_mass_.size() == p.size() && start_.size() == b.size() + 1) return;
  start_.assign(b.size() + 1, 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] >= 0) ++start_[p.body[i] + 1];
  for (std::size_t k = 0; k < b.size(); ++k) start_[k + 1] += start_[k];
  members_.assign(start_.back(), 0);
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  weight_mass_.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    weight_mass_[i] = p.body[i] >= 0 ? 0.0 : p.mass[i];
    if (p.body[i] >= 0) members_[fill[p.body[i]]++] = static_cast<std::int32_t>(i);
  }
  centred_.assign(b.size(), 0);
  for (std::size_t k = 0; k < b.size(); ++k)
    centred_[k] = start_[k + 1] - start_[k] == 1 &&
                  is_positive_zero(p.body_offset[static_cast<std::size_t>(members_[start_[k]])]);
  stale_ = false;
}

const double* RigidBodyVerlet::weight_masses(const Particles& p, const Bodies& b) {
  if (b.size() == 0) return nullptr;
  refresh(p, b);
  return weight_mass_.data();
}

void RigidBodyVerlet::place(const Bodies& b, Particles& p, std::size_t k) const {
  if (centred_[k]) {
    // One particle at the centre (a superquadric): its offset, rotated, is
    // +0 in every component, and so is its lever arm p.x - b.x. Adding those
    // zeros, as the general loop does, keeps the general loop's bits (+0
    // turns a -0 coordinate into +0); only the rotation is left out.
    const auto i = static_cast<std::size_t>(members_[start_[k]]);
    p.x[i] = b.x[k] + Vec3{};
    p.v[i] = b.v[k] + cross(b.omega[k], Vec3{});
    p.omega[i] = b.omega[k];
    return;
  }
  for (std::int32_t m = start_[k]; m < start_[k + 1]; ++m) {
    const auto i = static_cast<std::size_t>(members_[m]);
    p.x[i] = b.x[k] + rotate(b.q[k], p.body_offset[i]);
    p.v[i] = b.v[k] + cross(b.omega[k], p.x[i] - b.x[k]);
    p.omega[i] = b.omega[k];
  }
}

void RigidBodyVerlet::set_velocities(const Bodies& b, Particles& p, std::size_t k) const {
  if (centred_[k]) {
    const auto i = static_cast<std::size_t>(members_[start_[k]]);
    p.v[i] = b.v[k] + cross(b.omega[k], Vec3{});  // as place()
    p.omega[i] = b.omega[k];
    return;
  }
  for (std::int32_t m = start_[k]; m < start_[k + 1]; ++m) {
    const auto i = static_cast<std::size_t>(members_[m]);
    p.v[i] = b.v[k] + cross(b.omega[k], p.x[i] - b.x[k]);
    p.omega[i] = b.omega[k];
  }
}

bool RigidBodyVerlet::first_half(Bodies& b, Particles& p, const NeighborList& nlist, double dt, int threads) {
  if (b.size() == 0) return false;
  refresh(p, b);
  const bool check = nlist.covers(p);
  moved_.assign(b.size(), 0);
  for_body_ranges(threads, b.size(), [&](std::size_t lo, std::size_t hi) {
    rotate_bodies(b, lo, hi, dt, true);
    for (std::size_t k = lo; k < hi; ++k) {
      b.v[k] += b.force[k] * (0.5 * dt / b.mass[k]);
      b.x[k] += b.v[k] * dt;
      place(b, p, k);
      if (check)
        for (std::int32_t m = start_[k]; m < start_[k + 1]; ++m)
          moved_[k] |= nlist.moved_too_far(static_cast<std::size_t>(members_[m]), p.x[members_[m]]);
    }
  });
  for (char c : moved_)
    if (c) return true;
  return false;
}

void RigidBodyVerlet::gather(Bodies& b, const Particles& p, Vec3 gravity, int threads) {
  if (b.size() == 0) return;
  refresh(p, b);
  // Each body sums its particles in slot order: the same sums for any thread count.
  for_body_ranges(threads, b.size(), [&](std::size_t lo, std::size_t hi) {
    for (std::size_t k = lo; k < hi; ++k) {
      Vec3 f = gravity * b.mass[k], t;
      for (std::int32_t m = start_[k]; m < start_[k + 1]; ++m) {
        const auto i = static_cast<std::size_t>(members_[m]);
        f += p.force[i];
        t += cross(p.x[i] - b.x[k], p.force[i]) + p.torque[i];
      }
      b.force[k] = f;
      b.torque[k] = t;
    }
  });
}

void RigidBodyVerlet::second_half(Bodies& b, Particles& p, double dt, int threads) {
  if (b.size() == 0) return;
  refresh(p, b);
  for_body_ranges(threads, b.size(), [&](std::size_t lo, std::size_t hi) {
    rotate_bodies(b, lo, hi, dt, false);
    for (std::size_t k = lo; k < hi; ++k) {
      b.v[k] += b.force[k] * (0.5 * dt / b.mass[k]);
      set_velocities(b, p, k);
    }
  });
}

}  // namespace demix
