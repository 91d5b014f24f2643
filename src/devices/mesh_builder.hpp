#pragma once
// Small helpers that tessellate the built-in devices (devices/devices.hpp).
//
// Orientation convention (every device mesh follows it):
//   triangle (a, b, c) has the normal (b - a) x (c - a) (right-hand rule), and
//   that normal points INTO the region where particles live: towards the axis
//   of a container's cylinder, up out of a floor, a gate or a belt, away from
//   the inside of a solid such as a drum lifter.
//
// Vertex sharing: a MeshBuilder merges vertices closer than its tolerance
// (1e-9 m by default) as they are added, so pieces that meet along an edge
// (a cylinder band and the disk that closes it) share vertices and the edge,
// without a separate weld pass. For an edge to be shared, both pieces must
// put the same points on it: the helpers below always build loops from the
// same Frame, radius and segment count, and split straight edges into equal
// parts, so pieces that meet use the same division count on the shared edge.
//
// Loops: a Loop is an ordered list of points. A closed loop does not repeat
// its first point; an open loop (an arc, a polyline) is used as it is. The
// band/cap/annulus helpers state their normal for loops that run counter-
// clockwise about an axis (right-hand rule): with `Radial::Outward` a band
// faces away from the axis, with `Axial::Plus` a cap faces along +axis.
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/vec3.hpp"
#include "walls/triangle_mesh.hpp"

namespace demix::devices {

using Loop = std::vector<Vec3>;

enum class Radial { Outward, Inward };  // band normal: away from / towards the axis
enum class Axial { Plus, Minus };       // cap or annulus normal: along +axis / -axis

// An orthonormal frame with e1 x e2 = axis; polar angle phi is measured from
// e1 towards e2, h along the axis.
struct Frame {
  Vec3 origin;
  Vec3 e1{1, 0, 0}, e2{0, 1, 0}, axis{0, 0, 1};
  Vec3 at(double radius, double phi, double h) const;
};

// Number of equal parts so that no part exceeds max_edge (at least 1;
// max_edge <= 0 means one part).
int divisions(double length, double max_edge);

// Closed loop of `segments` points on a circle, counter-clockwise about the axis,
// the first at phi = 0.
Loop circle(const Frame& f, double radius, double h, int segments);
// Open arc of segments + 1 points from phi0 to phi1.
Loop arc(const Frame& f, double radius, double h, double phi0, double phi1, int segments);
// Points of a polyline through `corners`, each side split into parts no longer
// than max_edge; closed: the last corner joins the first (not repeated).
Loop polyline(const std::vector<Vec3>& corners, double max_edge, bool closed);
// The same loop moved by `offset`.
Loop shifted(const Loop& loop, const Vec3& offset);

class MeshBuilder {
 public:
  explicit MeshBuilder(double tolerance = 1e-9) : tol_(tolerance) {}

  // Index of the vertex at p, reusing one within the tolerance.
  std::int32_t vertex(const Vec3& p);
  void triangle(std::int32_t a, std::int32_t b, std::int32_t c) { mesh_.triangles.push_back({a, b, c}); }
  void triangle(const Vec3& a, const Vec3& b, const Vec3& c) { triangle(vertex(a), vertex(b), vertex(c)); }
  // Quad a, b, c, d counter-clockwise seen from the particle side: triangles
  // (a, b, c) and (a, c, d); normal along (b - a) x (d - a).
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
  // The quad a, b, c, d split into nu x nv bilinear cells (nu along a->b and
  // d->c, nv along a->d and b->c); same normal as quad().
  void quad_grid(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int nu, int nv);
  // Every triangle of another mesh, its vertices merged with this one's.
  void add(const TriangleMesh& mesh);

  const TriangleMesh& mesh() const { return mesh_; }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  struct Key {
    std::int64_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  double tol_;
  TriangleMesh mesh_;
  std::unordered_map<Key, std::vector<std::int32_t>, KeyHash> cells_;
};

// Band between two loops of equal length (rows x segments quads), `lower`
// before `upper` along the axis; each point moves on the straight line
// between the two loops (so a band of two circles of different radii is a
// cone frustum).
void band(MeshBuilder& b, const Loop& lower, const Loop& upper, int rows, bool closed, Radial normal);
// The loop filled towards `centre` with `rings` concentric rings (the
// innermost a fan). An open loop whose ends lie on a line through the centre
// (a half circle about its centre) gives a half disk.
void cap(MeshBuilder& b, const Loop& loop, const Vec3& centre, int rings, bool closed, Axial normal);
// The area between two loops of equal length, `inner` nearer the axis.
void annulus(MeshBuilder& b, const Loop& inner, const Loop& outer, int rings, bool closed, Axial normal);

// Faces of an axis-aligned box; each face split so no edge exceeds max_edge.
// inward: normals into the box (a container); otherwise out of it (a solid).
struct BoxFaces {
  bool x_lo = true, x_hi = true, y_lo = true, y_hi = true, z_lo = true, z_hi = true;
};
void box(MeshBuilder& b, const Vec3& lo, const Vec3& hi, BoxFaces faces, bool inward, double max_edge);

// Throws std::invalid_argument("<device>: <message>") unless ok (parameter checks).
void check_parameter(bool ok, const char* device, const char* message);

// Normal (unit, right-hand rule) and area of triangle t.
Vec3 triangle_normal(const TriangleMesh& m, std::size_t t);
double triangle_area(const TriangleMesh& m, std::size_t t);

}  // namespace demix::devices
