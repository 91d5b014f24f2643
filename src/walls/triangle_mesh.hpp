#pragma once
// A triangle surface: shared vertices and triangles as vertex index triples.
// Used for STL geometry and for the built-in devices; a mesh wall turns it
// into a contact surface (walls/mesh_surface.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace demix {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::int32_t, 3>> triangles;

  std::size_t size() const { return triangles.size(); }
  void add(const TriangleMesh& other) {
    const auto base = static_cast<std::int32_t>(vertices.size());
    vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
    for (auto t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
};

// Merge vertices closer than `tolerance` (m) so that triangles that meet share
// their vertices (STL files repeat every vertex per triangle).
TriangleMesh weld(const TriangleMesh& mesh, double tolerance);

}  // namespace demix
