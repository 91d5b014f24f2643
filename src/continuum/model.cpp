#include "continuum/model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"
#include "scenario/toml_reader.hpp"

namespace demix::continuum {
namespace fs = std::filesystem;

namespace {

// Concentrations: one per species, each in [0, 1], summing to one.
std::vector<double> concentrations(const TomlReader& t, const std::string& key, std::size_t n) {
  const std::vector<double> c = t.numbers(key);
  if (c.size() != n) t.fail(key, fmt::format("give one fraction per species ({}), found {}", n, c.size()));
  double s = 0;
  for (double v : c) {
    if (!(v >= 0 && v <= 1)) t.fail(key, fmt::format("fractions lie in [0, 1], found {}", v));
    s += v;
  }
  if (std::fabs(s - 1) > 1e-9) t.fail(key, fmt::format("the fractions sum to {}, not 1", s));
  return c;
}

std::pair<double, double> pair_of(const TomlReader& t, const std::string& key, const char* what) {
  const std::vector<double> v = t.numbers(key);
  if (v.size() != 2) t.fail(key, fmt::format("give two numbers: {}", what));
  return {v[0], v[1]};
}

std::string beside(const std::string& model_file, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(model_file).parent_path() / path).string();
}

void parse_grid(const TomlReader& t, ModelConfig& m) {
  const std::string geo = t.choice("geometry", {"cartesian", "axisymmetric"}, "cartesian");
  Grid& g = m.grid;
  g.geometry = geo == "axisymmetric" ? Geometry::Axisymmetric : Geometry::Cartesian;
  t.require("cells");
  const auto [nx, nz] = pair_of(t, "cells", "[nx, nz], cells along x (or r) and z");
  if (nx < 1 || nz < 1 || nx != std::floor(nx) || nz != std::floor(nz) || nx * nz > 4e6)
    t.fail("cells", "give whole numbers >= 1, at most 4 million cells in all");
  g.nx = static_cast<int>(nx);
  g.nz = static_cast<int>(nz);
  const auto [x0, z0] = t.has("lower") ? pair_of(t, "lower", "[x0, z0], the grid's lower corner (m)") : std::pair{0.0, 0.0};
  t.require("size");
  const auto [lx, lz] = pair_of(t, "size", "[Lx, Lz], the grid's extent (m)");
  if (!(lx > 0) || !(lz > 0)) t.fail("size", "the extents must be positive");
  if (g.geometry == Geometry::Axisymmetric && x0 < 0) t.fail("lower", "rings start at a radius >= 0");
  g.x0 = x0;
  g.z0 = z0;
  g.dx = lx / g.nx;
  g.dz = lz / g.nz;
  g.depth = t.number("depth", 1.0);
  t.positive("depth", g.depth);
  m.grid_given = true;
  t.finish();
}

void parse_flow(const TomlReader& t, ModelConfig& m) {
  FlowConfig& f = m.flow;
  m.place_of_flow = t.place("type");
  const std::string type = t.choice("type", {"none", "uniform", "chute", "nedderman_tuzun", "field"}, "none");
  f.type = type == "uniform"           ? FlowType::Uniform
           : type == "chute"           ? FlowType::Chute
           : type == "nedderman_tuzun" ? FlowType::NeddermanTuzun
           : type == "field"           ? FlowType::Field
                                       : FlowType::None;
  if (f.type == FlowType::Uniform) {
    t.require("velocity");
    std::tie(f.ux, f.uz) = pair_of(t, "velocity", "[ux, uz] (m/s)");
  }
  if (f.type == FlowType::None || f.type == FlowType::Uniform) {
    f.shear_rate = t.number("shear_rate", 0);
    t.non_negative("shear_rate", f.shear_rate);
  }
  if (f.type == FlowType::Chute) {
    const std::string p = t.choice("profile", {"uniform", "linear", "bagnold"}, "uniform");
    f.profile = p == "linear" ? ChuteProfile::Linear : p == "bagnold" ? ChuteProfile::Bagnold : ChuteProfile::Uniform;
    f.surface_velocity = t.number("surface_velocity");
    t.non_negative("surface_velocity", f.surface_velocity);
    f.base_velocity = t.number("base_velocity", f.profile == ChuteProfile::Linear ? 0.0 : f.surface_velocity);
    t.non_negative("base_velocity", f.base_velocity);
  }
  if (f.type == FlowType::NeddermanTuzun) {
    f.B = t.number("B");
    t.positive("B", f.B);
    f.rate = t.number("rate");
    t.positive("rate", f.rate);
    SiloShape& s = f.silo;
    s.r_outlet = t.number("outlet_radius");
    t.positive("outlet_radius", s.r_outlet);
    s.radius = t.number("radius");
    if (!(s.radius > s.r_outlet)) t.fail("radius", fmt::format("the silo's radius must exceed the outlet's ({} m)", s.r_outlet));
    s.hopper_half_angle_deg = t.number("hopper_half_angle_deg", 0);
    t.in_range("hopper_half_angle_deg", s.hopper_half_angle_deg, 0, false, 90, true);
    s.z_outlet = t.number("outlet_z", m.grid.z0);
    s.top = t.number("top", m.grid.z0 + m.grid.nz * m.grid.dz);
    if (!(s.top > s.z_outlet)) t.fail("top", "must lie above outlet_z");
    if (m.grid.geometry != Geometry::Axisymmetric || m.grid.x0 != 0)
      t.fail("type", "nedderman_tuzun needs an axisymmetric [grid] whose lower corner is on the axis (lower = [0, z0])");
    if (s.r_outlet < 2 * m.grid.dx)
      t.fail("outlet_radius", fmt::format("the grid is too coarse for the outlet: {} m is less than two cells ({} m each); "
                                          "use more cells along r",
                                          s.r_outlet, m.grid.dx));
    const double k = (s.z_outlet - m.grid.z0) / m.grid.dz;
    if (std::fabs(k - std::round(k)) > 1e-6 || k < 0 || k >= m.grid.nz)
      t.fail("outlet_z", "must lie on a horizontal face of the grid, inside it (z0 + k dz)");
  }
  if (f.type == FlowType::Field) {
    f.field_file = beside(m.file, t.string("file"));
    f.window = static_cast<int>(t.integer("window", -1));
    f.min_solid_fraction = t.number("min_solid_fraction", 0.1);
    t.in_range("min_solid_fraction", f.min_solid_fraction, 0, false, 1, false);
  }
  if (t.has("discharge_times") || t.has("discharge_rates")) {
    if (f.type != FlowType::NeddermanTuzun) t.fail("discharge_rates", "applies to the nedderman_tuzun flow only");
    if (t.has("rate_times") || t.has("rate_scale"))
      t.fail("discharge_rates", "give either discharge_times and discharge_rates or rate_times and rate_scale, not both");
    t.require("discharge_times");
    t.require("discharge_rates");
    f.discharge_time = t.numbers("discharge_times");
    f.discharge_rate = t.numbers("discharge_rates");
    if (f.discharge_time.size() != f.discharge_rate.size() || f.discharge_time.empty())
      t.fail("discharge_rates", "give as many rates (kg/s) as discharge_times, at least one");
    for (std::size_t k = 1; k < f.discharge_time.size(); ++k)
      if (!(f.discharge_time[k] > f.discharge_time[k - 1])) t.fail("discharge_times", "must increase");
    for (double v : f.discharge_rate)
      if (!(v >= 0)) t.fail("discharge_rates", fmt::format("rates are >= 0 kg/s, found {}", v));
    if (m.densities.empty()) t.fail("discharge_rates", "needs the particle densities: [model] densities = [...]");
  }
  if (t.has("rate_times") || t.has("rate_scale")) {
    t.require("rate_times");
    t.require("rate_scale");
    f.scale_time = t.numbers("rate_times");
    f.scale_value = t.numbers("rate_scale");
    if (f.scale_time.size() != f.scale_value.size() || f.scale_time.empty())
      t.fail("rate_scale", "give as many scale factors as rate_times, at least one");
    for (std::size_t k = 1; k < f.scale_time.size(); ++k)
      if (!(f.scale_time[k] > f.scale_time[k - 1])) t.fail("rate_times", "must increase");
    for (double v : f.scale_value)
      if (!(v >= 0)) t.fail("rate_scale", fmt::format("scale factors are >= 0, found {}", v));
  }
  t.finish();
}

void parse_segregation(const TomlReader& t, ModelConfig& m) {
  Transport& tr = m.transport;
  m.flow.across_flow = t.choice("direction", {"up", "across_flow"}, "up") == "across_flow";
  tr.diffusion = t.number("diffusion", 0);
  t.non_negative("diffusion", tr.diffusion);
  tr.diffusion_shear = t.number("diffusion_shear", 0);
  t.non_negative("diffusion_shear", tr.diffusion_shear);
  if (tr.diffusion_shear > 0 && tr.diameter.empty())
    t.fail("diffusion_shear", "needs the species' diameters: [model] diameters = [...] (m)");
  std::set<std::pair<int, int>> seen;
  for (const TomlReader& p : t.tables("pair")) {
    PairSegregation s;
    for (const char* key : {"rising", "sinking"}) {
      const std::string name = p.string(key);
      const int k = m.species_index(name);
      if (k < 0)
        p.fail(key, fmt::format("no species named \"{}\"; the model's species are: {}", name, fmt::join(m.species, ", ")));
      (std::string(key) == "rising" ? s.rising : s.sinking) = k;
    }
    if (s.rising == s.sinking) p.fail("sinking", "must differ from 'rising'");
    if (!seen.insert({std::min(s.rising, s.sinking), std::max(s.rising, s.sinking)}).second)
      p.fail("rising", "this pair of species is given twice");
    s.velocity = p.number("velocity", 0);
    p.non_negative("velocity", s.velocity);
    s.shear_coefficient = p.number("shear_coefficient", 0);
    p.non_negative("shear_coefficient", s.shear_coefficient);
    p.finish();
    tr.pairs.push_back(s);
  }
  t.finish({"pair"});
}

void parse_initial(const TomlReader& t, ModelConfig& m) {
  InitialConfig& i = m.initial;
  m.place_of_initial = t.place("");
  const int ways = t.has("fractions") + t.has("layer") + t.has("field");
  if (ways != 1) t.fail_here("give exactly one of 'fractions' (uniform), [[initial.layer]] tables or 'field'");
  if (t.has("fractions")) i.fractions = concentrations(t, "fractions", m.species.size());
  double below = -1e300;
  for (const TomlReader& l : t.tables("layer")) {
    Layer layer;
    layer.top = l.number("top");
    if (!(layer.top > below)) l.fail("top", "layers go from the bottom up: each 'top' above the last");
    below = layer.top;
    layer.fractions = concentrations(l, "fractions", m.species.size());
    if (l.has("solid_fraction")) {
      layer.solid_fraction = l.number("solid_fraction");
      l.in_range("solid_fraction", layer.solid_fraction, 0, false, 1, false);
    }
    l.finish();
    i.layers.push_back(layer);
  }
  if (t.has("field")) {
    i.field_file = beside(m.file, t.string("field"));
    i.window = static_cast<int>(t.integer("window", -1));
    m.place_of_initial = t.place("field");
  } else {
    i.solid_fraction = t.number("solid_fraction", 1.0);
    t.in_range("solid_fraction", i.solid_fraction, 0, true, 1, false);
  }
  t.finish({"layer"});
}

}  // namespace

