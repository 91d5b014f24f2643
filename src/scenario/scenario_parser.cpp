// Top level of a scenario file: [simulation], [[species]], [contact],
// [[contact.pair]], [[wall]], [initial], [output], [[stage]].
// Every key is documented in docs/scenario.md.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "fmt/format.h"
#include "io/binary_io.hpp"
#include "scenario/parse_parts.hpp"

namespace demix {
namespace {

const std::vector<std::string> kLaws = {"hertz_mindlin", "linear"};
const std::vector<std::string> kRolling = {"none", "constant_torque", "epsd"};

// Read the contact keys of a table on top of `base` (pairs inherit the defaults).
PairInput pair_input(const TomlReader& t, PairInput base) {
  PairInput p = base;
  if (t.has("law")) p.law = t.choice("law", kLaws, "") == "linear" ? NormalLaw::Linear : NormalLaw::HertzMindlin;
  p.restitution = t.number("restitution", p.restitution);
  t.in_range("restitution", p.restitution, 0, true, 1, false);
  p.friction = t.number("friction", p.friction);
  t.non_negative("friction", p.friction);
  if (t.has("rolling")) {
    const std::string r = t.choice("rolling", kRolling, "");
    p.rolling = r == "none" ? RollingLaw::None : (r == "constant_torque" ? RollingLaw::ConstantTorque : RollingLaw::Epsd);
  }
  p.rolling_friction = t.number("rolling_friction", p.rolling_friction);
  t.non_negative("rolling_friction", p.rolling_friction);
  p.rolling_damping = t.number("rolling_damping", p.rolling_damping);
  t.non_negative("rolling_damping", p.rolling_damping);
  p.stiffness = t.number("stiffness", p.stiffness);
  t.non_negative("stiffness", p.stiffness);
  p.collision_time = t.number("collision_time", p.collision_time);
  t.non_negative("collision_time", p.collision_time);
  p.tangential_stiffness_ratio = t.number("tangential_stiffness_ratio", p.tangential_stiffness_ratio);
  t.non_negative("tangential_stiffness_ratio", p.tangential_stiffness_ratio);
  // A pair that sets one way of giving the linear stiffness replaces the other it inherited.
  if (t.has("stiffness") && !t.has("collision_time")) p.collision_time = 0;
  if (t.has("collision_time") && !t.has("stiffness")) p.stiffness = 0;
  if (p.law == NormalLaw::HertzMindlin) {
    for (const char* k : {"stiffness", "collision_time", "tangential_stiffness_ratio"})
      if (t.has(k)) t.fail(k, "applies to law = \"linear\" only; Hertz-Mindlin stiffness follows from the species' moduli");
    t.withhold({"stiffness", "collision_time", "tangential_stiffness_ratio"});  // not offered to a misspelt key
  }
  if (p.law == NormalLaw::Linear && (p.stiffness > 0) == (p.collision_time > 0))
    t.fail_here("the linear law needs exactly one of 'stiffness' (N/m) or 'collision_time' (s)");
  if (p.rolling_friction > 0 && p.rolling == RollingLaw::None && t.has("rolling_friction"))
    t.fail("rolling_friction", "is set but 'rolling' is \"none\"; choose rolling = \"constant_torque\" or \"epsd\"");
  return p;
}

Species species(const TomlReader& t, SpeciesShape& shape) {
  Species s;
  s.name = t.string("name");
  if (s.name.empty()) t.fail("name", "must not be empty");
  s.density = t.number("density", 0);
  t.non_negative("density", s.density);
  s.youngs_modulus = t.number("youngs_modulus");
  t.positive("youngs_modulus", s.youngs_modulus);
  s.poisson_ratio = t.number("poisson_ratio");
  t.in_range("poisson_ratio", s.poisson_ratio, -1, true, 0.5, false);
  if (auto sh = t.table("shape")) shape = parse::species_shape(*sh);
  if (shape.is_body() && !(s.density > 0))
    t.fail("density", "a species with a shape is a particle species: give its density (kg/m3)");
  t.finish();
  return s;
}

void contacts(const TomlReader& root, Scenario& sc) {
  PairInput defaults;
  std::vector<TomlReader> pairs;
  if (auto c = root.table("contact")) {
    defaults = pair_input(*c, defaults);
    pairs = c->tables("pair");
    c->finish();
  }
  MaterialTable& m = sc.materials;
  m.set_default(defaults);
  std::set<std::pair<int, int>> seen;
  for (const auto& p : pairs) {
    const std::vector<std::string> names = p.strings("species");
    if (names.size() != 2) p.fail("species", "expected two species names, e.g. [\"pellet\", \"sinter\"]");
    int ids[2];
    for (int k = 0; k < 2; ++k) {
      ids[k] = m.find(names[k]);
      if (ids[k] < 0) p.fail("species", fmt::format("no species named \"{}\"", names[k]));
    }
    const auto key = std::minmax(ids[0], ids[1]);
    if (!seen.insert(key).second)
      p.fail("species", fmt::format("the pair {} - {} is given twice", names[0], names[1]));
    m.set_pair(ids[0], ids[1], pair_input(p, defaults));
    p.finish();
  }
  m.finalize();
}

void simulation(const TomlReader& root, Scenario& sc) {
  auto t = root.table("simulation");
  if (!t) root.fail("simulation", "the [simulation] table with at least 'time_step' is required");
  sc.name = t->string("name", "");
  sc.time_step = t->number("time_step");
  t->positive("time_step", sc.time_step);
  sc.gravity = t->vec3("gravity", {0, 0, -9.81});
  const std::int64_t seed = t->integer("seed", 1);
  if (seed < 0) t->fail("seed", "must be zero or positive");
  sc.seed = static_cast<std::uint64_t>(seed);
  sc.skin = t->number("skin", 0);
  t->non_negative("skin", sc.skin);
  if (auto d = t->table("domain")) {
    Box b{d->vec3("min"), d->vec3("max")};
    for (int k = 0; k < 3; ++k)
      if (!(b.hi[k] > b.lo[k])) d->fail("max", "must be larger than 'min' in every coordinate");
    d->finish();
    sc.domain = b;
  }
  t->finish();
}

void initial(const TomlReader& root, Scenario& sc) {
  auto t = root.table("initial");
  if (!t) return;
  InitialState in;
  const std::string csv = t->string("csv");
  namespace fs = std::filesystem;
  const fs::path base = fs::path(sc.file).parent_path();
  in.csv_path = fs::path(csv).is_absolute() ? csv : (base / csv).lexically_normal().string();
  std::error_code ec;
  const bool there = fs::exists(in.csv_path, ec);
  // Say what was written and where that led: a relative path is taken from the scenario's folder.
  std::error_code absolute_ec;
  const std::string full = fs::absolute(in.csv_path, absolute_ec).lexically_normal().string();
  const std::string where = csv == full ? std::string() : fmt::format(" (from the scenario's folder: {})", full);
  if (ec) t->fail("csv", fmt::format("cannot check \"{}\"{}: {}", csv, where, ec.message()));
  if (!there) t->fail("csv", fmt::format("file \"{}\"{} does not exist", csv, where));
  if (!t->has("species") || !t->node("species")->is_table())
    t->fail("species", "map CSV types to species, e.g. species = { 1 = \"small\", 2 = \"large\" }");
  t->finish();
  sc.initial = in;
}

void initial_species(const TomlReader& root, Scenario& sc) {
  auto t = root.table("initial");
  if (!t) return;
  auto map = *t->table("species");
  const toml::node* self = t->node("species");
  for (auto&& [k, v] : *self->as_table()) {
    const std::string key(k.str());
    std::int64_t type = 0;
    try {
      std::size_t used = 0;
      type = std::stoll(key, &used);
      if (used != key.size()) throw std::invalid_argument(key);
    } catch (const std::exception&) {
      map.fail(key, "CSV type keys must be integers, e.g. 1 = \"small\"");
    }
    sc.initial->species_of_type[type] = parse::species_ref(map, key, sc.materials);
  }
}

void output(const TomlReader& root, Scenario& sc) {
  auto t = root.table("output");
  if (!t) return;
  sc.output.frame_interval = t->number("frame_interval", 0);
  t->non_negative("frame_interval", sc.output.frame_interval);
  sc.output.timeseries_interval = t->number("timeseries_interval", 0);
  t->non_negative("timeseries_interval", sc.output.timeseries_interval);
  sc.output.vtk = t->boolean("vtk", true);
  sc.output.contacts = t->boolean("contacts", false);
  t->finish();
}

void checkpoint_and_guards(const TomlReader& root, Scenario& sc) {
  if (auto t = root.table("checkpoint")) {
    sc.checkpoint.interval = t->number("interval", 0);
    t->non_negative("interval", sc.checkpoint.interval);
    sc.checkpoint.wall_interval = t->number("wall_interval", 600);
    t->non_negative("wall_interval", sc.checkpoint.wall_interval);
    t->finish();
  }
  if (auto t = root.table("guards")) {
    sc.guards.max_overlap = t->number("max_overlap", 0.3);
    t->in_range("max_overlap", sc.guards.max_overlap, 0, true, 2, false);
    sc.guards.stop_on_lost = t->choice("on_lost", {"remove", "stop"}, "remove") == "stop";
    sc.guards.energy_check = t->boolean("energy_check", true);
    t->finish();
  }
}

Scenario parse_root(const toml::table& tbl, const std::string& file) {
  Scenario sc;
  sc.file = file;
  TomlReader root(tbl, "", file);
  simulation(root, sc);
  for (const auto& s : root.tables("species")) {
    SpeciesShape shape;
    Species sp = species(s, shape);
    if (sc.materials.find(sp.name) >= 0) s.fail("name", fmt::format("species \"{}\" is defined twice", sp.name));
    sc.materials.add_species(sp);
    sc.shapes.push_back(std::move(shape));
  }
  if (sc.materials.count() == 0) root.fail("species", "define at least one [[species]]");
  contacts(root, sc);
  std::set<std::string> wall_names;
  for (const auto& w : root.tables("wall")) {
    Wall wall = parse::wall(w, sc.materials, sc.warnings, sc.motion_tables);
    if (!wall_names.insert(wall.name).second) w.fail("name", fmt::format("wall \"{}\" is defined twice", wall.name));
    sc.walls.push_back(std::move(wall));
  }
  for (const auto& d : root.tables("device"))
    for (Wall& wall : parse::device(d, sc.materials, sc.named_regions)) {
      if (!wall_names.insert(wall.name).second)
        d.fail("name", fmt::format("wall \"{}\" is defined twice; give the device another name", wall.name));
      sc.walls.push_back(std::move(wall));
    }
  initial(root, sc);
  initial_species(root, sc);
  output(root, sc);
  checkpoint_and_guards(root, sc);
  std::set<std::string> stage_names;
  for (const auto& s : root.tables("stage")) {
    StageConfig st = parse::stage(s, sc);
    if (!stage_names.insert(st.name).second) s.fail("name", fmt::format("stage \"{}\" is given twice", st.name));
    sc.stages.push_back(std::move(st));
  }
  if (sc.stages.empty()) root.fail("stage", "define at least one [[stage]] with a name and an end condition");
  std::set<std::string> probe_names;
  for (const auto& p : root.tables("probe")) {
    ProbeSpec spec = parse::probe(p, sc);
    if (!probe_names.insert(spec.name).second) p.fail("name", fmt::format("probe \"{}\" is given twice", spec.name));
    sc.probes.push_back(std::move(spec));
  }
  root.finish();
  return sc;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& file_name) {
  toml::table tbl;
  try {
    tbl = toml::parse(text, file_name);
  } catch (const toml::parse_error& e) {
    SourcePlace p{file_name, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column), ""};
    throw InputError(p, fmt::format("TOML syntax error: {}", e.description()));
  }
  Scenario sc = parse_root(tbl, file_name);
  sc.source_hash = fnv1a(text.data(), text.size());
  return sc;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(SourcePlace{path, 0, 0, ""}, "cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path);
}

double smallest_radius(const Scenario& s) {
  double r = 0;
  auto take = [&](double d) {
    if (d > 0 && (r == 0 || d / 2 < r)) r = d / 2;
  };
  for (const auto& st : s.stages) {
    for (const auto& a : st.actions)
      if (a.kind == StageAction::Kind::Insert)
        for (const auto& c : a.insert.components) take(c.size.smallest());
    for (const auto& p : st.pours)
      for (const auto& c : p.insert.components) take(c.size.smallest());
  }
  return r;
}

}  // namespace demix
