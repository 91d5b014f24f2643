#pragma once
// Oriented bounding boxes and their overlap test, a cheap rejection between
// the bounding-sphere broad phase and a superquadric narrow phase. The test
// is the separating-axis theorem on the 15 candidate axes (3 face normals of
// each box, 9 edge cross products): Gottschalk, Lin & Manocha, "OBBTree",
// SIGGRAPH 1996; the form of Eberly, "Dynamic collision detection using
// oriented bounding boxes" (Geometric Tools, 2002), which LIGGGHTS uses too.
#include <cmath>

#include "core/mat3.hpp"

namespace demix {

struct OrientedBox {
  Vec3 centre;
  Mat3 axes;  // columns: the box's unit axes in the world
  Vec3 half;  // half-extents along them
};

// How far the box reaches from its centre along the unit direction u (its
// support function): sum of half_i |u . axis_i|.
inline double reach_along(const OrientedBox& b, const Vec3& u) {
  const Vec3 ub = transpose_times(b.axes, u);
  return b.half.x * std::fabs(ub.x) + b.half.y * std::fabs(ub.y) + b.half.z * std::fabs(ub.z);
}

// False when some axis separates the boxes (they cannot touch); true when no
// axis does (they overlap, or touch). Boxes that touch along a face count as
// overlapping. Edge-edge axes of nearly parallel edges are skipped by the
// epsilon of Gottschalk et al., which keeps the test conservative.
inline bool boxes_overlap(const OrientedBox& p, const OrientedBox& q) {
  const Mat3 c = transpose(p.axes) * q.axes;  // c(i, j) = P_i . Q_j
  Mat3 ac;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ac(i, j) = std::fabs(c(i, j)) + 1e-12;
  const Vec3 d = q.centre - p.centre;
  const Vec3 t = transpose_times(p.axes, d);  // offset in p's frame
  const Vec3& a = p.half;
  const Vec3& b = q.half;
  for (int i = 0; i < 3; ++i)  // p's face normals
    if (std::fabs(t[i]) > a[i] + b.x * ac(i, 0) + b.y * ac(i, 1) + b.z * ac(i, 2)) return false;
  for (int j = 0; j < 3; ++j) {  // q's face normals
    const double tj = t.x * c(0, j) + t.y * c(1, j) + t.z * c(2, j);
    if (std::fabs(tj) > a.x * ac(0, j) + a.y * ac(1, j) + a.z * ac(2, j) + b[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {  // P_i x Q_j
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double dist = std::fabs(t[i2] * c(i1, j) - t[i1] * c(i2, j));
      const double ra = a[i1] * ac(i2, j) + a[i2] * ac(i1, j);
      const double rb = b[j1] * ac(i, j2) + b[j2] * ac(i, j1);
      if (dist > ra + rb) return false;
    }
  }
  return true;
}

}  // namespace demix
