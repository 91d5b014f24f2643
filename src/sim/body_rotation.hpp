#pragma once
// The rotational half of the rigid-body step (sim/rigid_body_verlet.hpp),
// written once for one body (T = double) and for a SIMD batch of bodies
// (T = Lanes, core/lanes.hpp): the torque kick on the conjugate momentum, the
// NO_SQUISH free rotation (Miller, Eleftheriou, Pattnaik, Ndirango, Newns &
// Martyna, J. Chem. Phys. 116, 8649 (2002), eq. 2.18 and its five
// sub-rotations) and the angular velocity. Every operation rounds on its own
// on every lane (no fused multiply-add, CMakeLists.txt), so a body gets the
// same bits in a batch or alone, and so for any thread count.
//
// A quaternion is four T (w, x, y, z); p is the conjugate momentum
// p = 2 q (0, L_body) of Bodies.
#include <cmath>
#include <cstddef>
#include <numbers>

#include "core/lanes.hpp"

namespace demix::body_rotation {

template <class T>
struct Quat {
  T w, x, y, z;
};

// sin and cos of |x| <= pi/4 by their Taylor series through x^17 and x^16:
// the first term left out is below 1e-19 of the result there, so each is the
// correctly rounded value to within a few units in the last place (tested
// against std::sin and std::cos in tests/rigid_body_test.cpp). A polynomial
// runs on every SIMD lane at once, where the library's sin and cos are calls
// per value; the rotation angles of a time step are far below pi/4.
inline constexpr double kPolynomialLimit = std::numbers::pi / 4;

// The Taylor coefficients, highest power first: (-1)^k / (2k+1)! for sin(x) / x
// and (-1)^k / (2k)! for cos(x), each as a polynomial in z = x^2.
inline constexpr double kSinCoefficients[] = {1.0 / 355687428096000.0, -1.0 / 1307674368000.0, 1.0 / 6227020800.0,
                                              -1.0 / 39916800.0,       1.0 / 362880.0,          -1.0 / 5040.0,
                                              1.0 / 120.0,             -1.0 / 6.0};
inline constexpr double kCosCoefficients[] = {1.0 / 20922789888000.0, -1.0 / 87178291200.0, 1.0 / 479001600.0,
                                              -1.0 / 3628800.0,       1.0 / 40320.0,        -1.0 / 720.0,
                                              1.0 / 24.0,             -0.5};

// Horner's rule: sum of c[i] z^(n-1-i).
template <class T, std::size_t N>
[[gnu::always_inline]] inline T horner(const T& z, const double (&c)[N]) {
  T r = T(c[0]);
  for (std::size_t i = 1; i < N; ++i) r = r * z + c[i];
  return r;
}

template <class T>
[[gnu::always_inline]] inline void small_sincos(const T& x, T& s, T& c) {
  const T z = x * x;
  s = x + x * (z * horner(z, kSinCoefficients));
  c = 1.0 + z * horner(z, kCosCoefficients);
}

// sin and cos of any angle: the polynomial, and on a lane beyond its range
// (a body turning by more than 45 degrees in half a step) the library's.
[[gnu::always_inline]] inline void sincos_any(double x, double& s, double& c) {
  if (std::fabs(x) <= kPolynomialLimit) {
    small_sincos(x, s, c);
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}
[[gnu::always_inline]] inline void sincos_any(const Lanes& x, Lanes& s, Lanes& c) {
  small_sincos(x, s, c);
  const LaneMask far = lane_abs(x) > kPolynomialLimit;
  if (any_lane(far)) {
    s = Lanes([&](auto l) { return far[l] ? std::sin(x[l]) : s[l]; });
    c = Lanes([&](auto l) { return far[l] ? std::cos(x[l]) : c[l]; });
  }
}

// P_k a = a (0, e_k): the quaternion of a rotation about body axis k applied
// to a (Miller et al. 2002, eq. 2.10).
template <int K, class T>
[[gnu::always_inline]] inline Quat<T> permute(const Quat<T>& a) {
  if constexpr (K == 0) return {-a.x, a.w, a.z, -a.y};
  if constexpr (K == 1) return {-a.y, -a.z, a.w, a.x};
  if constexpr (K == 2) return {-a.z, a.y, -a.x, a.w};
}

// 1 / (4 I) per principal axis, 0 for a zero moment (a body of one point on
// that axis does not turn about it). The sub-rotations and the angular
// velocity multiply by these: three divisions a step where every use dividing
// made twelve (a division costs several multiplications on a SIMD lane).
template <class T>
[[gnu::always_inline]] inline Vec3T<T> quarter_inverse(const Vec3T<T>& inertia) {
  auto one = [](const T& i) {
    const auto has = i > 0.0;
    return select(has, 1.0 / (4.0 * select(has, i, T(1.0))), T(0.0));
  };
  return {one(inertia.x), one(inertia.y), one(inertia.z)};
}

// One sub-rotation about body axis K over dt: with phi = p . P_K q / (4 I_K)
// (half the angular velocity about that axis), q and p turn by the angle
// dt phi in the planes of (q, P_K q) and (p, P_K p). Exact for a body
// rotating about one principal axis. inv4: 1 / (4 I_K) (quarter_inverse).
template <int K, class T>
[[gnu::always_inline]] inline void rotate_about(Quat<T>& q, Quat<T>& p, const T& inv4, double dt) {
  const Quat<T> kq = permute<K>(q), kp = permute<K>(p);
  const T dotp = p.w * kq.w + p.x * kq.x + p.y * kq.y + p.z * kq.z;
  T s, c;
  sincos_any(dt * (dotp * inv4), s, c);
  q = {c * q.w + s * kq.w, c * q.x + s * kq.x, c * q.y + s * kq.y, c * q.z + s * kq.z};
  p = {c * p.w + s * kp.w, c * p.x + s * kp.x, c * p.y + s * kp.y, c * p.z + s * kp.z};
}

// The free rotation over dt: R3(dt/2) R2(dt/2) R1(dt) R2(dt/2) R3(dt/2), then
// q renormalised (each sub-rotation keeps |q| = 1 in exact arithmetic;
// renormalising keeps round-off from accumulating over millions of steps).
// inv4: quarter_inverse of the principal moments.
template <class T>
[[gnu::always_inline]] inline void no_squish(Quat<T>& q, Quat<T>& p, const Vec3T<T>& inv4, double dt) {
  rotate_about<2>(q, p, inv4.z, 0.5 * dt);
  rotate_about<1>(q, p, inv4.y, 0.5 * dt);
  rotate_about<0>(q, p, inv4.x, dt);
  rotate_about<1>(q, p, inv4.y, 0.5 * dt);
  rotate_about<2>(q, p, inv4.z, 0.5 * dt);
  const T n = lane_sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  const auto ok = n > 0.0;
  const T inv = 1.0 / select(ok, n, T(1.0));
  q = {select(ok, q.w * inv, T(1.0)), select(ok, q.x * inv, T(0.0)), select(ok, q.y * inv, T(0.0)),
       select(ok, q.z * inv, T(0.0))};
}

// q v q* as v + 2w (u x v) + 2 u x (u x v), u = vec(q) (core/quaternion.hpp).
template <class T>
[[gnu::always_inline]] inline Vec3T<T> rotate(const Quat<T>& q, const Vec3T<T>& v) {
  const Vec3T<T> u{q.x, q.y, q.z};
  const Vec3T<T> t = cross(u, v) * T(2.0);
  return v + t * q.w + cross(u, t);
}

// p += dt q (0, T_body): half a step's torque impulse on the conjugate
// momentum (p = 2 q (0, L_body), so dp = 2 q (0, T_body dt/2)).
template <class T>
[[gnu::always_inline]] inline void torque_kick(const Quat<T>& q, Quat<T>& p, const Vec3T<T>& torque_world, double dt) {
  const Vec3T<T> tb = rotate(Quat<T>{q.w, -q.x, -q.y, -q.z}, torque_world);
  p.w += dt * (-q.x * tb.x - q.y * tb.y - q.z * tb.z);
  p.x += dt * (q.w * tb.x + q.y * tb.z - q.z * tb.y);
  p.y += dt * (q.w * tb.y - q.x * tb.z + q.z * tb.x);
  p.z += dt * (q.w * tb.z + q.x * tb.y - q.y * tb.x);
}

// omega = R(q) (L_body / I), L_body = vec(q* p) / 2, so that
// L_body / I = vec(q* p) 2 inv4 (inv4 = 1 / (4 I), quarter_inverse).
template <class T>
[[gnu::always_inline]] inline Vec3T<T> angular_velocity(const Quat<T>& q, const Quat<T>& p, const Vec3T<T>& inv4) {
  const T lx = q.w * p.x - q.x * p.w - q.y * p.z + q.z * p.y;
  const T ly = q.w * p.y + q.x * p.z - q.y * p.w - q.z * p.x;
  const T lz = q.w * p.z - q.x * p.y + q.y * p.x - q.z * p.w;
  return rotate(q, Vec3T<T>{lx * (2.0 * inv4.x), ly * (2.0 * inv4.y), lz * (2.0 * inv4.z)});
}

}  // namespace demix::body_rotation
