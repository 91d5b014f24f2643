#include "continuum/fit.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"

namespace demix::continuum {
namespace fs = std::filesystem;
namespace {

const std::vector<std::pair<std::string, ParameterKind>> kKinds = {
    {"velocity", ParameterKind::Velocity},
    {"shear_coefficient", ParameterKind::ShearCoefficient},
    {"diffusion", ParameterKind::Diffusion},
    {"diffusion_shear", ParameterKind::DiffusionShear},
    {"nedderman_tuzun_B", ParameterKind::NeddermanTuzunB},
};

bool is_pair(ParameterKind k) { return k == ParameterKind::Velocity || k == ParameterKind::ShearCoefficient; }

PairSegregation* find_pair(ModelConfig& m, const FitParameter& p) {
  const int a = m.species_index(p.rising), b = m.species_index(p.sinking);
  for (PairSegregation& s : m.transport.pairs)
    if (s.rising == a && s.sinking == b) return &s;
  throw InputError(p.place, fmt::format("the model {} has no [[segregation.pair]] with rising = \"{}\" and sinking = \"{}\"",
                                        m.file, p.rising, p.sinking));
}

std::string model_path(const TomlReader& t, const std::string& key, const std::string& base) {
  const std::string f = t.string(key);
  return fs::path(f).is_absolute() ? f : (fs::path(base).parent_path() / f).string();
}

}  // namespace

std::string FitParameter::label() const { return is_pair(kind) ? fmt::format("{}[{}/{}]", name, rising, sinking) : name; }

std::string FitParameter::unit() const {
  switch (kind) {
    case ParameterKind::Velocity: return "m/s";
    case ParameterKind::ShearCoefficient: return "m";
    case ParameterKind::Diffusion: return "m^2/s";
    case ParameterKind::DiffusionShear: return "-";
    case ParameterKind::NeddermanTuzunB: return "m";
  }
  return "";
}

double parameter_value(const ModelConfig& m, const FitParameter& p) {
  ModelConfig& mm = const_cast<ModelConfig&>(m);
  switch (p.kind) {
    case ParameterKind::Velocity: return find_pair(mm, p)->velocity;
    case ParameterKind::ShearCoefficient: return find_pair(mm, p)->shear_coefficient;
    case ParameterKind::Diffusion: return m.transport.diffusion;
    case ParameterKind::DiffusionShear: return m.transport.diffusion_shear;
    case ParameterKind::NeddermanTuzunB:
      if (m.flow.type != FlowType::NeddermanTuzun)
        throw InputError(p.place, fmt::format("nedderman_tuzun_B needs a model whose flow is nedderman_tuzun ({} is not)", m.file));
      return m.flow.B;
  }
  return 0;
}

void set_parameter(ModelConfig& m, const FitParameter& p, double v) {
  switch (p.kind) {
    case ParameterKind::Velocity: find_pair(m, p)->velocity = v; break;
    case ParameterKind::ShearCoefficient: find_pair(m, p)->shear_coefficient = v; break;
    case ParameterKind::Diffusion: m.transport.diffusion = v; break;
    case ParameterKind::DiffusionShear:
      if (v > 0 && m.transport.diameter.empty())
        throw InputError(p.place, "diffusion_shear needs the model's species diameters ([model] diameters)");
      m.transport.diffusion_shear = v;
      break;
    case ParameterKind::NeddermanTuzunB:
      parameter_value(m, p);
      m.flow.B = v;
      break;
  }
}

FitConfig load_fit(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(SourcePlace{path, 0, 0, ""}, "cannot open the fit file");
  std::stringstream ss;
  ss << in.rdbuf();
  toml::table tbl;
  try {
    tbl = toml::parse(ss.str(), path);
  } catch (const toml::parse_error& e) {
    throw InputError(SourcePlace{path, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column), ""},
                     fmt::format("TOML syntax error: {}", e.description()));
  }
  const TomlReader root(tbl, "", path);
  FitConfig f;
  f.file = path;
  root.require("fit");
  const TomlReader fit = *root.table("fit");
  f.model = load_model(model_path(fit, "model", path));
  f.options.max_iterations = static_cast<int>(fit.integer("max_iterations", 40));
  if (f.options.max_iterations < 1) fit.fail("max_iterations", "must be 1 or more");
  fit.require("parameter");
  std::vector<std::string> names;
  for (const auto& [n, k] : kKinds) names.push_back(n);
  for (const TomlReader& t : fit.tables("parameter")) {
    FitParameter p;
    p.place = t.place("");
    p.name = t.choice("name", names, "");
    for (const auto& [n, k] : kKinds)
      if (n == p.name) p.kind = k;
    if (is_pair(p.kind)) {
      const auto pair = t.strings("pair");
      if (pair.size() != 2) t.fail("pair", "give [rising, sinking], the two species of a [[segregation.pair]] of the model");
      p.rising = pair[0];
      p.sinking = pair[1];
    } else if (t.has("pair")) {
      t.fail("pair", fmt::format("applies to velocity and shear_coefficient only, not {}", p.name));
    }
    p.lower = t.number("lower", 0);
    t.non_negative("lower", p.lower);
    p.upper = t.number("upper", 1e300);
    if (!(p.upper > p.lower)) t.fail("upper", fmt::format("must exceed lower ({})", p.lower));
    p.start = t.has("start") ? t.number("start") : parameter_value(f.model, p);
    if (p.start < p.lower || p.start > p.upper) t.fail("start", fmt::format("{} is outside [lower, upper] = [{}, {}]", p.start, p.lower, p.upper));
    if (!(p.start > 0) && !(p.upper < 1e300))
      t.fail("start", "give a positive start (the model's value is 0), or an upper bound to set the parameter's scale");
    parameter_value(f.model, p);  // the model has it
    for (const FitParameter& q : f.parameters)
      if (q.label() == p.label()) t.fail("name", fmt::format("{} is fitted twice", p.label()));
    t.finish();
    f.parameters.push_back(p);
  }
  fit.require("data");
  f.data = read_data(*fit.table("data"), path);
  fit.finish({"parameter"});
  for (const TomlReader& t : root.tables("predict")) {
    Prediction pr;
    pr.name = t.string("name");
    if (pr.name.empty() || pr.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
      t.fail("name", "use letters, digits, '_' and '-' only: the name becomes a folder name");
    for (const Prediction& q : f.predictions)
      if (q.name == pr.name) t.fail("name", fmt::format("prediction \"{}\" is given twice", pr.name));
    pr.model = load_model(model_path(t, "model", path));
    for (const FitParameter& p : f.parameters) {
      FitParameter q = p;
      q.place = t.place("model");
      parameter_value(pr.model, q);  // the prediction's model has every fitted parameter
    }
    t.require("data");
    pr.data = read_data(*t.table("data"), path);
    t.finish();
    f.predictions.push_back(std::move(pr));
  }
  root.finish({"predict"});
  return f;
}

Agreement agreement(const std::vector<double>& data, const std::vector<double>& model) {
  Agreement a;
  a.points = static_cast<int>(data.size());
  if (data.empty()) return a;
  double mean = 0, tss = 0;
  for (double v : data) mean += v / data.size();
  for (std::size_t k = 0; k < data.size(); ++k) {
    const double r = model[k] - data[k];
    a.rss += r * r;
    a.bias += r / data.size();
    a.max_abs = std::max(a.max_abs, std::fabs(r));
    tss += (data[k] - mean) * (data[k] - mean);
  }
  a.rms = std::sqrt(a.rss / data.size());
  a.r_squared = tss > 0 ? 1 - a.rss / tss : 0.0;
  return a;
}

namespace {

nlohmann::json agreement_json(const Agreement& a) {
  return {{"points", a.points}, {"rss", a.rss}, {"rms", a.rms}, {"max_abs_residual", a.max_abs}, {"bias", a.bias},
          {"r_squared", a.r_squared}};
}

void write_points(std::ostream& o, const std::string& set, const DataSet& d, const std::vector<double>& model) {
  for (std::size_t p = 0; p < d.x.size(); ++p)
    o << fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", set, d.kind_name(), d.species[d.which[p]], d.x[p],
                     d.value[p], d.spread[p], model[p], model[p] - d.value[p]);
}

}  // namespace

