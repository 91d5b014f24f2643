// Stages, insertions and size distributions of a scenario file
// (docs/scenario.md, sections [[stage]], [[stage.insert]], [[stage.pour]]).
#include <cmath>

#include "fmt/format.h"
#include "scenario/parse_parts.hpp"

namespace demix::parse {

Region region(const TomlReader& t, const std::map<std::string, Region>& named) {
  Region r;
  const int kinds = int(t.has("box")) + int(t.has("cylinder")) + int(t.has("device"));
  if (kinds != 1)
    t.fail_here("a region is one of { box = {...} }, { cylinder = {...} } or { device = \"NAME.fill\" }");
  const bool box = t.has("box");
  if (t.has("device")) {
    const std::string name = t.string("device");
    const auto it = named.find(name);
    if (it == named.end()) {
      std::vector<std::string> names;
      for (const auto& [k, v] : named) names.push_back(k);
      t.fail("device", fmt::format("no device region \"{}\"; defined: {}", name,
                                   names.empty() ? std::string("(none)") : fmt::format("{}", fmt::join(names, ", "))));
    }
    t.finish();
    return it->second;
  }
  if (box) {
    auto b = *t.table("box");
    r.kind = Region::Kind::Box;
    r.lo = b.vec3("min");
    r.hi = b.vec3("max");
    for (int d = 0; d < 3; ++d)
      if (!(r.hi[d] > r.lo[d])) b.fail("max", "must be larger than 'min' in every coordinate");
    b.finish();
  } else {
    auto c = *t.table("cylinder");
    r.kind = Region::Kind::Cylinder;
    r.base = c.vec3("base");
    const Vec3 a = c.vec3("axis", {0, 0, 1});
    if (norm(a) == 0) c.fail("axis", "must be a non-zero vector");
    r.axis = normalized(a);
    r.radius = c.number("radius");
    c.positive("radius", r.radius);
    r.height = c.number("height");
    c.positive("height", r.height);
    c.finish();
  }
  t.finish();
  return r;
}

static FractionBasis basis(const TomlReader& t, const std::string& key) {
  return t.choice(key, {"mass", "number"}, "mass") == "mass" ? FractionBasis::Mass : FractionBasis::Number;
}

SizeDistribution size(const TomlReader& t) {
  SizeDistribution s;
  const int kinds = int(t.has("diameters")) + int(t.has("sieve")) + int(t.has("lognormal"));
  if (kinds != 1) t.fail_here("a size table has exactly one of 'diameters', 'sieve' or 'lognormal'");
  s.basis = basis(t, "basis");
  if (t.has("diameters")) {
    s.kind = SizeDistribution::Kind::Discrete;
    s.diameters = t.numbers("diameters");
    s.fractions = t.numbers("fractions");
    if (s.diameters.empty()) t.fail("diameters", "needs at least one diameter");
    if (s.fractions.size() != s.diameters.size())
      t.fail("fractions", fmt::format("has {} entries but 'diameters' has {}", s.fractions.size(), s.diameters.size()));
    for (double d : s.diameters) t.positive("diameters", d);
    for (double f : s.fractions) t.non_negative("fractions", f);
  } else if (t.has("sieve")) {
    // sieve = [[lower, upper, fraction], ...] in m, m, -
    s.kind = SizeDistribution::Kind::Sieve;
    const toml::array* rows = t.node("sieve")->as_array();
    if (!rows || rows->empty()) t.fail("sieve", "expected rows [lower_m, upper_m, fraction]");
    for (const auto& row : *rows) {
      const toml::array* a = row.as_array();
      if (!a || a->size() != 3 || !(*a)[0].is_number() || !(*a)[1].is_number() || !(*a)[2].is_number())
        t.fail("sieve", fmt::format("row {} is not [lower_m, upper_m, fraction]", describe(row)));
      const double lo = number_of((*a)[0]), hi = number_of((*a)[1]), f = number_of((*a)[2]);
      if (!std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(f))
        t.fail("sieve", fmt::format("row {} must hold finite numbers", describe(row)));
      if (!(lo > 0) || !(hi >= lo)) t.fail("sieve", fmt::format("row {}: need 0 < lower <= upper", describe(row)));
      if (!(f >= 0)) t.fail("sieve", fmt::format("row {}: fraction must be zero or positive", describe(row)));
      s.lower.push_back(lo);
      s.upper.push_back(hi);
      s.fractions.push_back(f);
    }
  } else {
    auto l = *t.table("lognormal");
    s.kind = SizeDistribution::Kind::LogNormal;
    s.d50 = l.number("d50");
    l.positive("d50", s.d50);
    s.sigma_g = l.number("sigma_g");
    if (!(s.sigma_g >= 1)) l.fail("sigma_g", fmt::format("the geometric standard deviation must be >= 1, found {}", s.sigma_g));
    s.d_min = l.number("min", 0);
    s.d_max = l.number("max", 0);
    l.non_negative("min", s.d_min);
    l.non_negative("max", s.d_max);
    if (s.d_max > 0 && s.d_max <= s.d_min) l.fail("max", "must be larger than 'min'");
    l.finish();
  }
  double total = 0;
  for (double f : s.fractions) total += f;
  if (s.kind != SizeDistribution::Kind::LogNormal && !(total > 0))
    t.fail(s.kind == SizeDistribution::Kind::Sieve ? "sieve" : "fractions", "the fractions must not all be zero");
  t.finish();
  return s;
}

static MixtureComponent component(const TomlReader& t, const MaterialTable& m) {
  MixtureComponent c;
  c.species = species_ref(t, "species", m);
  if (m.species(c.species).density <= 0) t.fail("species", "particles need a species with a positive density");
  c.fraction = t.number("fraction", 1.0);
  t.non_negative("fraction", c.fraction);
  const bool has_d = t.has("diameter"), has_size = t.has("size");
  if (has_d == has_size) t.fail_here("give exactly one of 'diameter' (m) or a 'size' table");
  if (has_d) {
    const double d = t.number("diameter");
    t.positive("diameter", d);
    c.size = SizeDistribution::single(d);
  } else {
    c.size = size(*t.table("size"));
  }
  t.finish();
  return c;
}

static void mixture(const TomlReader& t, const Scenario& s, InsertSpec& spec) {
  const MaterialTable& m = s.materials;
  spec.region = region(*(t.require("region"), t.table("region")), s.named_regions);
  spec.basis = basis(t, "fractions");
  for (const auto& c : t.tables("component")) spec.components.push_back(component(c, m));
  if (spec.components.empty()) t.fail_here("needs at least one [[...component]] with a species and a size");
  double total = 0;
  for (const auto& c : spec.components) total += c.fraction;
  if (!(total > 0)) t.fail("component", "component fractions must not all be zero");
  spec.velocity = t.vec3("velocity", {});
}

InsertSpec insert(const TomlReader& t, const Scenario& s, const std::string& default_name) {
  InsertSpec spec;
  spec.name = t.string("name", default_name);
  mixture(t, s, spec);
  const int targets = int(t.has("count")) + int(t.has("mass")) + int(t.has("volume_fraction"));
  if (targets != 1) t.fail_here("give exactly one of 'count', 'mass' (kg) or 'volume_fraction'");
  if (t.has("count")) {
    spec.target = InsertSpec::Target::Count;
    spec.amount = static_cast<double>(t.integer("count", 0));
    t.positive("count", spec.amount);
  } else if (t.has("mass")) {
    spec.target = InsertSpec::Target::Mass;
    spec.amount = t.number("mass");
    t.positive("mass", spec.amount);
  } else {
    spec.target = InsertSpec::Target::VolumeFraction;
    spec.amount = t.number("volume_fraction");
    t.in_range("volume_fraction", spec.amount, 0, true, 0.6, false);
  }
  spec.attempts_per_particle = static_cast<int>(t.integer("attempts", 5000));
  t.positive("attempts", spec.attempts_per_particle);
  t.finish();
  return spec;
}

static StageEnd stage_end(const TomlReader& t) {
  StageEnd e;
  const int kinds = int(t.has("time")) + int(t.has("steps")) + int(t.has("kinetic_energy_below"));
  if (kinds != 1) t.fail_here("an end condition has exactly one of 'time' (s), 'steps' or 'kinetic_energy_below' (J)");
  if (t.has("time")) {
    e.kind = StageEnd::Kind::Time;
    e.time = t.number("time");
    t.positive("time", e.time);
  } else if (t.has("steps")) {
    e.kind = StageEnd::Kind::Steps;
    e.steps = t.integer("steps", 0);
    t.positive("steps", static_cast<double>(e.steps));
  } else {
    e.kind = StageEnd::Kind::KineticEnergyBelow;
    e.energy = t.number("kinetic_energy_below");
    t.positive("kinetic_energy_below", e.energy);
    e.min_time = t.number("min_time", 0);
    t.non_negative("min_time", e.min_time);
    e.max_time = t.number("max_time");
    t.positive("max_time", e.max_time);
    if (e.max_time <= e.min_time) t.fail("max_time", "must be larger than 'min_time'");
  }
  t.finish();
  return e;
}

StageConfig stage(const TomlReader& t, Scenario& s) {
  StageConfig st;
  st.name = t.string("name");
  if (st.name.empty()) t.fail("name", "must not be empty");
  st.end = stage_end(*(t.require("end"), t.table("end")));
  if (t.has("frame_interval")) {
    st.frame_interval = t.number("frame_interval");
    t.non_negative("frame_interval", *st.frame_interval);
  }
  int k = 0;
  for (const auto& a : t.tables("action")) {
    StageAction act;
    const int kinds = int(a.has("remove_wall")) + int(a.has("add_wall")) + int(a.has("motion"));
    if (kinds != 1)
      a.fail_here("an action has exactly one of 'remove_wall' = \"name\", 'add_wall' = \"name\" or "
                  "'motion' = { wall = ..., type = ... }");
    auto find_wall = [&](const TomlReader& r, const std::string& key) {
      const std::string name = r.string(key);
      for (const auto& w : s.walls)
        if (w.name == name) return name;
      r.fail(key, fmt::format("no wall named \"{}\"", name));
      return name;
    };
    if (a.has("remove_wall")) {
      act.kind = StageAction::Kind::RemoveWall;
      act.wall = find_wall(a, "remove_wall");
    } else if (a.has("add_wall")) {
      act.kind = StageAction::Kind::AddWall;
      act.wall = find_wall(a, "add_wall");
    } else {
      act.kind = StageAction::Kind::SetMotion;
      auto mt = *a.table("motion");
      act.wall = find_wall(mt, "wall");
      Vec3 pivot;
      for (const auto& w : s.walls)
        if (w.name == act.wall) pivot = w.motion.pivot;
      // 'wall' was read from the same reader, so motion()'s finish() accepts it.
      act.motion = motion(mt, pivot, s.motion_tables);
    }
    a.finish();
    st.actions.push_back(act);
    ++k;
  }
  k = 0;
  for (const auto& i : t.tables("insert")) {
    StageAction act;
    act.kind = StageAction::Kind::Insert;
    act.insert = insert(i, s, fmt::format("{}.insert[{}]", st.name, k++));
    st.actions.push_back(act);
  }
  k = 0;
  for (const auto& p : t.tables("pour")) {
    PourSpec pour;
    pour.insert.name = p.string("name", fmt::format("{}.pour[{}]", st.name, k++));
    mixture(p, s, pour.insert);
    pour.mass_rate = p.number("mass_rate");
    p.positive("mass_rate", pour.mass_rate);
    pour.total_mass = p.number("mass", 0);
    p.non_negative("mass", pour.total_mass);
    pour.interval = p.number("interval", 0.01);
    p.positive("interval", pour.interval);
    pour.insert.attempts_per_particle = static_cast<int>(p.integer("attempts", 200));
    p.positive("attempts", pour.insert.attempts_per_particle);
    p.finish();
    st.pours.push_back(pour);
  }
  t.finish();
  return st;
}

}  // namespace demix::parse
