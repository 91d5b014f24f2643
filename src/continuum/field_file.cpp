#include "continuum/field_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"

namespace demix::continuum {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

}  // namespace

FieldData read_field(const std::string& path, int window, const std::string& key) {
  std::ifstream in(path);
  auto fail = [&](int line, const std::string& msg) { throw InputError(SourcePlace{path, line, 1, key}, msg); };
  if (!in) fail(0, "cannot open the field file");
  std::string line;
  if (!std::getline(in, line)) fail(1, "the field file is empty");
  const std::vector<std::string> head = split(line);
  auto column = [&](const std::string& name, bool required = true) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) {
      if (required) fail(1, fmt::format("no column '{}': not a coarse_grain file? The header is: {}", name, line));
      return -1;
    }
    return static_cast<int>(it - head.begin());
  };
  const bool rings = column("ir", false) >= 0;
  FieldData f;
  f.grid.geometry = rings ? Geometry::Axisymmetric : Geometry::Cartesian;
  const int c_start = column("time_start_s"), c_end = column("time_end_s"), c_samples = column("samples");
  const int c_solid = column("solid_fraction"), c_shear = column("shear_rate_1_s");
  std::vector<int> c_index, c_pos, c_vel;
  if (rings) {
    c_index = {column("ir"), column("iz")};
    c_pos = {column("r_m"), column("z_m")};
    c_vel = {column("velocity_r_m_s"), column("velocity_z_m_s")};
  } else {
    c_index = {column("iu"), column("iv"), column("iw")};
    c_pos = {column("u_m"), column("v_m"), column("w_m")};
    c_vel = {column("velocity_u_m_s"), column("velocity_v_m_s"), column("velocity_w_m_s")};
  }
  std::vector<int> c_frac;
  for (std::size_t k = 0; k < head.size(); ++k)
    if (head[k].rfind("fraction_", 0) == 0) {
      f.species.push_back(head[k].substr(9));
      c_frac.push_back(static_cast<int>(k));
    }
  // Rows by window (a window's rows run consecutively, cell by cell).
  struct Row {
    int line;
    std::vector<std::string> cells;
  };
  std::vector<std::vector<Row>> windows;
  std::string last_start;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> cells = split(line);
    if (cells.size() != head.size()) fail(n, fmt::format("the row has {} cells, the header {}", cells.size(), head.size()));
    if (windows.empty() || cells[c_start] != last_start) {
      windows.emplace_back();
      last_start = cells[c_start];
    }
    windows.back().push_back({n, std::move(cells)});
  }
  if (windows.empty()) fail(n, "the field file holds no rows");
  const int count = static_cast<int>(windows.size());
  const int w = window < 0 ? count + window : window;
  if (w < 0 || w >= count) fail(n, fmt::format("no window {}: the file has {} (0 to {}, or -1 for the last)", window, count, count - 1));
  for (const auto& win : windows) f.window_starts.push_back(std::stod(win.front().cells[c_start]));
  const std::vector<Row>& rows = windows[w];
  auto number = [&](const Row& r, int c) {
    try {
      const double v = std::stod(r.cells[c]);
      return std::isnan(v) ? 0.0 : v;
    } catch (const std::exception&) {
      fail(r.line, fmt::format("'{}' in column '{}' is not a number", r.cells[c], head[c]));
    }
    return 0.0;
  };
  // Grid: the largest index + 1 per axis; resolved axes are those with more than one.
  const int axes = rings ? 2 : 3;
  std::vector<int> size(axes, 0);
  for (const Row& r : rows)
    for (int a = 0; a < axes; ++a) size[a] = std::max(size[a], static_cast<int>(number(r, c_index[a])) + 1);
  std::vector<int> resolved;
  for (int a = 0; a < axes; ++a)
    if (rings || size[a] > 1) resolved.push_back(a);
  if (resolved.size() > 2) fail(rows.front().line, "the field is 3D; the continuum model takes 1D or 2D fields (one axis with a single cell)");
  if (resolved.empty()) resolved.push_back(axes - 1);
  const int ax = resolved.size() == 2 ? resolved[0] : -1, az = resolved.back();
  f.grid.nx = ax >= 0 ? size[ax] : 1;
  f.grid.nz = size[az];
  if (static_cast<int>(rows.size()) != f.grid.nx * f.grid.nz)
    fail(rows.front().line, fmt::format("window {} has {} rows, not the grid's {} x {}", w, rows.size(), f.grid.nx, f.grid.nz));
  // Cell sizes from the centres (2 x the first centre: the grid starts at 0).
  f.grid.dx = ax >= 0 ? 2 * number(rows.front(), c_pos[ax]) : 1.0;
  f.grid.dz = 2 * number(rows.front(), c_pos[az]);
  f.grid.x0 = f.grid.z0 = 0;
  const Row& first = rows.front();
  f.time_start = number(first, c_start);
  f.time_end = number(first, c_end);
  f.samples = static_cast<int>(number(first, c_samples));
  const int cells = f.grid.cells();
  f.solid_fraction.assign(cells, 0.0);
  f.fraction.assign(f.species.size(), std::vector<double>(cells, 0.0));
  f.ux.assign(cells, 0.0);
  f.uz.assign(cells, 0.0);
  f.shear_rate.assign(cells, 0.0);
  std::vector<char> seen(cells, 0);
  for (const Row& r : rows) {
    const int i = ax >= 0 ? static_cast<int>(number(r, c_index[ax])) : 0;
    const int k = static_cast<int>(number(r, c_index[az]));
    const int c = f.grid.cell(i, k);
    if (seen[c]) fail(r.line, fmt::format("cell ({}, {}) appears twice in window {}", i, k, w));
    seen[c] = 1;
    f.solid_fraction[c] = number(r, c_solid);
    for (std::size_t s = 0; s < c_frac.size(); ++s) f.fraction[s][c] = number(r, c_frac[s]);
    f.ux[c] = ax >= 0 ? number(r, c_vel[rings ? 0 : ax]) : 0.0;
    f.uz[c] = number(r, c_vel[rings ? 1 : az]);
    f.shear_rate[c] = number(r, c_shear);
  }
  return f;
}

}  // namespace demix::continuum
