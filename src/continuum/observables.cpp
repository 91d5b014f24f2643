#include "continuum/observables.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace demix::continuum {
namespace fs = std::filesystem;
namespace {

// A CSV file's named columns as numbers, with file:line errors.
struct Table {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
  int column(const std::string& name, const SourcePlace& where) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(where, fmt::format("{} has no column '{}'; its columns are: {}", path, name, fmt::join(header, ", ")));
    return static_cast<int>(it - header.begin());
  }
};

Table read_table(const std::string& path, const SourcePlace& where) {
  std::ifstream in(path);
  if (!in) throw InputError(where, fmt::format("cannot open the data file {}", path));
  Table t;
  t.path = path;
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string c;
    while (std::getline(ss, c, ',')) out.push_back(c);
    return out;
  };
  if (!std::getline(in, line)) throw InputError(SourcePlace{path, 1, 1, ""}, "the data file is empty");
  t.header = split(line);
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != t.header.size())
      throw InputError(SourcePlace{path, n, 1, ""}, fmt::format("the row has {} cells, the header {}", cells.size(), t.header.size()));
    std::vector<double> row;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      try {
        std::size_t used = 0;
        row.push_back(std::stod(cells[c], &used));
      } catch (const std::exception&) {
        row.push_back(std::nan(""));  // a text column
      }
    }
    t.rows.push_back(std::move(row));
    t.lines.push_back(n);
  }
  if (t.rows.empty()) throw InputError(SourcePlace{path, n, 1, ""}, "the data file has no rows");
  return t;
}

// Linear interpolation of y(x) on increasing x, clamped at the ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t b = static_cast<std::size_t>(it - x.begin()), a = b - 1;
  const double w = x[b] > x[a] ? (at - x[a]) / (x[b] - x[a]) : 0.0;
  return y[a] + w * (y[b] - y[a]);
}

// Share of each bin's mass: (Y(e_k+1) - Y(e_k)) / (e_k+1 - e_k) on the cumulative curve (M, Y).
std::vector<double> bin_shares(const std::vector<double>& M, const std::vector<double>& Y, const std::vector<double>& edges) {
  std::vector<double> out;
  const double reached = M.back();
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    const double a = edges[k], b = std::min(edges[k + 1], reached);
    out.push_back(b > a ? (interpolate(M, Y, b) - interpolate(M, Y, a)) / (b - a) : 0.0);
  }
  return out;
}

const AnnulusRow* annulus_at(const ModelRun& r, double time, double r_inner) {
  for (const AnnulusRow& a : r.annuli)
    if (std::fabs(a.time - time) < 1e-9 && std::fabs(a.r_inner - r_inner) < 1e-9) return &a;
  return nullptr;
}

}  // namespace

std::string DataSet::kind_name() const {
  return kind == ObservableKind::Annuli ? "annuli" : kind == ObservableKind::Profile ? "profile" : "discharge";
}