int ModelConfig::species_index(const std::string& name) const {
  for (std::size_t k = 0; k < species.size(); ++k)
    if (species[k] == name) return static_cast<int>(k);
  return -1;
}

ModelConfig parse_model(const std::string& text, const std::string& file) {
  toml::table tbl;
  try {
    tbl = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(SourcePlace{file, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column), ""},
                     fmt::format("TOML syntax error: {}", e.description()));
  }
  const TomlReader root(tbl, "", file);
  ModelConfig m;
  m.file = file;
  root.require("model");
  const TomlReader model = *root.table("model");
  m.species = model.strings("species");
  if (m.species.size() < 2 || m.species.size() > 8) model.fail("species", "give 2 to 8 species names");
  for (std::size_t a = 0; a < m.species.size(); ++a)
    for (std::size_t b = a + 1; b < m.species.size(); ++b)
      if (m.species[a] == m.species[b]) model.fail("species", fmt::format("\"{}\" is given twice", m.species[a]));
  m.transport.species = static_cast<int>(m.species.size());
  if (model.has("diameters")) {
    m.transport.diameter = model.numbers("diameters");
    if (m.transport.diameter.size() != m.species.size()) model.fail("diameters", "give one diameter per species (m)");
    for (double d : m.transport.diameter)
      if (!(d > 0)) model.fail("diameters", fmt::format("diameters are positive, found {}", d));
  }
  if (model.has("densities")) {
    m.densities = model.numbers("densities");
    if (m.densities.size() != m.species.size()) model.fail("densities", "give one particle density per species (kg/m^3)");
    for (double d : m.densities)
      if (!(d > 0)) model.fail("densities", fmt::format("densities are positive, found {}", d));
  }
  if (model.has("up")) {
    const auto [x, z] = pair_of(model, "up", "[x, z], the direction in which the rising species rise");
    const double n = std::hypot(x, z);
    if (!(n > 0)) model.fail("up", "must be a non-zero direction");
    m.transport.up_x = x / n;
    m.transport.up_z = z / n;
  }
  model.finish();
  root.require("run");
  const TomlReader run = *root.table("run");
  m.end_time = run.number("end_time");
  run.positive("end_time", m.end_time);
  if (run.has("output_times")) {
    m.output_times = run.numbers("output_times");
    for (double t : m.output_times)
      if (!(t > 0 && t <= m.end_time)) run.fail("output_times", fmt::format("{} s is outside (0, end_time = {} s]", t, m.end_time));
  }
  const std::string scheme = run.choice("scheme", {"upwind", "muscl"}, "muscl");
  m.options.scheme = scheme == "upwind" ? Scheme::Upwind : Scheme::Muscl;
  m.options.cfl = run.number("cfl", 0);
  if (run.has("cfl")) run.in_range("cfl", m.options.cfl, 0, true, 1, false);
  m.discharge_interval = run.number("discharge_interval", m.end_time / 200);
  run.positive("discharge_interval", m.discharge_interval);
  run.finish();
  if (auto g = root.table("grid")) parse_grid(*g, m);
  if (auto f = root.table("flow")) {
    parse_flow(*f, m);
  }
  if (m.flow.type != FlowType::Field && !m.grid_given)
    root.fail("grid", "give a [grid] (geometry, cells, lower, size); only a flow of type \"field\" takes its grid from the field");
  if (m.flow.type == FlowType::Field && m.grid_given)
    root.fail("grid", "a flow of type \"field\" takes the field's grid; leave [grid] out");
  if (auto s = root.table("segregation")) parse_segregation(*s, m);
  root.require("initial");
  parse_initial(*root.table("initial"), m);
  if (auto in = root.table("inflow")) {
    const std::vector<double> c = concentrations(*in, "fractions", m.species.size());
    const double s = in->number("solid_fraction", 1.0);
    in->in_range("solid_fraction", s, 0, false, 1, false);
    for (double v : c) m.inflow.push_back(v * s);
    in->finish();
  }
  if (auto o = root.table("output")) {
    if (auto a = o->table("annuli")) {
      AnnuliConfig c;
      a->require("centre");
      std::tie(c.cx, c.cz) = pair_of(*a, "centre", "[x, z], the axis in the grid's coordinates (m)");
      c.thickness = a->number("thickness", 0.002);
      a->positive("thickness", c.thickness);
      c.r_max = a->number("r_max");
      a->positive("r_max", c.r_max);
      a->finish();
      m.annuli = c;
    }
    o->finish();
  }
  root.finish();
  return m;
}

