#pragma once
// What a probe measures, where, on which species and how often: the typed
// form of a [[probe]] table of a scenario file (scenario/parse_probes.cpp).
// docs/measures.md gives every measure, its keys and its formula.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fill/region.hpp"
#include "measure/binning.hpp"
#include "measure/coarse_grain.hpp"

namespace demix {

enum class Measure {
  LocalGrid,       // study 000: five-level grid over a slab
  SamplingIndex,   // study 003: SI in a sampling region
  Mixing,          // Lacey, Danckwerts, RSD on a bin grid, swept over bin sizes
  VerticalRadial,  // study 004: D_sv, D_sr and their kinetics fit
  Distribution,    // study 004: densities of height and radius, number maps
  Contacts,        // studies 003/004: coordination, counts and forces by type, roses
  ForceChains,     // study 004: strong contacts as VTK lines
  Trajectories,    // chosen particles over time
  Annuli,          // study 002: species volume in annuli about the drum axis
  RadialArea,      // study 002: normalised radial area
  FlowingLayer,    // study 002: speeds of species pairs in the flowing layer
  Discharge,       // studies 000/001: mass flow and fines fraction of the stream
  RegionCount,     // particles and mass per species inside a region over time
  CoarseGrain,     // continuum fields on a grid (measure/coarse_grain.hpp)
};

struct ProbeSpec {
  std::string name;
  Measure measure = Measure::VerticalRadial;
  std::string measure_name;  // as written
  double every = 0;          // s of simulated time between samples
  std::vector<std::string> stages;  // sample only in these stages (empty: all)
  std::vector<int> species;         // species indices; their roles depend on the measure
  Vec3 base, axis{0, 0, 1};         // axis of the bed or drum
  std::optional<Region> region;     // sampling_index, region_count (required); mixing, vertical_radial

  LocalGridSpec grid;               // local_grid
  double reference_fraction = -1;   // local_grid, sampling_index: x0 (< 0: from the first sample)
  double max_fraction = 1;          // sampling_index: x_max
  double full_mass_share = 0.2;     // sampling_index: window where mass > share * full mass
  BinShape bin_shape = BinShape::Cubic;  // mixing
  std::vector<double> bin_sizes;    // mixing: m (rad for circumferential)
  int min_particles = 5;            // mixing
  double bin = 0.002;               // annuli thickness, distribution bin (m)
  double r_max = 0;                 // annuli, distribution: outer radius (0: from the particles)
  double cell = 0.005;              // distribution maps, radial area mask (m)
  Vec3 plane_u{1, 0, 0}, plane_v{0, 0, 1};  // contacts roses; radial area, flowing layer cross-section
  int rose_bins = 36;
  bool with_walls = false;
  double force_factor = 1.0;        // force_chains: contacts above factor x mean normal force
  std::vector<std::int64_t> ids;    // trajectories
  double angular_velocity = 0;      // flowing_layer: drum rotation (rad/s) about axis
  double speed_threshold = 0;       // flowing_layer: m/s relative to the rigid rotation
  double reference_time = -1;       // radial_area: reference instant (< 0: the last sample)
  Vec3 outlet_point, outlet_normal{0, 0, -1};  // discharge: plane; normal points out of the device
  CoarseGrainSpec coarse_grain;     // coarse_grain
  bool contacts_needed() const {
    return measure == Measure::Contacts || measure == Measure::ForceChains ||
           (measure == Measure::CoarseGrain && coarse_grain.stress);
  }
};

}  // namespace demix