DataSet read_data(const TomlReader& t, const std::string& base_file) {
  DataSet d;
  const std::string kind = t.choice("observable", {"annuli", "profile", "discharge"}, "");
  d.kind = kind == "annuli" ? ObservableKind::Annuli : kind == "profile" ? ObservableKind::Profile : ObservableKind::Discharge;
  const std::string f = t.string("file");
  d.file = fs::path(f).is_absolute() ? f : (fs::path(base_file).parent_path() / f).string();
  d.species = t.strings("species");
  if (d.species.empty()) t.fail("species", "name one or more species to compare");
  const SourcePlace where = t.place("file");
  const Table tab = read_table(d.file, where);
  if (d.kind == ObservableKind::Annuli) {
    if (t.has("time_range")) {
      const auto v = t.numbers("time_range");
      if (v.size() != 2 || !(v[1] >= v[0])) t.fail("time_range", "give [t_start, t_end] (s), t_end >= t_start");
      d.time_lo = v[0];
      d.time_hi = v[1];
    }
    if (t.has("r_range")) {
      const auto v = t.numbers("r_range");
      if (v.size() != 2 || !(v[1] > v[0])) t.fail("r_range", "give [r_min, r_max] (m) of the annuli's inner radii");
      d.r_lo = v[0];
      d.r_hi = v[1];
    }
    d.model_time = t.number("model_time", -1);
    const int ct = tab.column("time_s", where), ci = tab.column("r_inner_m", where), co = tab.column("r_outer_m", where);
    std::vector<int> cs;
    for (const auto& s : d.species) cs.push_back(tab.column("volume_share_" + s, where));
    std::vector<int> all;
    for (std::size_t c = 0; c < tab.header.size(); ++c)
      if (tab.header[c].rfind("volume_share_", 0) == 0) all.push_back(static_cast<int>(c));
    std::map<double, std::vector<std::vector<double>>> by_annulus;  // r_inner -> per species, values over time
    std::map<double, double> outer;
    for (const auto& row : tab.rows) {
      if (row[ct] < d.time_lo - 1e-9 || row[ct] > d.time_hi + 1e-9) continue;
      if (row[ci] < d.r_lo - 1e-12 || row[ci] > d.r_hi + 1e-12) continue;
      double filled = 0;
      for (int c : all) filled += row[c];
      if (!(filled > 0)) continue;  // an empty annulus at that instant
      auto& v = by_annulus[row[ci]];
      v.resize(d.species.size());
      for (std::size_t s = 0; s < cs.size(); ++s) v[s].push_back(row[cs[s]]);
      outer[row[ci]] = row[co];
    }
    if (by_annulus.empty()) t.fail("file", fmt::format("{} has no filled annuli in the time and radius ranges given", d.file));
    for (std::size_t s = 0; s < d.species.size(); ++s)
      for (const auto& [ri, v] : by_annulus) {
        const auto& xs = v[s];
        double mean = 0, var = 0;
        for (double x : xs) mean += x / xs.size();
        for (double x : xs) var += (x - mean) * (x - mean) / std::max<std::size_t>(1, xs.size() - 1);
        d.x.push_back(0.5 * (ri + outer[ri]));
        d.value.push_back(mean);
        d.spread.push_back(std::sqrt(var));
        d.which.push_back(static_cast<int>(s));
        d.edges.push_back(ri);  // inner radius of each point, to find the model's annulus
      }
    d.x_name = "r_m";
  } else if (d.kind == ObservableKind::Profile) {
    d.model_time = t.number("model_time", -1);
    const int cz = tab.column("z_m", where);
    std::vector<int> cs;
    for (const auto& s : d.species) cs.push_back(tab.column(s, where));
    for (std::size_t s = 0; s < cs.size(); ++s)
      for (const auto& row : tab.rows) {
        d.x.push_back(row[cz]);
        d.value.push_back(row[cs[s]]);
        d.spread.push_back(0);
        d.which.push_back(static_cast<int>(s));
      }
    d.x_name = "z_m";
  } else {
    d.bins = static_cast<int>(t.integer("bins", 10));
    if (d.bins < 2 || d.bins > 1000) t.fail("bins", "give 2 to 1000 bins of the discharged mass");
    const int cm = tab.column("discharged_mass_kg", where);
    std::vector<double> M{0.0};
    std::vector<std::vector<double>> Y(d.species.size(), std::vector<double>{0.0});
    std::vector<int> cs;
    for (const auto& s : d.species) cs.push_back(tab.column("discharged_" + s + "_kg", where));
    for (const auto& row : tab.rows) {
      if (row[cm] < M.back()) t.fail("file", fmt::format("{}: the discharged mass decreases", d.file));
      if (row[cm] == M.back()) continue;
      M.push_back(row[cm]);
      for (std::size_t s = 0; s < cs.size(); ++s) Y[s].push_back(row[cs[s]]);
    }
    if (!(M.back() > 0)) t.fail("file", fmt::format("{}: nothing was discharged", d.file));
    for (int k = 0; k <= d.bins; ++k) d.edges.push_back(M.back() * k / d.bins);
    for (std::size_t s = 0; s < d.species.size(); ++s) {
      const auto share = bin_shares(M, Y[s], d.edges);
      for (int k = 0; k < d.bins; ++k) {
        d.x.push_back(0.5 * (d.edges[k] + d.edges[k + 1]));
        d.value.push_back(share[k]);
        d.spread.push_back(0);
        d.which.push_back(static_cast<int>(s));
      }
    }
    d.x_name = "discharged_mass_kg";
  }
  t.finish();
  return d;
}

