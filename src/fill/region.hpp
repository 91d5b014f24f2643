#pragma once
// Regions into which particles are inserted.
#include "core/rng.hpp"
#include "core/vec3.hpp"

namespace demix {

struct Region {
  enum class Kind { Box, Cylinder } kind = Kind::Box;
  Vec3 lo, hi;              // box corners
  Vec3 base;                // cylinder: centre of the bottom face
  Vec3 axis{0, 0, 1};       // cylinder: unit axis
  double radius = 0, height = 0;

  double volume() const;
  // A uniformly random centre for a sphere of radius r lying wholly inside;
  // returns false when the region is too small for such a sphere.
  bool sample_centre(double r, Rng& rng, Vec3& out) const;
  // Bounding box (for spatial hashing).
  void bounds(Vec3& blo, Vec3& bhi) const;
  // Whether a point (a particle centre) lies inside.
  bool contains(Vec3 x) const;
};

}  // namespace demix
