#pragma once
// Checks and measures on a TriangleMesh (walls/triangle_mesh.hpp): area,
// closedness, the rim of an open surface, and the vertex map behind weld().
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "walls/triangle_mesh.hpp"

namespace demix {

// Total area of the triangles (m^2 for a mesh in metres).
double mesh_area(const TriangleMesh& mesh);

// True when every undirected edge is shared by exactly two triangles, i.e. the
// surface has no rim and no edge where three or more triangles meet. Edges
// are compared by vertex index, so weld() the mesh first. The orientation of
// the triangles is not checked. An empty mesh is not closed.
bool is_closed(const TriangleMesh& mesh);

// The edges used by exactly one triangle (the rim of an open surface), each
// as {from, to} in the direction it runs in its triangle, in the order of the
// triangles and their edges (t[0]->t[1], t[1]->t[2], t[2]->t[0]). Edges from
// a vertex to itself (degenerate triangles) are ignored.
std::vector<std::array<std::int32_t, 2>> boundary_edges(const TriangleMesh& mesh);

// The vertex merge behind weld(): for every input vertex, the index of the
// output vertex it merges into. A vertex merges into the earliest output
// vertex within `tolerance` (distance <= tolerance); otherwise it becomes a
// new output vertex at its own position. Output vertices are therefore the
// first occurrences, in input order. tolerance <= 0 (or NaN) merges only
// exactly equal positions. `merged` receives the output vertices.
std::vector<std::int32_t> weld_vertex_map(const std::vector<Vec3>& vertices, double tolerance,
                                          std::vector<Vec3>& merged);

}  // namespace demix
