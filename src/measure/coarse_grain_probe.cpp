// The `coarse_grain` probe: continuum fields from the particles
// (measure/coarse_grain.hpp), averaged over time windows, one block of rows
// per window in NAME.csv and the grid and windows in NAME.json.
#include <cmath>

#include <fmt/format.h>

#include "measure/coarse_grain.hpp"
#include "measure/probe.hpp"
#include "measure/probes_internal.hpp"

namespace demix {
namespace {

class CoarseGrainProbe : public Probe {
 public:
  CoarseGrainProbe(ProbeSpec spec, std::string dir)
      : Probe(std::move(spec), std::move(dir)), cg_(spec_.coarse_grain, species_count(spec_)) {}

  void sample(const Snapshot& s) override {
    const CoarseGrainSpec& g = spec_.coarse_grain;
    if (s.time < g.start - 1e-12) return;
    if (names_.empty())
      for (int k = 0; k < static_cast<int>(s.species_names.size()); ++k) names_.push_back(species_name(s, k));
    const double w = g.window > 0 ? std::floor((s.time - g.start) / g.window + 1e-9) : static_cast<double>(sampled_);
    if (cg_.samples() > 0 && w != window_) flush();
    if (cg_.samples() == 0) first_ = s.time;
    window_ = w;
    last_ = s.time;
    cg_.add(s);
    ++sampled_;
  }

  void finish() override {
    if (cg_.samples() > 0) flush();
    const CoarseGrainSpec& g = spec_.coarse_grain;
    nlohmann::json j = {{"measure", "coarse_grain"},
                        {"geometry", g.geometry == CgGeometry::Cartesian ? "cartesian" : "axisymmetric"},
                        {"kernel", g.kernel == CgKernel::Gauss ? "gauss" : "bins"},
                        {"width_m", g.width},
                        {"cutoff_widths", g.cutoff},
                        {"cells", {g.cells[0], g.cells[1], g.cells[2]}},
                        {"cell_m", {g.cell[0], g.cell[1], g.cell[2]}}};
    if (g.geometry == CgGeometry::Cartesian) {
      j["origin"] = {g.origin.x, g.origin.y, g.origin.z};
      for (int a = 0; a < 3; ++a) j["axes"].push_back({g.axes[a].x, g.axes[a].y, g.axes[a].z});
    } else {
      j["base"] = {g.base.x, g.base.y, g.base.z};
      j["axis"] = {g.axis.x, g.axis.y, g.axis.z};
      j["z_min_m"] = g.z_min;
    }
    j["windows"] = nlohmann::json::array();
    for (std::size_t k = 0; k + 4 <= windows_.size(); k += 4)
      j["windows"].push_back({{"time_start_s", windows_[k]},
                              {"time_end_s", windows_[k + 1]},
                              {"samples", static_cast<int>(windows_[k + 2])},
                              {"mass_kg", windows_[k + 3]}});
    write_json("", j);
  }

 private:
  static int species_count(const ProbeSpec& p) {
    int n = 0;
    for (int s : p.species) n = std::max(n, s + 1);
    return std::max(n, p.coarse_grain.species);
  }

  void flush() {
    const CgField f = cg_.field();
    const CoarseGrainSpec& g = spec_.coarse_grain;
    const bool rings = g.geometry == CgGeometry::Axisymmetric;
    std::string header = rings ? "time_start_s,time_end_s,samples,ir,iz,r_m,z_m" : "time_start_s,time_end_s,samples,iu,iv,iw,u_m,v_m,w_m";
    header += ",solid_fraction,density_kg_m3";
    for (int sp : spec_.species) header += fmt::format(",fraction_{}", sp < static_cast<int>(names_.size()) ? names_[sp] : fmt::format("species{}", sp));
    header += rings ? ",velocity_r_m_s,velocity_theta_m_s,velocity_z_m_s" : ",velocity_u_m_s,velocity_v_m_s,velocity_w_m_s";
    header += ",shear_rate_1_s";
    if (!f.stress.empty()) header += ",stress_uu_Pa,stress_vv_Pa,stress_ww_Pa,stress_uv_Pa,stress_uw_Pa,stress_vw_Pa";
    auto& k = sink("", header);
    const int nu = g.cells[0], nv = g.cells[1];
    for (int c = 0; c < f.count; ++c) {
      const Vec3 x = cg_.centre(c);
      k.out() << fmt::format("{:.9g},{:.9g},{}", first_, last_, f.samples);
      if (rings)
        k.out() << fmt::format(",{},{},{:.6g},{:.6g}", c % nu, c / nu, x.x, x.z);
      else
        k.out() << fmt::format(",{},{},{},{:.6g},{:.6g},{:.6g}", c % nu, (c / nu) % nv, c / (nu * nv), x.x, x.y, x.z);
      k.out() << fmt::format(",{:.9g},{:.9g}", f.solid_fraction[c], f.density[c]);
      for (int sp : spec_.species) k.out() << fmt::format(",{:.9g}", f.fraction[sp][c]);
      k.out() << fmt::format(",{:.9g},{:.9g},{:.9g},{:.9g}", f.velocity[c].x, f.velocity[c].y, f.velocity[c].z, f.shear_rate[c]);
      if (!f.stress.empty())
        for (double v : f.stress[c]) k.out() << fmt::format(",{:.9g}", v);
      k.end_row();
    }
    windows_.insert(windows_.end(), {first_, last_, static_cast<double>(f.samples), f.mass});
    cg_.clear();
  }

  void save_state(BinaryWriter& w) const override {
    w.put_vector(cg_.state());
    w.put(cg_.samples());
    w.put(window_);
    w.put(first_);
    w.put(last_);
    w.put(sampled_);
    w.put_vector(windows_);
    w.put<std::uint64_t>(names_.size());
    for (const auto& n : names_) w.put_string(n);
  }
  void load_state(BinaryReader& r) override {
    std::vector<double> st;
    r.get_vector(st);
    const int samples = r.get<int>();
    cg_.set_state(st, samples);
    r.get(window_);
    r.get(first_);
    r.get(last_);
    r.get(sampled_);
    r.get_vector(windows_);
    names_.resize(r.get<std::uint64_t>());
    for (auto& n : names_) n = r.get_string();
  }

  CoarseGrainer cg_;
  double window_ = -1, first_ = 0, last_ = 0;
  std::int64_t sampled_ = 0;
  std::vector<double> windows_;  // per window: start, end, samples, mass
  std::vector<std::string> names_;
};

}  // namespace

std::unique_ptr<Probe> make_coarse_grain_probe(const ProbeSpec& spec, const std::string& dir) {
  if (spec.measure != Measure::CoarseGrain) return nullptr;
  return std::make_unique<CoarseGrainProbe>(spec, dir);
}

}  // namespace demix
