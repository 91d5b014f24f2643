// The keys of a `coarse_grain` probe (docs/measures.md), read into a
// CoarseGrainSpec with the scenario reader's file:line:key errors.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "measure/coarse_grain_parse.hpp"

namespace demix {
namespace {

Vec3 unit_vector(const TomlReader& t, const std::string& key, Vec3 fallback) {
  const Vec3 v = t.vec3(key, fallback);
  if (norm(v) == 0) t.fail(key, "must be a non-zero vector");
  return normalized(v);
}

}  // namespace

CoarseGrainSpec parse_coarse_grain(const TomlReader& t, int species) {
  CoarseGrainSpec g;
  g.species = species;
  const std::string geo = t.choice("geometry", {"cartesian", "axisymmetric"}, "cartesian");
  g.geometry = geo == "axisymmetric" ? CgGeometry::Axisymmetric : CgGeometry::Cartesian;
  const bool rings = g.geometry == CgGeometry::Axisymmetric;
  t.require("cells");
  const std::vector<double> cells = t.numbers("cells");
  const std::size_t dims = rings ? 2 : 3;
  const char* cells_help = rings ? "give [n_r, n_z], whole numbers >= 1" : "give [n_u, n_v, n_w], whole numbers >= 1 (1: averaged over that axis's slab)";
  if (cells.size() != dims) t.fail("cells", cells_help);
  for (double c : cells)
    if (c < 1 || c != std::floor(c) || c > 4096) t.fail("cells", fmt::format("{} is not valid: {}, at most 4096", c, cells_help));
  t.require("cell");
  std::vector<double> sizes;
  if (t.node("cell")->is_number()) {
    sizes.assign(dims, t.number("cell"));
  } else {
    sizes = t.numbers("cell");
    if (sizes.size() != dims) t.fail("cell", rings ? "give one size or [dr, dz] (m)" : "give one size or [du, dv, dw] (m)");
  }
  for (double s : sizes)
    if (!(s > 0)) t.fail("cell", fmt::format("cell sizes must be positive, found {}", s));
  if (rings) {
    g.cells[0] = static_cast<int>(cells[0]);
    g.cells[2] = static_cast<int>(cells[1]);
    g.cell[0] = sizes[0];
    g.cell[1] = 1;
    g.cell[2] = sizes[1];
    g.base = t.vec3("base", {0, 0, 0});
    g.axis = unit_vector(t, "axis", {0, 0, 1});
    g.z_min = t.number("z_min", 0);
  } else {
    for (int a = 0; a < 3; ++a) {
      g.cells[a] = static_cast<int>(cells[a]);
      g.cell[a] = sizes[a];
    }
    g.origin = t.vec3("origin");
    const char* keys[3] = {"u", "v", "w"};
    const Vec3 defaults[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; ++a) g.axes[a] = unit_vector(t, keys[a], defaults[a]);
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b)
        if (std::fabs(dot(g.axes[a], g.axes[b])) > 1e-6)
          t.fail(keys[b], fmt::format("must be perpendicular to '{}': the grid's axes are orthonormal", keys[a]));
  }
  if (static_cast<double>(g.cells[0]) * g.cells[1] * g.cells[2] > 2e7)
    t.fail("cells", "more than 20 million cells; use fewer or larger cells");
  g.kernel = t.choice("kernel", {"gauss", "bins"}, "gauss") == "bins" ? CgKernel::Bins : CgKernel::Gauss;
  double smallest = 1e300;
  for (int a = 0; a < 3; ++a)
    if (rings ? a != 1 : g.resolved(a)) smallest = std::min(smallest, g.cell[a]);
  if (smallest == 1e300) smallest = g.cell[0];
  g.width = t.number("width", smallest);
  t.positive("width", g.width);
  if (g.kernel == CgKernel::Gauss && g.width < 0.25 * smallest)
    t.fail("width", fmt::format("{} m is less than a quarter of the cell ({} m): the kernel would not be resolved "
                                "and the field would alias the particles; use wider kernels, smaller cells, or "
                                "kernel = \"bins\"",
                                g.width, smallest));
  g.cutoff = t.number("cutoff", 3);
  t.in_range("cutoff", g.cutoff, 1, false, 10, false);
  g.stress = t.boolean("stress", false);
  if (g.stress && rings) t.fail("stress", "is computed on Cartesian grids only");
  g.min_solid_fraction = t.number("min_solid_fraction", 0.05);
  t.in_range("min_solid_fraction", g.min_solid_fraction, 0, false, 1, false);
  g.window = t.number("window", 0);
  t.non_negative("window", g.window);
  g.start = t.number("start", 0);
  t.non_negative("start", g.start);
  return g;
}

}  // namespace demix