FitReport run_fit(const FitConfig& f, const std::string& out_dir,
                  const std::function<void(int, double, const std::vector<double>&)>& progress) {
  const auto clock0 = std::chrono::steady_clock::now();
  FitReport rep;
  const int np = static_cast<int>(f.parameters.size());
  std::vector<double> start, lower, upper, scale;
  for (const FitParameter& p : f.parameters) {
    start.push_back(p.start);
    lower.push_back(p.lower);
    upper.push_back(p.upper);
    scale.push_back(p.start > 0 ? p.start : (p.upper - p.lower) * 1e-2);
  }
  const std::vector<double> times = times_needed(f.data, f.model);
  auto solve = [&](const ModelConfig& base, const std::vector<double>& p, const std::vector<double>& extra) {
    ModelConfig m = base;
    for (int k = 0; k < np; ++k) set_parameter(m, f.parameters[k], p[k]);
    ++rep.solves;
    return std::pair{m, run_model(m, extra)};
  };
  auto residuals = [&](const std::vector<double>& p) {
    const auto [m, run] = solve(f.model, p, times);
    std::vector<double> v = model_values(f.data, m, run);
    for (std::size_t k = 0; k < v.size(); ++k) v[k] -= f.data.value[k];
    return v;
  };
  LeastSquaresOptions options = f.options;
  const double count = static_cast<double>(f.data.value.size());
  if (progress)
    options.on_step = [&](int it, double rss, const std::vector<double>& p) { progress(it, std::sqrt(rss / count), p); };
  rep.result = levenberg_marquardt(residuals, start, lower, upper, scale, options);
  const double fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  const int fit_solves = rep.solves;
  // Written beside the target and moved in at the end: a failed fit leaves the earlier one intact.
  const std::string tmp = out_dir + ".partial";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  const auto [best, best_run] = solve(f.model, rep.result.parameters, times);
  write_model_run(best, best_run, tmp + "/fit");
  const std::vector<double> fitted = model_values(f.data, best, best_run);
  rep.fit = agreement(f.data.value, fitted);
  std::ostringstream points;
  points << "set,observable,species,x,data,data_spread,model,residual\n";
  write_points(points, "fit", f.data, fitted);
  nlohmann::json j;
  j["fit_file"] = f.file;
  j["model"] = f.model.file;
  j["data"] = f.data.file;
  j["observable"] = f.data.kind_name();
  j["x"] = f.data.x_name;
  for (int k = 0; k < np; ++k) {
    const FitParameter& p = f.parameters[k];
    j["parameters"].push_back({{"name", p.name},
                               {"label", p.label()},
                               {"unit", p.unit()},
                               {"value", rep.result.parameters[k]},
                               {"standard_error", rep.result.standard_errors[k]},
                               {"start", p.start},
                               {"lower", p.lower},
                               {"upper", p.upper >= 1e300 ? nlohmann::json(nullptr) : nlohmann::json(p.upper)},
                               {"at_bound", static_cast<bool>(rep.result.at_bound[k])}});
  }
  j["correlation"] = rep.result.correlation;
  j["goodness"] = agreement_json(rep.fit);
  const int dof = rep.fit.points - np;
  j["goodness"]["degrees_of_freedom"] = dof;
  j["goodness"]["residual_variance"] = dof > 0 ? rep.fit.rss / dof : 0.0;
  j["converged"] = rep.result.converged;
  if (!rep.result.message.empty()) j["message"] = rep.result.message;
  j["iterations"] = rep.result.iterations;
  j["solves"] = fit_solves;
  j["fit_wall_seconds"] = fit_seconds;
  j["seconds_per_solve"] = fit_seconds / std::max(1, fit_solves);
  j["predictions"] = nlohmann::json::array();
  for (const Prediction& pr : f.predictions) {
    const auto [m, run] = solve(pr.model, rep.result.parameters, times_needed(pr.data, pr.model));
    write_model_run(m, run, tmp + "/predict_" + pr.name);
    const std::vector<double> v = model_values(pr.data, m, run);
    const Agreement a = agreement(pr.data.value, v);
    rep.predictions.push_back(a);
    write_points(points, pr.name, pr.data, v);
    nlohmann::json pj = agreement_json(a);
    pj["name"] = pr.name;
    pj["model"] = pr.model.file;
    pj["data"] = pr.data.file;
    pj["observable"] = pr.data.kind_name();
    j["predictions"].push_back(pj);
  }
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  j["wall_seconds"] = rep.wall_seconds;
  write_atomically(tmp + "/points.csv", [&](std::ostream& o) { o << points.str(); });
  write_atomically(tmp + "/fit.json", [&](std::ostream& o) { o << j.dump(2) << '\n'; });
  fs::remove_all(out_dir, ec);
  fs::rename(tmp, out_dir, ec);
  if (ec) throw OutputError(fmt::format("cannot move {} to {}: {}", tmp, out_dir, ec.message()));
  return rep;
}

}  // namespace demix::continuum