ModelConfig load_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(SourcePlace{path, 0, 0, ""}, "cannot open the model file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_model(ss.str(), path);
}

namespace {

bool same_grid(const Grid& a, const Grid& b) {
  auto close = [](double x, double y) { return std::fabs(x - y) <= 1e-9 * std::max(1.0, std::fabs(x) + std::fabs(y)); };
  return a.geometry == b.geometry && a.nx == b.nx && a.nz == b.nz && close(a.dx, b.dx) && close(a.dz, b.dz) &&
         close(a.x0, b.x0) && close(a.z0, b.z0);
}

std::string describe(const Grid& g) {
  return fmt::format("{} x {} cells of {:g} x {:g} m from ({:g}, {:g})", g.nx, g.nz, g.dx, g.dz, g.x0, g.z0);
}

}  // namespace

std::vector<AnnulusRow> model_annuli(const Grid& g, const std::vector<std::vector<double>>& phi, const AnnuliConfig& a,
                                     double time) {
  const int ns = static_cast<int>(phi.size());
  const int bins = static_cast<int>(std::ceil(a.r_max / a.thickness - 1e-9));
  std::vector<std::vector<double>> vol(bins, std::vector<double>(ns, 0.0));
  constexpr int kSub = 8;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      double total = 0;
      for (int s = 0; s < ns; ++s) total += phi[s][c];
      if (!(total > 0)) continue;
      for (int q = 0; q < kSub * kSub; ++q) {
        const double x = g.x_face(i) + ((q % kSub) + 0.5) / kSub * g.dx, z = g.z_face(k) + ((q / kSub) + 0.5) / kSub * g.dz;
        const int b = static_cast<int>(std::hypot(x - a.cx, z - a.cz) / a.thickness);
        if (b >= bins) continue;
        for (int s = 0; s < ns; ++s) vol[b][s] += phi[s][c];
      }
    }
  std::vector<AnnulusRow> out;
  for (int b = 0; b < bins; ++b) {
    AnnulusRow r;
    r.time = time;
    r.r_inner = b * a.thickness;
    r.r_outer = (b + 1) * a.thickness;
    double total = 0;
    for (double v : vol[b]) total += v;
    for (double v : vol[b]) r.share.push_back(total > 0 ? v / total : std::nan(""));
    out.push_back(r);
  }
  return out;
}

