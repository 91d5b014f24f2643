#include "continuum/grid.hpp"

#include <numbers>
#include <stdexcept>
#include <string>

namespace demix::continuum {

double Grid::volume(int i) const {
  if (geometry == Geometry::Cartesian) return dx * dz * depth;
  const double r0 = x_face(i), r1 = x_face(i + 1);
  return std::numbers::pi * (r1 * r1 - r0 * r0) * dz;
}

double Grid::area_x(int i_face) const {
  if (geometry == Geometry::Cartesian) return dz * depth;
  return 2 * std::numbers::pi * x_face(i_face) * dz;
}

double Grid::area_z(int i) const {
  if (geometry == Geometry::Cartesian) return dx * depth;
  const double r0 = x_face(i), r1 = x_face(i + 1);
  return std::numbers::pi * (r1 * r1 - r0 * r0);
}

void check_grid(const Grid& g) {
  if (g.nx < 1 || g.nz < 1) throw std::invalid_argument("the grid needs at least one cell in x and in z");
  if (!(g.dx > 0) || !(g.dz > 0)) throw std::invalid_argument("the grid's cell sizes must be positive");
  if (g.geometry == Geometry::Cartesian && !(g.depth > 0))
    throw std::invalid_argument("a Cartesian grid's depth must be positive");
  if (g.geometry == Geometry::Axisymmetric && g.x0 < 0)
    throw std::invalid_argument("an axisymmetric grid starts at a radius >= 0, not " + std::to_string(g.x0));
  if (!g.inside.empty() && static_cast<int>(g.inside.size()) != g.cells())
    throw std::invalid_argument("the grid's mask has " + std::to_string(g.inside.size()) + " cells, not " +
                                std::to_string(g.cells()));
}

}  // namespace demix::continuum
