#pragma once
// A mesh wall's candidate list built from its triangles: which particles
// reach which triangles within their radius plus a margin.
//
// Asking each particle for its triangles (MeshSurface::near_triangles) costs
// a query per particle and wall, most of them inside the device, far from
// every triangle; the silo benchmark's list builds spent half their time so.
// Here the particles inside the mesh's world box go into a grid of cells, and
// each triangle looks at the cells its box (grown by the largest reach) meets:
// the work goes with the surface, not with the volume. Each pair found is put
// to near_triangles's own tests (MeshSurface::may_reach, bound_reaches,
// within) in the mesh frame, so the lists are those near_triangles gives,
// to the bit: the particles ascending, each one's triangles ascending.
// Triangles are shared by the threads in chunks taken in order, so the lists
// do not depend on the thread count.
#include <cstdint>
#include <utility>
#include <vector>

#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

class MeshCandidates {
 public:
  // For wall (a mesh): `list` the particles (not superquadrics) with a
  // triangle within radius + margin, ascending; per listed particle the
  // count of those triangles in `counts`, and the triangles, ascending, one
  // particle after another, in `tris`.
  void find(const Wall& wall, const Particles& p, double margin, int threads, std::vector<std::int32_t>& list,
            std::vector<std::int32_t>& counts, std::vector<std::int32_t>& tris);

 private:
  // The particles that may reach the mesh: their slots, places in the mesh
  // frame and reaches (radius + margin).
  struct Entry {
    std::int32_t slot;
    Vec3 local;
    double reach;
  };
  std::vector<std::vector<Entry>> entries_;  // per chunk of particles
  std::vector<std::int32_t> slot_;
  std::vector<Vec3> local_;
  std::vector<double> reach_;
  struct Sphere {
    Vec3 centre;  // in the mesh's frame
    double reach;
  };
  std::vector<Sphere> in_cells_;  // local_ and reach_ in cell order (cell_items_)
  // Their cells (compressed rows over the cells, entries index the arrays above).
  std::vector<std::int32_t> cell_start_, cell_items_, cell_of_, cell_fill_;
  std::vector<std::size_t> chunk_first_;             // each chunk's first entry
  std::vector<std::pair<Vec3, Vec3>> chunk_bounds_;  // each chunk's box of positions
  std::vector<Vec3> world_vertex_;
  // Per chunk of triangles, the pairs it found: (particle entry, triangle).
  std::vector<std::vector<std::int64_t>> found_;
  std::vector<std::int32_t> per_entry_;
};

}  // namespace demix
