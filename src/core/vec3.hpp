#pragma once
// Small fixed-size 3-vector used throughout the engine. A plain aggregate keeps
// the particle arrays trivially copyable and lets the compiler vectorise the
// hot loops; Eigen is kept for the set-up code that needs linear algebra.
//
// The component type is a template parameter so that the contact law can run
// on one contact (T = double, `Vec3`) or on a SIMD batch of contacts (T = a
// lane type of core/lanes.hpp) from the same source: the arithmetic and its
// order are the same, so both give the same numbers to the last bit.
#include <cmath>
#include <type_traits>

namespace demix {

template <class T>
struct Vec3T {
  T x = 0, y = 0, z = 0;

  constexpr Vec3T() = default;
  constexpr Vec3T(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}

  constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

  constexpr Vec3T& operator+=(const Vec3T& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3T& operator-=(const Vec3T& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3T& operator*=(const T& s) { x *= s; y *= s; z *= s; return *this; }
  constexpr Vec3T& operator/=(const T& s) { x /= s; y /= s; z /= s; return *this; }
};

using Vec3 = Vec3T<double>;

// The scalar argument is not deduced, so `v * 2` and `v * lane` both work.
template <class T>
using Scalar = std::type_identity_t<T>;

template <class T>
constexpr Vec3T<T> operator+(Vec3T<T> a, const Vec3T<T>& b) { return a += b; }
template <class T>
constexpr Vec3T<T> operator-(Vec3T<T> a, const Vec3T<T>& b) { return a -= b; }
template <class T>
constexpr Vec3T<T> operator-(const Vec3T<T>& a) { return {-a.x, -a.y, -a.z}; }
template <class T>
constexpr Vec3T<T> operator*(Vec3T<T> a, const Scalar<T>& s) { return a *= s; }
template <class T>
constexpr Vec3T<T> operator*(const Scalar<T>& s, Vec3T<T> a) { return a *= s; }
template <class T>
constexpr Vec3T<T> operator/(Vec3T<T> a, const Scalar<T>& s) { return a /= s; }
constexpr bool operator==(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

template <class T>
constexpr T dot(const Vec3T<T>& a, const Vec3T<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
constexpr Vec3T<T> cross(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
constexpr T norm2(const Vec3T<T>& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0 ? a / n : Vec3{};
}

// Rotate v about the unit axis k by the angle whose cosine and sine are c
// and s (Rodrigues' formula).
inline Vec3 rotate(const Vec3& v, const Vec3& k, double c, double s) {
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}
inline Vec3 rotate(const Vec3& v, const Vec3& k, double angle) { return rotate(v, k, std::cos(angle), std::sin(angle)); }

// Any unit vector perpendicular to the unit vector a.
inline Vec3 any_perpendicular(const Vec3& a) {
  const Vec3 t = std::fabs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(cross(a, t));
}

}  // namespace demix