std::vector<double> times_needed(const DataSet& d, const ModelConfig& m) {
  if (d.kind == ObservableKind::Discharge) return {};
  return {d.model_time >= 0 ? d.model_time : m.end_time};
}

std::vector<double> model_values(const DataSet& d, const ModelConfig& m, const ModelRun& r) {
  std::vector<int> species;
  for (const auto& s : d.species) {
    const int k = m.species_index(s);
    if (k < 0)
      throw InputError(SourcePlace{m.file, 0, 0, "model.species"},
                       fmt::format("the data compare species \"{}\", which the model does not have (it has: {})", s,
                                   fmt::join(m.species, ", ")));
    species.push_back(k);
  }
  const double when = d.model_time >= 0 ? d.model_time : m.end_time;
  std::vector<double> out;
  if (d.kind == ObservableKind::Annuli) {
    if (!m.annuli) throw InputError(SourcePlace{m.file, 0, 0, "output.annuli"}, "annuli data need [output] annuli = {...} in the model");
    for (std::size_t p = 0; p < d.x.size(); ++p) {
      const AnnulusRow* a = annulus_at(r, when, d.edges[p]);
      if (!a)
        throw InputError(SourcePlace{m.file, 0, 0, "output.annuli"},
                         fmt::format("the model has no annulus from r = {} m at t = {} s (its thickness must match the data's)",
                                     d.edges[p], when));
      const double v = a->share[species[d.which[p]]];
      out.push_back(std::isnan(v) ? 0.0 : v);
    }
  } else if (d.kind == ObservableKind::Profile) {
    const FieldSnapshot* f = nullptr;
    for (const auto& s : r.fields)
      if (std::fabs(s.time - when) < 1e-9) f = &s;
    if (!f) throw std::logic_error("model_values: the run did not record the profile's instant");
    const Grid& g = r.grid;
    for (std::size_t p = 0; p < d.x.size(); ++p) {
      const int k = std::clamp(static_cast<int>(std::floor((d.x[p] - g.z0) / g.dz)), 0, g.nz - 1);
      double sp = 0, all = 0;
      for (int i = 0; i < g.nx; ++i) {
        const int c = g.cell(i, k);
        sp += f->fraction[species[d.which[p]]][c] * f->solid_fraction[c] * g.volume(i);
        all += f->solid_fraction[c] * g.volume(i);
      }
      out.push_back(all > 0 ? sp / all : 0.0);
    }
  } else {
    if (m.densities.empty())
      throw InputError(SourcePlace{m.file, 0, 0, "model.densities"}, "discharge data need the particle densities: [model] densities = [...]");
    std::vector<double> M;
    std::vector<std::vector<double>> Y(species.size());
    for (const DischargeRow& row : r.discharge) {
      double total = 0;
      for (std::size_t s = 0; s < row.volume.size(); ++s) total += row.volume[s] * m.densities[s];
      if (!M.empty() && total <= M.back()) continue;
      M.push_back(total);
      for (std::size_t s = 0; s < species.size(); ++s) Y[s].push_back(row.volume[species[s]] * m.densities[species[s]]);
    }
    if (M.size() < 2) M = {0.0, 1e-300}, Y.assign(species.size(), {0.0, 0.0});
    std::vector<std::vector<double>> shares;
    for (std::size_t s = 0; s < species.size(); ++s) shares.push_back(bin_shares(M, Y[s], d.edges));
    for (std::size_t p = 0; p < d.x.size(); ++p) out.push_back(shares[d.which[p]][p % d.bins]);
  }
  return out;
}

}  // namespace demix::continuum