ModelRun run_model(const ModelConfig& m, const std::vector<double>& extra_times) {
  const auto clock0 = std::chrono::steady_clock::now();
  const int ns = static_cast<int>(m.species.size());
  ModelRun run;
  Grid g = m.grid;
  std::optional<FieldData> flow_field, init_field;
  if (m.flow.type == FlowType::Field) {
    flow_field = read_field(m.flow.field_file, m.flow.window, m.place_of_flow.key);
    g = flow_field->grid;
    g.inside.assign(g.cells(), 0);
    for (int c = 0; c < g.cells(); ++c) g.inside[c] = flow_field->solid_fraction[c] >= m.flow.min_solid_fraction;
  }
  if (m.flow.type == FlowType::NeddermanTuzun) {
    g.inside.assign(g.cells(), 0);
    for (int k = 0; k < g.nz; ++k)
      for (int i = 0; i < g.nx; ++i) g.inside[g.cell(i, k)] = g.x_face(i) < m.flow.silo.wall_radius(g.zc(k));
  }
  if (!m.initial.field_file.empty()) {
    init_field = read_field(m.initial.field_file, m.initial.window, m.place_of_initial.key);
    if (!same_grid(init_field->grid, g))
      throw InputError(m.place_of_initial, fmt::format("the field's grid ({}) is not the model's ({}); coarse-grain on "
                                                       "the model's grid",
                                                       describe(init_field->grid), describe(g)));
    for (int s = 0; s < ns; ++s)
      if (std::find(init_field->species.begin(), init_field->species.end(), m.species[s]) == init_field->species.end())
        throw InputError(m.place_of_initial, fmt::format("the field has no fraction of species \"{}\" (it has: {})",
                                                         m.species[s], fmt::join(init_field->species, ", ")));
  }
  Flow flow;
  switch (m.flow.type) {
    case FlowType::None: flow.kind = FlowKind::None; break;
    case FlowType::Uniform: {
      if (g.geometry != Geometry::Cartesian)
        throw InputError(m.place_of_flow, "a uniform flow needs a Cartesian grid (it is not divergence-free on rings)");
      const double ux = m.flow.ux, uz = m.flow.uz, x0 = g.x0, z0 = g.z0;
      flow = stream_function_flow(g, [=](double x, double z) { return ux * (z - z0) - uz * (x - x0); }, FlowKind::Mixture);
      break;
    }
    case FlowType::Chute:
      if (g.geometry != Geometry::Cartesian) throw InputError(m.place_of_flow, "a chute flow needs a Cartesian grid");
      flow = chute_flow(g, m.flow.profile, m.flow.surface_velocity, m.flow.base_velocity);
      break;
    case FlowType::NeddermanTuzun:
      flow = nedderman_tuzun_flow(g, m.flow.silo, m.flow.B, m.flow.rate);
      break;
    case FlowType::Field:
      flow = projected_flow(g, flow_field->solid_fraction, flow_field->ux, flow_field->uz, flow_field->shear_rate,
                            &run.flow_residual);
      break;
  }
  if ((m.flow.type == FlowType::None || m.flow.type == FlowType::Uniform) && m.flow.shear_rate > 0)
    flow.shear_rate.assign(g.cells(), m.flow.shear_rate);
  if (m.flow.across_flow) set_rising_across_flow(g, flow, m.transport.up_x, m.transport.up_z);
  flow.scale_time = m.flow.scale_time;
  flow.scale_value = m.flow.scale_value;
  // Initial state.
  std::vector<std::vector<double>> phi(ns, std::vector<double>(g.cells(), 0.0));
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      if (!g.is_inside(c)) continue;
      if (init_field) {
        const double solid = std::min(1.0, init_field->solid_fraction[c]);
        double sum = 0;
        std::vector<double> conc(ns);
        for (int s = 0; s < ns; ++s) {
          const auto it = std::find(init_field->species.begin(), init_field->species.end(), m.species[s]);
          conc[s] = init_field->fraction[it - init_field->species.begin()][c];
          sum += conc[s];
        }
        for (int s = 0; s < ns; ++s) phi[s][c] = sum > 0 ? solid * conc[s] / sum : 0.0;
        continue;
      }
      double solid = flow_field ? flow_field->solid_fraction[c] : m.initial.solid_fraction;
      const std::vector<double>* conc = &m.initial.fractions;
      if (!m.initial.layers.empty()) {
        const Layer* at = &m.initial.layers.back();
        for (const Layer& l : m.initial.layers)
          if (g.zc(k) < l.top) {
            at = &l;
            break;
          }
        conc = &at->fractions;
        if (at->solid_fraction >= 0) solid = at->solid_fraction;
      }
      for (int s = 0; s < ns; ++s) phi[s][c] = std::min(1.0, solid) * (*conc)[s];
    }
  if (!m.flow.discharge_time.empty()) {
    // Held at the DEM's mass rate: kg/s over the charge's mean particle density.
    double vol = 0, mass = 0;
    for (int s = 0; s < ns; ++s)
      for (int c = 0; c < g.cells(); ++c) {
        vol += phi[s][c] * g.volume(c % g.nx);
        mass += phi[s][c] * g.volume(c % g.nx) * m.densities[s];
      }
    const double density = vol > 0 ? mass / vol : m.densities[0];
    flow.outflow_time = m.flow.discharge_time;
    for (double r : m.flow.discharge_rate) flow.outflow_rate.push_back(r / density);
  }
  Solver solver(g, flow, m.transport, m.options);
  solver.set_state(phi);
  if (!m.inflow.empty()) solver.set_inflow(m.inflow);
  run.grid = g;
  run.initial_volume = solver.volumes();
  // The instants to stop at.
  std::set<double> stops(m.output_times.begin(), m.output_times.end());
  std::set<double> record(stops);
  for (double t : extra_times)
    if (t > 0 && t <= m.end_time) record.insert(t), stops.insert(t);
  stops.insert(m.end_time);
  record.insert(m.end_time);
  for (double t = m.discharge_interval; t < m.end_time - 1e-12; t += m.discharge_interval) stops.insert(t);
  auto snapshot = [&](double t) {
    FieldSnapshot f;
    f.time = t;
    f.solid_fraction.resize(g.cells());
    f.fraction.assign(ns, std::vector<double>(g.cells(), 0.0));
    std::vector<std::vector<double>> now(ns, std::vector<double>(g.cells(), 0.0));
    for (int c = 0; c < g.cells(); ++c) {
      f.solid_fraction[c] = solver.solid_fraction(c);
      for (int s = 0; s < ns; ++s) {
        now[s][c] = solver.phi(s, c);
        f.fraction[s][c] = solver.concentration(s, c);
        run.min_fraction = std::min(run.min_fraction, solver.phi(s, c));
        if (f.solid_fraction[c] > 1e-9) run.max_fraction = std::max(run.max_fraction, f.fraction[s][c]);
      }
    }
    run.fields.push_back(std::move(f));
    if (m.annuli) {
      const auto rows = model_annuli(g, now, *m.annuli, t);
      run.annuli.insert(run.annuli.end(), rows.begin(), rows.end());
    }
  };
  run.discharge.push_back({0.0, std::vector<double>(ns, 0.0)});
  for (double t : stops) {
    solver.advance_to(t);
    run.discharge.push_back({t, solver.outflow()});
    if (record.count(t)) snapshot(t);
  }
  run.final_volume = solver.volumes();
  run.outflow = solver.outflow();
  run.inflowed = solver.inflowed();
  run.steps = solver.steps();
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  return run;
}

