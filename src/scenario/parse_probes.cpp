// [[probe]] tables: what to measure during a run (docs/measures.md).
#include <cmath>
#include <numbers>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "measure/coarse_grain_parse.hpp"
#include "scenario/parse_parts.hpp"

namespace demix::parse {
namespace {

const std::vector<std::pair<std::string, Measure>> kMeasures = {
    {"local_grid", Measure::LocalGrid},     {"sampling_index", Measure::SamplingIndex},
    {"mixing", Measure::Mixing},            {"vertical_radial", Measure::VerticalRadial},
    {"distribution", Measure::Distribution}, {"contacts", Measure::Contacts},
    {"force_chains", Measure::ForceChains}, {"trajectories", Measure::Trajectories},
    {"annuli", Measure::Annuli},            {"radial_area", Measure::RadialArea},
    {"flowing_layer", Measure::FlowingLayer}, {"discharge", Measure::Discharge},
    {"region_count", Measure::RegionCount},
    {"coarse_grain", Measure::CoarseGrain},
};

Vec3 direction(const TomlReader& t, const std::string& key, Vec3 fallback) {
  const Vec3 v = t.vec3(key, fallback);
  if (norm(v) == 0) t.fail(key, "must be a non-zero vector");
  return normalized(v);
}

// Species by name; `count` > 0 requires exactly that many, 0 at least one.
std::vector<int> species_list(const TomlReader& t, const MaterialTable& m, std::size_t count, const char* roles) {
  t.require("species");
  const std::vector<std::string> names = t.strings("species");
  if ((count > 0 && names.size() != count) || names.empty())
    t.fail("species", count > 0 ? fmt::format("give {} species: {}", count, roles)
                                : fmt::format("give one or more species: {}", roles));
  std::vector<int> out;
  for (const std::string& n : names) {
    const int k = m.find(n);
    if (k < 0) {
      std::vector<std::string> all;
      for (int s = 0; s < m.count(); ++s) all.push_back(m.species(s).name);
      t.fail("species", fmt::format("no species named \"{}\"; defined species are: {}", n, fmt::join(all, ", ")));
    }
    out.push_back(k);
  }
  return out;
}

double positive(const TomlReader& t, const std::string& key, double fallback) {
  const double v = fallback > 0 ? t.number(key, fallback) : t.number(key);
  t.positive(key, v);
  return v;
}

// The plane of a drum cross-section or of a rose diagram: two orthogonal unit vectors.
void plane(const TomlReader& t, Vec3 du, Vec3 dv, Vec3& u, Vec3& v) {
  u = direction(t, "plane_u", du);
  v = direction(t, "plane_v", dv);
  if (std::fabs(dot(u, v)) > 1e-6) t.fail("plane_v", "must be perpendicular to plane_u");
}

void axis_keys(const TomlReader& t, ProbeSpec& p) {
  p.base = t.vec3("base", {0, 0, 0});
  p.axis = direction(t, "axis", {0, 0, 1});
}

// Bins about an axis: the axis, the bin width (under `bin_key`) and r_max.
void radial_bins(const TomlReader& t, ProbeSpec& p, const std::string& bin_key) {
  axis_keys(t, p);
  p.bin = positive(t, bin_key, 0.002);
  p.r_max = t.number("r_max", 0);
  t.non_negative("r_max", p.r_max);
}

}  // namespace

ProbeSpec probe(const TomlReader& t, const Scenario& s) {
  ProbeSpec p;
  p.name = t.string("name");
  if (p.name.empty() || p.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                            std::string::npos)
    t.fail("name", "use letters, digits, '_' and '-' only: the name becomes a file name");
  std::vector<std::string> names;
  for (const auto& [n, m] : kMeasures) names.push_back(n);
  p.measure_name = t.choice("measure", names, "");
  for (const auto& [n, m] : kMeasures)
    if (n == p.measure_name) p.measure = m;
  p.every = positive(t, "every", 0);
  if (t.has("stages")) {
    p.stages = t.strings("stages");
    for (const std::string& st : p.stages) {
      bool found = false;
      for (const StageConfig& c : s.stages) found = found || c.name == st;
      if (!found) t.fail("stages", fmt::format("no stage named \"{}\"", st));
    }
  }
  const MaterialTable& m = s.materials;
  switch (p.measure) {
    case Measure::VerticalRadial:
      p.species = species_list(t, m, 2, "the large species, then the small one");
      axis_keys(t, p);
      if (t.has("region")) p.region = region(*t.table("region"), s.named_regions);  // the bed's particles only
      break;
    case Measure::LocalGrid: {
      p.species = species_list(t, m, 1, "the species whose fraction is mapped");
      LocalGridSpec& g = p.grid;
      g.origin = t.vec3("origin");
      g.u = direction(t, "u", {1, 0, 0});
      g.v = direction(t, "v", {0, 0, 1});
      if (std::fabs(dot(g.u, g.v)) > 1e-6) t.fail("v", "must be perpendicular to u");
      g.width = positive(t, "width", 0);
      g.height = positive(t, "height", 0);
      g.cell = positive(t, "cell", 0.01);
      g.thickness = t.number("thickness", 0);
      t.non_negative("thickness", g.thickness);
      if (t.has("thresholds")) {
        const auto th = t.numbers("thresholds");
        if (th.size() != 4 || !(th[0] > 0 && th[0] < th[1] && th[1] < th[2] && th[2] < th[3]))
          t.fail("thresholds", "give four increasing positive ratios t1 < t2 < t3 < t4 (default [0.5, 0.9, 1.1, 1.5])");
        for (int k = 0; k < 4; ++k) g.thresholds[k] = th[k];
      }
      g.centre_half = t.number("centre_half_width", g.width / 6);
      g.middle_half = t.number("middle_half_width", g.width / 3);
      if (!(g.centre_half > 0 && g.centre_half < g.middle_half))
        t.fail("middle_half_width", "needs 0 < centre_half_width < middle_half_width");
      g.min_particles = static_cast<int>(t.integer("min_particles", 3));
      if (g.min_particles < 1) t.fail("min_particles", "must be 1 or more");
      g.min_solid_fraction = t.number("min_solid_fraction", 0);
      t.in_range("min_solid_fraction", g.min_solid_fraction, 0, false, 1, true);
      if (g.min_solid_fraction > 0 && g.thickness <= 0)
        t.fail("min_solid_fraction", "needs the slab's 'thickness' (> 0) to know the cell volume");
      p.reference_fraction = t.number("reference_fraction", -1);
      if (t.has("reference_fraction")) t.in_range("reference_fraction", p.reference_fraction, 0, true, 1, false);
      break;
    }
    case Measure::SamplingIndex: {
      p.species = species_list(t, m, 1, "the species whose mass ratio is sampled (the pellets of study 003)");
      t.require("region");
      p.region = region(*t.table("region"), s.named_regions);
      p.reference_fraction = t.number("reference_fraction", -1);
      if (t.has("reference_fraction")) t.in_range("reference_fraction", p.reference_fraction, 0, true, 1, false);
      p.max_fraction = t.number("max_fraction", 1);
      t.in_range("max_fraction", p.max_fraction, 0, false, 1, false);
      p.full_mass_share = t.number("full_mass_share", 0.2);
      t.in_range("full_mass_share", p.full_mass_share, 0, false, 1, true);
      break;
    }
    case Measure::Mixing: {
      p.species = species_list(t, m, 1, "the species whose fraction is binned");
      const std::string g = t.choice("grid", {"cubic", "vertical", "radial", "circumferential"}, "cubic");
      p.bin_shape = g == "vertical" ? BinShape::Vertical
                    : g == "radial" ? BinShape::Radial
                    : g == "circumferential" ? BinShape::Circumferential
                                             : BinShape::Cubic;
      axis_keys(t, p);
      t.require("bin_sizes");
      p.bin_sizes = t.numbers("bin_sizes");
      if (p.bin_sizes.empty()) t.fail("bin_sizes", "give one or more bin sizes");
      for (double& b : p.bin_sizes) {
        if (!(b > 0)) t.fail("bin_sizes", fmt::format("{} is not a positive size", b));
        if (p.bin_shape == BinShape::Circumferential) b *= std::numbers::pi / 180;  // degrees in the file
      }
      if (t.has("region")) p.region = region(*t.table("region"), s.named_regions);
      p.min_particles = static_cast<int>(t.integer("min_particles", 5));
      if (p.min_particles < 1) t.fail("min_particles", "must be 1 or more");
      break;
    }
    case Measure::Distribution:
      p.species = species_list(t, m, 0, "the species whose positions are binned");
      radial_bins(t, p, "bin");
      p.cell = positive(t, "cell", 0.005);
      break;
    case Measure::Contacts:
      plane(t, {1, 0, 0}, {0, 0, 1}, p.plane_u, p.plane_v);
      p.rose_bins = static_cast<int>(t.integer("rose_bins", 36));
      if (p.rose_bins < 4 || p.rose_bins > 3600) t.fail("rose_bins", "must be between 4 and 3600");
      p.with_walls = t.boolean("with_walls", false);
      break;
    case Measure::ForceChains:
      p.force_factor = t.number("force_factor", 1.0);
      t.non_negative("force_factor", p.force_factor);
      p.with_walls = t.boolean("with_walls", false);
      break;
    case Measure::Trajectories: {
      t.require("ids");
      for (double v : t.numbers("ids")) {
        if (v != std::floor(v) || v < 0) t.fail("ids", fmt::format("{} is not a particle id (a whole number >= 0)", v));
        p.ids.push_back(static_cast<std::int64_t>(v));
      }
      if (p.ids.empty()) t.fail("ids", "give one or more particle ids");
      break;
    }
    case Measure::Annuli:
      p.species = species_list(t, m, 0, "the species whose volume is counted");
      radial_bins(t, p, "thickness");
      break;
    case Measure::RadialArea: {
      p.species = species_list(t, m, 1, "the species that forms the core (the heavy or small one)");
      axis_keys(t, p);
      const Vec3 e1 = any_perpendicular(p.axis);
      plane(t, e1, cross(p.axis, e1), p.plane_u, p.plane_v);
      p.cell = positive(t, "cell", 0.005);
      p.reference_time = t.number("reference_time", -1);
      break;
    }
    case Measure::FlowingLayer:
      p.species = species_list(t, m, 2, "the two species whose speeds are compared (first minus second)");
      axis_keys(t, p);
      p.angular_velocity = t.number("angular_velocity", 0);
      p.speed_threshold = positive(t, "speed_threshold", 0);
      break;
    case Measure::RegionCount:
      t.require("region");
      p.region = region(*t.table("region"), s.named_regions);
      if (t.has("species")) p.species = species_list(t, m, 0, "the species to count (default: every species)");
      break;
    case Measure::Discharge: {
      p.species = species_list(t, m, 1, "the fines (their share of the stream is reported)");
      t.require("outlet");
      const TomlReader o = *t.table("outlet");
      p.outlet_point = o.vec3("point");
      p.outlet_normal = direction(o, "normal", {0, 0, -1});
      o.finish();
      break;
    }
    case Measure::CoarseGrain:
      if (t.has("species")) {
        p.species = species_list(t, m, 0, "the species whose share of the solid volume is written");
      } else {
        for (int k = 0; k < m.count(); ++k)
          if (m.species(k).density > 0) p.species.push_back(k);  // particle species (walls have none)
      }
      p.coarse_grain = parse_coarse_grain(t, m.count());
      break;
  }
  t.finish({"stages"});
  return p;
}

}  // namespace demix::parse
