#pragma once
// Reading a field written by the coarse_grain probe (NAME.csv) back into the
// continuum model's grid: one time window, the cells of its two resolved
// axes (the first becomes the model's x, the second its z; a grid with one
// resolved axis becomes a column, nx = 1), in the probe grid's own
// coordinates (measured from its origin), or (r, z) for rings.
#include <string>
#include <vector>

#include "continuum/grid.hpp"

namespace demix::continuum {

struct FieldData {
  Grid grid;                       // geometry, cells, spacing, lower corner 0 (Cartesian depth 1)
  double time_start = 0, time_end = 0;
  int samples = 0;
  std::vector<std::string> species;              // the fraction_* columns, in order
  std::vector<double> solid_fraction;            // per model cell
  std::vector<std::vector<double>> fraction;     // per species, per cell (0 where the CG wrote nan)
  std::vector<double> ux, uz, shear_rate;        // along the model's x and z (0 where nan)
  std::vector<double> window_starts;             // every window in the file
};

// `window`: index into the file's windows (negative: from the last, -1 = last).
// Errors (a missing column, a cell out of order, no such window) name the
// file, line and column as InputError with `key` as the key in the message.
FieldData read_field(const std::string& path, int window, const std::string& key);

}  // namespace demix::continuum
