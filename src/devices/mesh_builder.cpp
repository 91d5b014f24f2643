#include "devices/mesh_builder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace demix::devices {

Vec3 Frame::at(double radius, double phi, double h) const {
  return origin + e1 * (radius * std::cos(phi)) + e2 * (radius * std::sin(phi)) + axis * h;
}

int divisions(double length, double max_edge) {
  if (!(max_edge > 0) || !(length > 0)) return 1;
  return std::max(1, static_cast<int>(std::ceil(length / max_edge - 1e-9)));
}

Loop circle(const Frame& f, double radius, double h, int segments) {
  Loop out;
  out.reserve(static_cast<std::size_t>(segments));
  for (int i = 0; i < segments; ++i) out.push_back(f.at(radius, 2 * std::numbers::pi * i / segments, h));
  return out;
}

Loop arc(const Frame& f, double radius, double h, double phi0, double phi1, int segments) {
  Loop out;
  out.reserve(static_cast<std::size_t>(segments) + 1);
  for (int i = 0; i <= segments; ++i) out.push_back(f.at(radius, phi0 + (phi1 - phi0) * i / segments, h));
  return out;
}

Loop polyline(const std::vector<Vec3>& corners, double max_edge, bool closed) {
  Loop out;
  const std::size_t n = corners.size();
  const std::size_t sides = closed ? n : (n > 0 ? n - 1 : 0);
  for (std::size_t s = 0; s < sides; ++s) {
    const Vec3 a = corners[s], b = corners[(s + 1) % n];
    const int k = divisions(norm(b - a), max_edge);
    for (int j = 0; j < k; ++j) out.push_back(a + (b - a) * (static_cast<double>(j) / k));
  }
  if (!closed && n > 0) out.push_back(corners.back());
  return out;
}

Loop shifted(const Loop& loop, const Vec3& offset) {
  Loop out = loop;
  for (auto& p : out) p += offset;
  return out;
}

std::size_t MeshBuilder::KeyHash::operator()(const Key& k) const {
  std::size_t h = static_cast<std::size_t>(k.x) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::size_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
  h ^= static_cast<std::size_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
  return h;
}

std::int32_t MeshBuilder::vertex(const Vec3& p) {
  const Key k{static_cast<std::int64_t>(std::floor(p.x / tol_)), static_cast<std::int64_t>(std::floor(p.y / tol_)),
              static_cast<std::int64_t>(std::floor(p.z / tol_))};
  // A vertex within tol lies in this cell or one of its 26 neighbours.
  for (std::int64_t dx = -1; dx <= 1; ++dx)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        const auto it = cells_.find({k.x + dx, k.y + dy, k.z + dz});
        if (it == cells_.end()) continue;
        for (const std::int32_t v : it->second)
          if (norm2(mesh_.vertices[static_cast<std::size_t>(v)] - p) <= tol_ * tol_) return v;
      }
  const auto id = static_cast<std::int32_t>(mesh_.vertices.size());
  mesh_.vertices.push_back(p);
  cells_[k].push_back(id);
  return id;
}

void MeshBuilder::quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const auto ia = vertex(a), ib = vertex(b), ic = vertex(c), id = vertex(d);
  triangle(ia, ib, ic);
  triangle(ia, ic, id);
}

