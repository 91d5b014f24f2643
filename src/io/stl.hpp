#pragma once
// STL geometry in and out: ASCII and binary, read into a welded TriangleMesh
// (shared vertices) and written with facet normals from the vertex order.
//
// Format: 3D Systems, Inc., "StereoLithography Interface Specification"
// (1988; October 1989 revision, reprinted in M. Burns, "Automated
// Fabrication", 1993, section 6.5). A facet's vertices are listed
// counter-clockwise seen from outside (right-hand rule); its normal points
// outward. The reader recomputes normals from the vertex order and ignores the
// stored ones. The specification's "all coordinates positive" rule is not
// enforced (nobody follows it). STL carries no unit: StlTransform::scale
// converts the file's unit to metres (0.001 for millimetres).
#include <cstddef>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "walls/triangle_mesh.hpp"

namespace demix {

// Placement of the file's geometry, applied to every vertex x as
//   x' = R (scale * x) + translate
// i.e. first scale (about the file's origin), then rotate by rotate_degrees
// about rotate_axis through the origin (right-hand rule: positive angles turn
// counter-clockwise looking down the axis towards the origin; the axis need
// not be of unit length), then translate. scale must be positive (a negative
// scale would mirror the surface and turn it inside out).
struct StlTransform {
  double scale = 1;
  Vec3 rotate_axis{0, 0, 1};
  double rotate_degrees = 0;
  Vec3 translate{};
};

struct StlReadResult {
  TriangleMesh mesh;                  // transformed and welded
  std::size_t dropped_degenerate = 0; // triangles left out (zero area, repeated or welded vertices)
  std::vector<std::string> warnings;  // one sentence each, for the user
};

// Reads an ASCII or binary STL file.
//
// Binary or ASCII: a file whose size is exactly 84 + 50 n bytes, n being the
// triangle count in bytes 80..83, is binary, even when its 80-byte header
// begins with "solid" (many exporters write that); otherwise a file that
// begins with "solid" and holds text is ASCII; anything else is reported as a
// broken binary file. ASCII keywords are case-insensitive, any whitespace
// separates them, and a file may hold several solids one after another.
//
// Triangles are numbered from 1 in file order (across all solids). Errors are
// InputError naming the file and, for ASCII, the line and column; for binary,
// the triangle (in the message and as key "triangle N"): truncated file,
// non-numeric or non-finite coordinate, a facet without exactly 3 vertices,
// missing 'endloop'/'endfacet'/'endsolid', triangle count not matching the
// file size. An InputError with no line or key is also thrown for a file that
// cannot be opened and for an invalid transform.
//
// Triangles with a repeated vertex or an area below 1e-12 * (bounding-box
// diagonal)^2 are dropped, as are triangles whose vertices weld together;
// each group gives one warning naming the first few triangle numbers.
//
// After reading, the transform is applied, then vertices within
// weld_tolerance (metres, after the transform) are merged; a negative value
// means 1e-9 times the bounding-box diagonal, 0 merges only equal positions.
// Vertices come in order of first use by the triangles, triangles in file
// order.
StlReadResult read_stl(const std::string& path, const StlTransform& t = {}, double weld_tolerance = -1);

// Writes `mesh` as one solid named `name` (ASCII) or with a header naming it
// (binary; the header never begins with "solid"). Facet normals are the unit
// normals of the vertex order (right-hand rule), 0 0 0 for a zero-area
// triangle. ASCII numbers are written in the shortest form that reads back
// to the same double; binary stores 32-bit floats (little-endian, as every
// STL reader expects). The file is written to path + ".tmp" and renamed.
// Throws RunError for a triangle index outside the vertices, a non-finite
// vertex, or (binary) a coordinate beyond the float range, before touching
// the file system; OutputError when the file cannot be written.
void write_stl(const std::string& path, const TriangleMesh& mesh, bool binary, const std::string& name = "demix");

}  // namespace demix
