#include "fill/region.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace demix {

double Region::volume() const {
  if (kind == Kind::Box) return (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
  return std::numbers::pi * radius * radius * height;
}

bool Region::sample_centre(double r, Rng& rng, Vec3& out) const {
  if (kind == Kind::Box) {
    for (int d = 0; d < 3; ++d)
      if (hi[d] - lo[d] < 2 * r) return false;
    out = {rng.uniform(lo.x + r, hi.x - r), rng.uniform(lo.y + r, hi.y - r), rng.uniform(lo.z + r, hi.z - r)};
    return true;
  }
  if (radius < r || height < 2 * r) return false;
  // Uniform in the disk of radius (radius - r): rho = R sqrt(u).
  const double rho = (radius - r) * std::sqrt(rng.uniform());
  const double phi = 2 * std::numbers::pi * rng.uniform();
  const double s = rng.uniform(r, height - r);
  const Vec3 e1 = any_perpendicular(axis), e2 = cross(axis, e1);
  out = base + axis * s + e1 * (rho * std::cos(phi)) + e2 * (rho * std::sin(phi));
  return true;
}

void Region::bounds(Vec3& blo, Vec3& bhi) const {
  if (kind == Kind::Box) {
    blo = lo;
    bhi = hi;
    return;
  }
  const Vec3 top = base + axis * height;
  for (int d = 0; d < 3; ++d) {
    // Extent of a disk of this radius with this axis along direction d.
    const double ext = radius * std::sqrt(std::max(0.0, 1 - axis[d] * axis[d]));
    blo[d] = std::min(base[d], top[d]) - ext;
    bhi[d] = std::max(base[d], top[d]) + ext;
  }
}

bool Region::contains(Vec3 x) const {
  if (kind == Kind::Box)
    return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
  const Vec3 d = x - base;
  const double s = dot(d, axis);
  return s >= 0 && s <= height && norm2(d - axis * s) <= radius * radius;
}

}  // namespace demix
