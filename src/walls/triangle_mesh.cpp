#include "walls/triangle_mesh.hpp"

#include <string>

#include "core/error.hpp"
#include "walls/mesh_tools.hpp"

namespace demix {

// Vertices merge into the earliest vertex within `tolerance` (a hash grid of
// cells of edge `tolerance`, see weld_vertex_map in walls/mesh_tools.hpp), so
// the output keeps the first occurrences in input order. Triangles are
// remapped in their input order; those that end with two equal indices are
// dropped. tolerance <= 0 merges exactly equal positions only.
TriangleMesh weld(const TriangleMesh& mesh, double tolerance) {
  const auto nv = static_cast<std::int64_t>(mesh.vertices.size());
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k)
    for (const std::int32_t i : mesh.triangles[k])
      if (i < 0 || i >= nv)
        throw RunError("weld: triangle " + std::to_string(k) + " refers to vertex " + std::to_string(i) +
                       " but the mesh has " + std::to_string(nv) + " vertices");
  TriangleMesh out;
  const std::vector<std::int32_t> map = weld_vertex_map(mesh.vertices, tolerance, out.vertices);
  out.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const std::array<std::int32_t, 3> r{map[t[0]], map[t[1]], map[t[2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[2] == r[0]) continue;
    out.triangles.push_back(r);
  }
  return out;
}

}  // namespace demix
