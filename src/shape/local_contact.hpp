#pragma once
// The contact's quantities in the first body's frame once the growth
// distance is solved (shape/growth_distance.hpp's contact_at, and the SIMD
// lanes of shape/growth_lanes.cpp, which take them for kLanes pairs at once).
#include <algorithm>

#include "core/lanes.hpp"
#include "core/vec3.hpp"

namespace demix::growth {

// What a contact is in the body frame of superquadric a (x the midway point,
// the gauges' values and gradients there, b_centre b's centre in that
// frame): the normal, sigma*, the witness points, their overlap and the
// contact point. A template so that the SIMD lanes (growth_lanes.cpp) take
// the same operations in the same order (the same bits: -ffp-contract=off).
template <class T>
struct LocalContactT {
  Vec3T<T> normal;  // from b towards a
  T sigma{};
  Vec3T<T> pa, pb;  // the witness points
  T overlap{};
  Vec3T<T> point;
  T slope{};  // |grad g_a|
};
// norm(), normalized() and std::max, on one pair and on the lanes.
inline double contact_norm(const Vec3& v) { return norm(v); }
inline Lanes contact_norm(const Vec3T<Lanes>& v) { return lane_sqrt(dot(v, v)); }
inline Vec3 contact_normalized(const Vec3& v) { return normalized(v); }
inline Vec3T<Lanes> contact_normalized(const Vec3T<Lanes>& v) {
  const Lanes n = contact_norm(v);
  const LaneMask positive = n > 0;
  const Vec3T<Lanes> u = v / select(positive, n, Lanes(1));
  return {select(positive, u.x, Lanes(0)), select(positive, u.y, Lanes(0)), select(positive, u.z, Lanes(0))};
}
inline double contact_max(double a, double b) { return std::max(a, b); }
inline Lanes contact_max(const Lanes& a, const Lanes& b) { return select(a < b, b, a); }  // std::max's choice

template <class T>
LocalContactT<T> local_contact(const Vec3T<T>& b_centre, const Vec3T<T>& x, const T& value_a, const T& value_b,
                               const Vec3T<T>& grad_a, const Vec3T<T>& grad_b) {
  LocalContactT<T> c;
  c.slope = contact_norm(grad_a);
  c.normal = contact_normalized(grad_b / contact_norm(grad_b) - grad_a / c.slope);  // normal_of()
  c.sigma = contact_max(value_a, value_b);
  // Witness points by the homothety that maps the scaled bodies onto the real ones.
  c.pa = x / c.sigma;
  c.pb = b_centre + (x - b_centre) / c.sigma;
  c.overlap = dot(c.normal, c.pb - c.pa);
  // The midway point moved along the normal to halfway between the witness
  // points: the sphere convention (r_i - delta/2 from i's centre), and where a
  // flat face or a straight edge lets the witness points slide along it (their
  // position there is fixed by round-off), X stays put.
  c.point = x + c.normal * dot((c.pa + c.pb) * 0.5 - x, c.normal);
  return c;
}

}  // namespace demix::growth
