#pragma once
// A triangle mesh as a contact surface.
//
// A sphere near a tessellated surface is usually within reach of several
// triangles at once; counting each as a contact would make a sphere resting on
// a meshed plane feel two or three times the force it feels on the analytic
// plane, with spikes at every edge. The mesh resolves contacts by Voronoi
// regions of the surface's features: the closest point of each nearby triangle
// is classified as lying in its face, on an edge or at a vertex; a face
// contact always counts; an edge contact counts only when neither triangle
// sharing that edge has a face contact, and once per edge; a vertex contact
// counts only when no triangle around the vertex has a face contact and no
// edge through it has one, and once per vertex. A flat tessellation thus gives
// exactly one contact, equal to the analytic plane's, wherever the sphere is;
// a concave corner gives one per face; a convex edge one in all.
// (After the feature-based treatment of, e.g., Kremmer & Favier 2001 and
// Hu, Hu & Jin 2013 for DEM, and the closest-point regions of Ericson,
// Real-Time Collision Detection, 2005, sec. 5.1.5.)
//
// Triangles are binned in a uniform grid so a query looks at the triangles
// of a few cells only; a query in a bin far from every triangle (the inside of
// a meshed drum) stops at once.
#include <array>
#include <cstdint>
#include <vector>

#include "walls/triangle_mesh.hpp"

namespace demix {

struct MeshContact {
  Vec3 normal;  // unit, from the surface towards the sphere centre
  double overlap;
  Vec3 point;  // contact point on the surface
  std::int32_t triangle;
};

class MeshSurface {
 public:
  MeshSurface() = default;
  explicit MeshSurface(TriangleMesh mesh) : mesh_(std::move(mesh)) { prepare(); }

  const TriangleMesh& mesh() const { return mesh_; }
  double area(std::size_t t) const { return area_[t]; }
  // normalized(cross(b - a, c - a)) of triangle t's corners (a, b, c).
  Vec3 normal(std::size_t t) const { return normal_[t]; }
  const std::array<Vec3, 3>& corners(std::size_t t) const { return corners_[t]; }
  Vec3 lo() const { return lo_; }
  Vec3 hi() const { return hi_; }

  // Resolved contacts of a sphere (centre x, radius r, in the mesh frame);
  // returns how many were written to out (at most max_out).
  int contacts(const Vec3& x, double r, MeshContact* out, int max_out) const;
  // The same, testing only the triangles `tris` (ascending), as collected by
  // near_triangles for a reach at least r, skipping the bins: one sphere at a
  // time, the reference that the step loop's contacts_among_block (below)
  // must match to the bit (tests/mesh_query_test.cpp).
  int contacts_among(const Vec3& x, double r, const std::int32_t* tris, std::size_t count, MeshContact* out,
                     int max_out) const;
  // contacts_among for `spheres` spheres at once: sphere s (centre x[s],
  // radius r[s]) tests tris[start[s]] .. tris[start[s + 1] - 1]; its contacts
  // go to out + s * max_out and their number to count[s]. The closest points
  // of all the block's (sphere, triangle) pairs are found on SIMD lanes, a
  // sphere having too few triangles (three, typically) to fill them, and each
  // sphere's contacts are then resolved as contacts_among does: the same bits.
  void contacts_among_block(const Vec3* x, const double* r, std::size_t spheres, const std::int32_t* tris,
                            const std::int32_t* start, MeshContact* out, int max_out, int* count) const;
  // True when some triangle lies within r of x (for candidate lists).
  bool near(const Vec3& x, double r) const;
  // Appends the triangles within r of x, in ascending order; returns how many.
  std::size_t near_triangles(const Vec3& x, double r, std::vector<std::int32_t>& out) const;
  // near_triangles's tests one by one, for a caller that finds the pairs
  // another way (sim/mesh_candidates.hpp): triangle t is near_triangles's
  // answer for (x, r) exactly when may_reach(x, r), bound_reaches(t, x, r)
  // and within(t, x, r). may_reach: x is within r of the mesh's box and of
  // its bin's clearance; bound_reaches: of t's bounding sphere; within: of t.
  bool may_reach(const Vec3& x, double r) const;
  bool bound_reaches(std::int32_t t, const Vec3& x, double r) const {  // inline: the list build's inner test
    const double reach = r + reach_[static_cast<std::size_t>(t)];
    return norm2(x - centre_[static_cast<std::size_t>(t)]) < reach * reach;
  }
  // A necessary condition for within(t, x, r), for a cheap rejection: x is
  // within r of t's plane (up to a margin far above the round-off of both
  // tests; a triangle too thin for its normal to be trusted always passes).
  bool plane_reaches(std::int32_t t, const Vec3& x, double r) const {
    const auto k = static_cast<std::size_t>(t);
    const double d = dot(x - corners_[k][0], normal_[k]), reach = r + plane_margin_[k];
    return d * d < reach * reach;
  }
  bool within(std::int32_t t, const Vec3& x, double r) const;
  // within(t, x[e], r[e]) for the spheres e = items[0] .. items[n - 1] at
  // once, on SIMD lanes (the same answers): out[k] is 1 when items[k]'s is.
  void within_each(std::int32_t t, const Vec3* x, const double* r, const std::int32_t* items, std::size_t n,
                   std::uint8_t* out) const;
  std::size_t triangle_count() const { return mesh_.triangles.size(); }
  // The triangle across edge k = (v[k], v[k+1]) of triangle t; -1 on a boundary.
  std::int32_t neighbour(std::size_t t, int k) const { return neighbour_[t][static_cast<std::size_t>(k)]; }

 private:
  void prepare();
  void prepare_clearance();
  struct Candidate;
  int resolve(const Vec3& x, double r, const std::vector<Candidate>& cand, MeshContact* out, int max_out) const;
  template <class F>
  void for_triangles_near(const Vec3& x, double r, F&& f) const;

  TriangleMesh mesh_;
  std::vector<Vec3> normal_;
  std::vector<double> area_;
  std::vector<std::array<Vec3, 3>> corners_;  // each triangle's vertices, for the lanes' loads
  std::vector<Vec3> centre_;                  // bounding sphere of each triangle, to skip far ones cheaply
  std::vector<double> reach_;
  std::vector<double> plane_margin_;  // plane_reaches's margin per triangle (infinite: no test)
  std::vector<std::array<std::int32_t, 3>> neighbour_;    // across edge k = (v[k], v[k+1]); -1 on a boundary
  std::vector<std::int32_t> vertex_start_, vertex_tris_;  // triangles around each vertex
  Vec3 lo_, hi_;
  double cell_ = 1;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::int32_t> bin_start_, bin_tris_;
  std::vector<std::array<std::int32_t, 3>> first_bin_;  // per triangle, the lowest bin that lists it
  // Per bin, how far at least any point in it is from the surface.
  std::vector<double> clearance_;
};

}  // namespace demix