void MeshBuilder::quad_grid(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int nu, int nv) {
  nu = std::max(nu, 1);
  nv = std::max(nv, 1);
  auto point = [&](int i, int j) {
    // Exact corners and edge points as plain lerps, so neighbouring grids
    // produce the same coordinates on a shared edge.
    const double u = static_cast<double>(i) / nu, v = static_cast<double>(j) / nv;
    if (j == 0) return i == nu ? b : a + (b - a) * u;
    if (j == nv) return i == nu ? c : d + (c - d) * u;
    const Vec3 left = a + (d - a) * v, right = b + (c - b) * v;
    if (i == 0) return left;
    if (i == nu) return right;
    return left + (right - left) * u;
  };
  std::vector<std::int32_t> ids(static_cast<std::size_t>((nu + 1) * (nv + 1)));
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) ids[static_cast<std::size_t>(j * (nu + 1) + i)] = vertex(point(i, j));
  auto at = [&](int i, int j) { return ids[static_cast<std::size_t>(j * (nu + 1) + i)]; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      triangle(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      triangle(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
}

void MeshBuilder::add(const TriangleMesh& mesh) {
  std::vector<std::int32_t> map(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) map[i] = vertex(mesh.vertices[i]);
  for (const auto& t : mesh.triangles)
    triangle(map[static_cast<std::size_t>(t[0])], map[static_cast<std::size_t>(t[1])],
             map[static_cast<std::size_t>(t[2])]);
}

namespace {

void check_loops(const Loop& a, const Loop& b, bool closed, const char* what) {
  if (a.size() != b.size() || a.size() < (closed ? 3u : 2u))
    throw std::invalid_argument(std::string(what) + ": loops must have equal length (at least 3 points closed, 2 open)");
}

// Point k of `rows` on the segment from p to q (exact at both ends).
Vec3 between(const Vec3& p, const Vec3& q, int k, int rows) {
  if (k == 0) return p;
  if (k == rows) return q;
  return p + (q - p) * (static_cast<double>(k) / rows);
}

// Quads between two loops of points; `flip` reverses their orientation.
// Unflipped quad i is (p[i], p[i+1], q[i+1], q[i]).
void strip(MeshBuilder& b, const std::vector<std::int32_t>& p, const std::vector<std::int32_t>& q, bool closed,
           bool flip) {
  const std::size_t n = p.size(), m = closed ? n : n - 1;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = (i + 1) % n;
    if (!flip) {
      b.triangle(p[i], p[j], q[j]);
      b.triangle(p[i], q[j], q[i]);
    } else {
      b.triangle(p[i], q[j], p[j]);
      b.triangle(p[i], q[i], q[j]);
    }
  }
}

std::vector<std::int32_t> ring_ids(MeshBuilder& b, const Loop& inner, const Loop& outer, int k, int rings) {
  std::vector<std::int32_t> ids(inner.size());
  for (std::size_t i = 0; i < inner.size(); ++i) ids[i] = b.vertex(between(inner[i], outer[i], k, rings));
  return ids;
}

}  // namespace

void band(MeshBuilder& b, const Loop& lower, const Loop& upper, int rows, bool closed, Radial normal) {
  check_loops(lower, upper, closed, "band");
  rows = std::max(rows, 1);
  // Unflipped: (p[i+1] - p[i]) x (q[i] - p[i]) = tangent x axis = away from the axis.
  std::vector<std::int32_t> prev = ring_ids(b, lower, upper, 0, rows);
  for (int k = 1; k <= rows; ++k) {
    std::vector<std::int32_t> next = ring_ids(b, lower, upper, k, rows);
    strip(b, prev, next, closed, normal == Radial::Inward);
    prev = std::move(next);
  }
}

void annulus(MeshBuilder& b, const Loop& inner, const Loop& outer, int rings, bool closed, Axial normal) {
  check_loops(inner, outer, closed, "annulus");
  rings = std::max(rings, 1);
  // Quad (in[i], out[i], out[i+1], in[i+1]): (radial) x (tangent) = +axis.
  // strip(p, q) unflipped is (p[i], p[i+1], q[i+1], q[i]) with normal
  // tangent x radial = -axis, hence flipped for Plus.
  std::vector<std::int32_t> prev = ring_ids(b, inner, outer, 0, rings);
  for (int k = 1; k <= rings; ++k) {
    std::vector<std::int32_t> next = ring_ids(b, inner, outer, k, rings);
    strip(b, prev, next, closed, normal == Axial::Plus);
    prev = std::move(next);
  }
}

void cap(MeshBuilder& b, const Loop& loop, const Vec3& centre, int rings, bool closed, Axial normal) {
  if (loop.size() < (closed ? 3u : 2u)) throw std::invalid_argument("cap: loop too short");
  rings = std::max(rings, 1);
  const Loop centre_loop(loop.size(), centre);
  // Innermost ring: a fan about the centre; (r1[i] - c) x (r1[i+1] - c) = +axis.
  const std::int32_t c = b.vertex(centre);
  const std::vector<std::int32_t> first = ring_ids(b, centre_loop, loop, 1, rings);
  const std::size_t n = loop.size(), m = closed ? n : n - 1;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = (i + 1) % n;
    if (normal == Axial::Plus)
      b.triangle(c, first[i], first[j]);
    else
      b.triangle(c, first[j], first[i]);
  }
  if (rings == 1) return;
  // The remaining rings as an annulus between ring 1 and the loop.
  Loop inner(n);
  for (std::size_t i = 0; i < n; ++i) inner[i] = b.mesh().vertices[static_cast<std::size_t>(first[i])];
  annulus(b, inner, loop, rings - 1, closed, normal);
}

void box(MeshBuilder& b, const Vec3& lo, const Vec3& hi, BoxFaces faces, bool inward, double max_edge) {
  const Vec3 d = hi - lo;
  const int nx = divisions(d.x, max_edge), ny = divisions(d.y, max_edge), nz = divisions(d.z, max_edge);
  const Vec3 ex{d.x, 0, 0}, ey{0, d.y, 0}, ez{0, 0, d.z};
  // A face from corner o spanned by u and v (nu, nv parts) with inward
  // normal along u x v; outward swaps u and v.
  auto face = [&](const Vec3& o, const Vec3& u, const Vec3& v, int nu, int nv) {
    if (inward)
      b.quad_grid(o, o + u, o + u + v, o + v, nu, nv);
    else
      b.quad_grid(o, o + v, o + u + v, o + u, nv, nu);
  };
  if (faces.z_lo) face(lo, ex, ey, nx, ny);        // x x y = +z
  if (faces.z_hi) face(lo + ez, ey, ex, ny, nx);   // y x x = -z
  if (faces.x_lo) face(lo, ey, ez, ny, nz);        // y x z = +x
  if (faces.x_hi) face(lo + ex, ez, ey, nz, ny);   // z x y = -x
  if (faces.y_lo) face(lo, ez, ex, nz, nx);        // z x x = +y
  if (faces.y_hi) face(lo + ey, ex, ez, nx, nz);   // x x z = -y
}

void check_parameter(bool ok, const char* device, const char* message) {
  if (!ok) throw std::invalid_argument(std::string(device) + ": " + message);
}

Vec3 triangle_normal(const TriangleMesh& m, std::size_t t) {
  const auto& tri = m.triangles[t];
  const Vec3 a = m.vertices[static_cast<std::size_t>(tri[0])], b = m.vertices[static_cast<std::size_t>(tri[1])],
             c = m.vertices[static_cast<std::size_t>(tri[2])];
  return normalized(cross(b - a, c - a));
}

double triangle_area(const TriangleMesh& m, std::size_t t) {
  const auto& tri = m.triangles[t];
  const Vec3 a = m.vertices[static_cast<std::size_t>(tri[0])], b = m.vertices[static_cast<std::size_t>(tri[1])],
             c = m.vertices[static_cast<std::size_t>(tri[2])];
  return 0.5 * norm(cross(b - a, c - a));
}

}  // namespace demix::devices
