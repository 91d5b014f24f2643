#pragma once
// The finite-volume grid of the continuum models: nx x nz cells over a
// rectangle in the (x, z) plane, z up. Cartesian cells have a depth (the
// extent in y); 1D columns are nx = 1. Axisymmetric cells are rings about
// the z axis, x being the radius r >= 0, so that cell volumes and face areas
// are those of rings (pi (r1^2 - r0^2) dz, 2 pi r dz). Cells outside the
// material's container (a silo wall, the air above a drum's bed) are masked
// out; faces between a cell inside and one outside carry no flux.
#include <cstdint>
#include <vector>

namespace demix::continuum {

enum class Geometry { Cartesian, Axisymmetric };

struct Grid {
  Geometry geometry = Geometry::Cartesian;
  int nx = 1, nz = 1;
  double x0 = 0, z0 = 0;    // lower corner (m); axisymmetric: x0 = inner radius >= 0
  double dx = 1, dz = 1;    // cell size (m)
  double depth = 1;         // Cartesian: extent in y (m); ignored for rings
  std::vector<std::uint8_t> inside;  // per cell, 1 = holds material; empty = every cell

  int cells() const { return nx * nz; }
  int cell(int i, int k) const { return i + nx * k; }
  double xc(int i) const { return x0 + (i + 0.5) * dx; }
  double zc(int k) const { return z0 + (k + 0.5) * dz; }
  double x_face(int i) const { return x0 + i * dx; }  // i in [0, nx]
  double z_face(int k) const { return z0 + k * dz; }  // k in [0, nz]
  bool is_inside(int c) const { return inside.empty() || inside[c] != 0; }

  double volume(int i) const;          // of a cell in column i (every row alike)
  double area_x(int i_face) const;     // of the face at x_face(i_face), one row
  double area_z(int i) const;          // of a horizontal face over column i

  // Faces: x-faces indexed i + (nx + 1) k for i in [0, nx]; z-faces i + nx k for k in [0, nz].
  int x_faces() const { return (nx + 1) * nz; }
  int z_faces() const { return nx * (nz + 1); }
};

// A grid's consistency (sizes positive, r >= 0, mask size); throws
// std::invalid_argument with the reason.
void check_grid(const Grid& g);

}  // namespace demix::continuum
