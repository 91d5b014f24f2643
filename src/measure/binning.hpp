#pragma once
// Grids of bins over a particle bed (cubic, vertical, radial about an axis,
// circumferential about an axis), the local segregation grid of study 000
// and the annuli of study 002. A particle belongs to the bin holding its
// centre.
#include <array>
#include <optional>
#include <vector>

#include "fill/region.hpp"
#include "measure/mixing.hpp"
#include "measure/snapshot.hpp"

namespace demix {

enum class BinShape { Cubic, Vertical, Radial, Circumferential };

struct BinGrid {
  BinShape shape = BinShape::Cubic;
  Vec3 base;            // origin of the grid / a point on the axis
  Vec3 axis{0, 0, 1};   // unit axis (vertical, radial, circumferential grids)
  double size = 0.01;   // bin edge (m), or sector angle (rad) for circumferential
};

// The composition of every non-empty bin for species `species` (mass of it,
// total mass, count), over particles whose centre is inside `region` (all
// when none). Bins come out in a fixed order (by bin index).
std::vector<Bin> bin_composition(const Snapshot& s, const BinGrid& g, int species, const Region* region);

// --- Study 000: the local segregation grid ---------------------------------
// Square cells over a plane slab spanned by unit vectors u (across) and v
// (up) from `origin` (a lower corner), `width` x `height`, `thickness` thick
// about the plane. Per cell, r = (mass fraction of the species) / x0, with x0
// its initial fraction; five levels by four thresholds t1 < t2 < t3 < t4:
//   r < t1: "--";  t1 <= r < t2: "-";  t2 <= r <= t3: "0";  t3 < r <= t4: "+";  r > t4: "++".
// Cells holding fewer than `min_particles`, or (with a thickness) whose
// solid fraction, particle volume / (cell^2 thickness), is below
// `min_solid_fraction`, are "nearly empty" and not classed: the second rule
// leaves out cells that a wall cuts (they are partly outside the device, and
// lean towards the small species by geometry).
// Bands across the slab by the distance |u - width/2| of the cell centre
// from the centre line: centre below centre_half, middle below middle_half,
// edge beyond.
struct LocalGridSpec {
  Vec3 origin, u{1, 0, 0}, v{0, 0, 1};
  double width = 0, height = 0, cell = 0.01, thickness = 0;
  int species = 0;
  std::array<double, 4> thresholds{0.5, 0.9, 1.1, 1.5};
  double centre_half = 0, middle_half = 0;  // m; 0 = width/6 and width/3
  int min_particles = 3;
  double min_solid_fraction = 0;  // 0: no solid-fraction rule
};

inline constexpr const char* kLevelNames[5] = {"--", "-", "0", "+", "++"};
inline constexpr const char* kBandNames[3] = {"centre", "middle", "edge"};

struct LocalCell {
  int iu = 0, iv = 0;
  double mass = 0, mass_species = 0, volume = 0;
  int count = 0;
  double ratio = 0;
  int level = -1;  // 0..4 as kLevelNames, -1 = empty
  int band = 0;    // 0..2 as kBandNames
};

struct LocalGridResult {
  std::vector<LocalCell> cells;                  // every cell, row by row
  std::array<std::array<int, 5>, 3> level_count{};  // [band][level]
  std::array<int, 3> occupied{}, empty{};         // per band
};

int classify_level(double ratio, const std::array<double, 4>& t);
LocalGridResult local_grid(const Snapshot& s, const LocalGridSpec& g, double x0);
// Mass fraction of `species` over the particles inside the slab.
double slab_fraction(const Snapshot& s, const LocalGridSpec& g);

// --- Study 002: annuli about a drum axis -----------------------------------
// Particle volume of each species in annuli `thickness` thick about the
// axis, out to r_max: volume[annulus][species].
std::vector<std::vector<double>> annulus_volumes(const Snapshot& s, Vec3 base, Vec3 axis, double thickness,
                                                 double r_max, int species_count);

// Probability density of `values` over [lo, hi) in `bins` bins (integrates to
// the share of values inside the range).
std::vector<double> histogram_density(const std::vector<double>& values, double lo, double hi, int bins);

}  // namespace demix
