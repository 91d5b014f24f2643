#pragma once
// A superquadric against fixed surfaces: the analytic wall primitives of
// walls/wall.hpp (plane, box face, rectangle, disk, cylinder inside or
// outside, cone) and triangles of mesh walls. Each function takes the
// particle in the surface's own frame, as walls/wall.hpp's touch() takes a
// sphere, and the primitive's parameters as its Primitive holds them; a
// superquadric with n = 2 and a = b = c = r gives touch()'s sphere result.
//
// Conventions, as WallContact: the normal is unit and points from the surface
// towards the particle; the overlap is > 0 when touching; `point` is the
// contact point on the surface; `particle_point` is the particle's deepest
// point (its extreme point along -normal).
//
// Methods (docs/shapes.md):
// - flat parts (plane, box face, the inside of a rectangle, a disk or a
//   triangle): closed form. The deepest point is the support point along
//   -normal, the overlap h(-normal) - (distance of the centre from the
//   plane); no iteration, whatever n (the flat faces of large n are where
//   iterative methods struggle).
// - the edges of plates and triangles, a disk's rim, a cone's rims: the
//   smallest gauge g over the segment or circle (the scale at which the
//   particle, grown about its centre, first touches it): g is convex along a
//   segment, so a bracketed Newton iteration on its derivative converges for
//   every pose; on a circle, 16 samples bracket the minimum first.
// - outside a cylinder (a convex pillar): the growth distance of
//   shape/superquadric_contact.hpp with the pillar as the second body.
// - inside a cylinder or a cone (concave walls): the particle's point
//   farthest into the wall maximises a convex function over the body, found
//   by the conditional-gradient (Frank-Wolfe) iteration p <- support point
//   along the wall's outward normal at p, an ascent that converges to a point
//   where the particle's normal is the wall's; started from three directions
//   (a flat face against a concave wall touches at its two edges, and the
//   middle is a saddle).
#include <array>

#include "shape/superquadric_contact.hpp"

namespace demix {

struct SurfaceContact {
  bool touching = false;
  Vec3 normal;          // unit, from the surface towards the particle
  double overlap = 0;   // > 0 when touching
  Vec3 point;           // contact point on the surface
  Vec3 particle_point;  // the particle's deepest point
  // Where on the surface: 0 the face (plane, plate or triangle interior, the
  // lateral surface of a cylinder or cone); triangles 1 + k the edge from
  // vertex k to k + 1 and 4 + k vertex k; plates and cones 1 an edge, corner or rim.
  int feature = 0;
  NarrowPhaseCounts counts;
};

// One-sided infinite plane through `point`; the particle lives on the side
// `normal` (unit) points to.
SurfaceContact superquadric_plane_contact(const PlacedSuperquadric& s, const Vec3& point, const Vec3& normal);
// One-sided plane limited to the face's rectangle, as touch()'s BoxFace: the
// face counts when the particle's centre lies within the rectangle widened by
// the particle's bounding radius (a sphere's radius for spheres).
SurfaceContact superquadric_box_face_contact(const PlacedSuperquadric& s, const Vec3& point, const Vec3& normal,
                                             const Vec3& u, const Vec3& v, double half_u, double half_v);
// Two-sided rectangular plate (centre, unit normal, unit in-plane axes u, v).
SurfaceContact superquadric_rectangle_contact(const PlacedSuperquadric& s, const Vec3& centre, const Vec3& normal,
                                              const Vec3& u, const Vec3& v, double half_u, double half_v);
// Two-sided disk.
SurfaceContact superquadric_disk_contact(const PlacedSuperquadric& s, const Vec3& centre, const Vec3& normal,
                                         double radius);
// Lateral surface of a cylinder (unit axis through axis_point), particles
// inside or outside; no contact when the centre's axial coordinate is
// outside [s_min, s_max] (as touch()).
SurfaceContact superquadric_cylinder_contact(const PlacedSuperquadric& s, const Vec3& axis_point, const Vec3& axis,
                                             double radius, double s_min, double s_max, bool inside);
// Lateral surface of a frustum (radius r0 at axial s0, r1 at s1), particles
// inside; rims rounded: a centre whose meridional projection falls beyond the
// generator touches the rim circle (as touch()).
SurfaceContact superquadric_cone_contact(const PlacedSuperquadric& s, const Vec3& axis_point, const Vec3& axis,
                                         double s0, double r0, double s1, double r1);
// A triangle (two-sided), for mesh walls: the face, one of its edges or a
// vertex, reported in `feature` so that a mesh can resolve contacts by
// feature as walls/mesh_surface.hpp does for spheres.
SurfaceContact superquadric_triangle_contact(const PlacedSuperquadric& s, const Vec3& a, const Vec3& b, const Vec3& c);
// A superquadric against the triangles of a mesh within its reach (tri[k],
// k < count), resolved into the contacts that count: each triangle's contact
// as superquadric_triangle_contact finds it, except in a flat region that
// holds the particle's face contact. adjacent[k][e] is the candidate across
// triangle k's edge e = (tri[k][e], tri[k][e + 1]), -1 where there is none
// (a boundary, or a neighbour out of reach). The triangles reached from a
// triangle with a face contact through neighbours in its plane (normals
// within 1e-5 rad, 1e-4 of the particle's size off it: the float round-off
// of an STL's vertices passes) give no contact, and their edges are not
// searched: a flat region of many triangles is the analytic plane's one
// contact, as walls/mesh_surface.hpp makes it for spheres, while a coplanar
// piece not joined to it (the far side of a slit) keeps its own. Then the
// contacts deepest first, one per direction (normals less than about 18
// degrees apart are one direction), at most max_out, into out (index: the
// triangle's k). counts[k] is triangle k's work. The support along a
// direction is taken once for all the triangles whose side normals are equal.
// Without adjacency (null) every triangle is taken alone. normals: the
// triangles' unit normals, normalized(cross(b - a, c - a)) of their corners
// (a mesh keeps them, walls/mesh_surface.hpp); null: computed here.
struct MeshHit {
  SurfaceContact contact;
  int index = -1;
};
int superquadric_mesh_contacts(const PlacedSuperquadric& s, const std::array<Vec3, 3>* tri,
                               const std::array<int, 3>* adjacent, int count, MeshHit* out, int max_out,
                               NarrowPhaseCounts* counts, const Vec3* normals = nullptr);
// The smallest gauge on the segment y0 y1 by the edges' full search (no
// early stop): its value, and the search's counts (tests of its iteration).
double superquadric_segment_minimum(const PlacedSuperquadric& s, const Vec3& y0, const Vec3& y1,
                                    NarrowPhaseCounts& counts);

}  // namespace demix