void write_model_run(const ModelConfig& m, const ModelRun& r, const std::string& dir) {
  const Grid& g = r.grid;
  const int ns = static_cast<int>(m.species.size());
  fs::create_directories(dir);
  write_atomically(dir + "/fields.csv", [&](std::ostream& o) {
    o << "time_s,i,k," << (g.geometry == Geometry::Axisymmetric ? "r_m" : "x_m") << ",z_m,solid_fraction";
    for (const auto& s : m.species) o << ",fraction_" << s;
    o << '\n';
    for (const FieldSnapshot& f : r.fields)
      for (int k = 0; k < g.nz; ++k)
        for (int i = 0; i < g.nx; ++i) {
          const int c = g.cell(i, k);
          if (!g.is_inside(c)) continue;
          o << fmt::format("{:.9g},{},{},{:.6g},{:.6g},{:.9g}", f.time, i, k, g.xc(i), g.zc(k), f.solid_fraction[c]);
          for (int s = 0; s < ns; ++s) o << fmt::format(",{:.9g}", f.fraction[s][c]);
          o << '\n';
        }
  });
  const bool outflow = std::any_of(r.outflow.begin(), r.outflow.end(), [](double v) { return v > 0; });
  if (outflow)
    write_atomically(dir + "/discharge.csv", [&](std::ostream& o) {
      o << "time_s,discharged_volume_m3";
      if (!m.densities.empty()) o << ",discharged_mass_kg";
      for (const auto& s : m.species) o << ",volume_" << s << "_m3";
      for (const auto& s : m.species) o << ",fraction_" << s << "_cumulative";
      o << '\n';
      for (const DischargeRow& d : r.discharge) {
        double total = 0, mass = 0;
        for (int s = 0; s < ns; ++s) {
          total += d.volume[s];
          if (!m.densities.empty()) mass += d.volume[s] * m.densities[s];
        }
        o << fmt::format("{:.9g},{:.9g}", d.time, total);
        if (!m.densities.empty()) o << fmt::format(",{:.9g}", mass);
        for (int s = 0; s < ns; ++s) o << fmt::format(",{:.9g}", d.volume[s]);
        for (int s = 0; s < ns; ++s) {
          const double share = m.densities.empty() ? (total > 0 ? d.volume[s] / total : 0.0)
                                                    : (mass > 0 ? d.volume[s] * m.densities[s] / mass : 0.0);
          o << fmt::format(",{:.9g}", share);
        }
        o << '\n';
      }
    });
  if (!r.annuli.empty())
    write_atomically(dir + "/annuli.csv", [&](std::ostream& o) {
      o << "time_s,r_inner_m,r_outer_m";
      for (const auto& s : m.species) o << ",share_" << s;
      o << '\n';
      for (const AnnulusRow& a : r.annuli) {
        o << fmt::format("{:.9g},{:.6g},{:.6g}", a.time, a.r_inner, a.r_outer);
        for (double v : a.share) o << fmt::format(",{:.9g}", v);
        o << '\n';
      }
    });
  nlohmann::json j;
  j["model"] = m.file;
  j["species"] = m.species;
  j["grid"] = {{"geometry", g.geometry == Geometry::Axisymmetric ? "axisymmetric" : "cartesian"},
               {"cells", {g.nx, g.nz}},
               {"cell_m", {g.dx, g.dz}},
               {"lower_m", {g.x0, g.z0}}};
  j["steps"] = r.steps;
  j["wall_seconds"] = r.wall_seconds;
  j["end_time_s"] = m.end_time;
  j["initial_volume_m3"] = r.initial_volume;
  j["final_volume_m3"] = r.final_volume;
  j["outflow_m3"] = r.outflow;
  j["inflow_m3"] = r.inflowed;
  std::vector<double> balance;
  for (int s = 0; s < ns; ++s) {
    const double scale = std::max(r.initial_volume[s] + r.inflowed[s], 1e-300);
    balance.push_back((r.final_volume[s] + r.outflow[s] - r.initial_volume[s] - r.inflowed[s]) / scale);
  }
  j["volume_balance_relative"] = balance;
  j["smallest_partial_fraction"] = r.min_fraction;
  j["largest_fraction"] = r.max_fraction;
  if (m.flow.type == FlowType::Field) j["flow_divergence_left"] = r.flow_residual;
  write_atomically(dir + "/summary.json", [&](std::ostream& o) { o << j.dump(2) << '\n'; });
}

}  // namespace demix::continuum
