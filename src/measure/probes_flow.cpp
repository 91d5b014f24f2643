// Probes of drums and discharges: study 002's annuli, normalised radial area
// and flowing-layer speeds; studies 000/001's discharged stream.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "measure/binning.hpp"
#include "measure/probe.hpp"
#include "measure/probes_internal.hpp"
#include "measure/statistics.hpp"

namespace demix {
namespace {

Vec3 unit(Vec3 a) { return a * (1.0 / norm(a)); }

class AnnuliProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    const Vec3 a = unit(spec_.axis);
    double rmax = spec_.r_max;
    if (rmax <= 0)
      for (std::size_t i = 0; i < s.size(); ++i) {
        const Vec3 d = s.x[i] - spec_.base;
        rmax = std::max(rmax, norm(d - a * dot(d, a)));
      }
    if (rmax <= 0) return;
    const int ns = static_cast<int>(s.species_names.size());
    const auto vol = annulus_volumes(s, spec_.base, a, spec_.bin, rmax, ns);
    std::string header = "time_s,annulus,r_inner_m,r_outer_m";
    for (int sp : spec_.species) header += fmt::format(",volume_share_{}", species_name(s, sp));
    for (int sp : spec_.species) header += fmt::format(",profile_{}", species_name(s, sp));
    auto& k = sink("", header);
    std::vector<double> total_of(ns, 0.0);
    for (const auto& row : vol)
      for (int sp = 0; sp < ns; ++sp) total_of[sp] += row[sp];
    for (std::size_t b = 0; b < vol.size(); ++b) {
      double total = 0;
      for (double v : vol[b]) total += v;
      k.out() << fmt::format("{:.9g},{},{:.6g},{:.6g}", s.time, b, b * spec_.bin, (b + 1) * spec_.bin);
      for (int sp : spec_.species) k.out() << fmt::format(",{:.9g}", total > 0 ? vol[b][sp] / total : 0.0);
      for (int sp : spec_.species) k.out() << fmt::format(",{:.9g}", total_of[sp] > 0 ? vol[b][sp] / total_of[sp] : 0.0);
      k.end_row();
    }
  }
};

// Study 002: the normalised radial area. The boundary of the core is taken
// from a reference instant (default: the last sample) as the cells of the
// drum cross-section where the core species makes up at least half of the
// particles; at every sample, the number of core-species particles inside
// that boundary over the number of all particles.
class RadialAreaProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    Frame f;
    f.time = s.time;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 d = s.x[i] - spec_.base;
      f.u.push_back(static_cast<float>(dot(d, spec_.plane_u)));
      f.v.push_back(static_cast<float>(dot(d, spec_.plane_v)));
      f.core.push_back(s.species[i] == spec_.species[0] ? 1 : 0);
    }
    frames_.push_back(std::move(f));
  }
  void finish() override {
    if (frames_.empty()) return;
    std::size_t ref = frames_.size() - 1;
    if (spec_.reference_time >= 0) {
      double best = 1e300;
      for (std::size_t k = 0; k < frames_.size(); ++k)
        if (std::fabs(frames_[k].time - spec_.reference_time) < best) {
          best = std::fabs(frames_[k].time - spec_.reference_time);
          ref = k;
        }
    }
    std::map<std::pair<long, long>, std::pair<int, int>> cells;  // (core, all)
    const Frame& r = frames_[ref];
    for (std::size_t i = 0; i < r.u.size(); ++i) {
      auto& c = cells[cell_of(r.u[i], r.v[i])];
      c.first += r.core[i];
      c.second += 1;
    }
    std::set<std::pair<long, long>> mask;
    auto& m = sink("_mask", "u_m,v_m");
    for (const auto& [key, c] : cells)
      if (2 * c.first >= c.second && c.first > 0) {
        mask.insert(key);
        m.out() << fmt::format("{:.6g},{:.6g}", (key.first + 0.5) * spec_.cell, (key.second + 0.5) * spec_.cell);
        m.end_row();
      }
    auto& k = sink("", "time_s,normalised_radial_area");
    for (const Frame& f : frames_) {
      std::size_t inside = 0;
      for (std::size_t i = 0; i < f.u.size(); ++i)
        if (f.core[i] && mask.count(cell_of(f.u[i], f.v[i]))) ++inside;
      k.out() << fmt::format("{:.9g},{:.9g}", f.time, f.u.empty() ? 0.0 : double(inside) / double(f.u.size()));
      k.end_row();
    }
    write_json("", {{"measure", "radial_area"}, {"reference_time_s", r.time}, {"mask_cells", mask.size()},
                    {"cell_m", spec_.cell}});
  }

 private:
  struct Frame {
    double time = 0;
    std::vector<float> u, v;
    std::vector<std::uint8_t> core;
  };
  std::pair<long, long> cell_of(float u, float v) const {
    return {std::lround(std::floor(u / spec_.cell)), std::lround(std::floor(v / spec_.cell))};
  }
  void save_state(BinaryWriter& w) const override {
    w.put<std::uint64_t>(frames_.size());
    for (const Frame& f : frames_) {
      w.put(f.time);
      w.put_vector(f.u);
      w.put_vector(f.v);
      w.put_vector(f.core);
    }
  }
  void load_state(BinaryReader& r) override {
    frames_.resize(r.get<std::uint64_t>());
    for (Frame& f : frames_) {
      r.get(f.time);
      r.get_vector(f.u);
      r.get_vector(f.v);
      r.get_vector(f.core);
    }
  }
  std::vector<Frame> frames_;
};

// Study 002: particles whose speed relative to the drum's rigid rotation
// exceeds speed_threshold make the flowing layer; per sample, the mean speed
// of each of two species there. Summary: the share of samples in which the
// first is faster, the mean speed difference (first minus second) and its
// standard deviation.
class FlowingLayerProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    const Vec3 w = unit(spec_.axis) * spec_.angular_velocity;
    double sum[2] = {0, 0};
    int n[2] = {0, 0};
    for (std::size_t i = 0; i < s.size(); ++i) {
      const int role = s.species[i] == spec_.species[0] ? 0 : s.species[i] == spec_.species[1] ? 1 : -1;
      if (role < 0) continue;
      const Vec3 rel = s.v[i] - cross(w, s.x[i] - spec_.base);
      if (norm(rel) <= spec_.speed_threshold) continue;
      sum[role] += norm(s.v[i]);
      ++n[role];
    }
    const double m0 = n[0] ? sum[0] / n[0] : 0, m1 = n[1] ? sum[1] / n[1] : 0;
    auto& k = sink("", fmt::format("time_s,layer_count_{0},layer_count_{1},mean_speed_{0}_m_s,mean_speed_{1}_m_s,"
                                   "difference_m_s",
                                   species_name(s, spec_.species[0]), species_name(s, spec_.species[1])));
    k.out() << fmt::format("{:.9g},{},{},{:.9g},{:.9g},{:.9g}", s.time, n[0], n[1], m0, m1, m0 - m1);
    k.end_row();
    if (n[0] && n[1]) diff_.push_back(m0 - m1);
  }
  void finish() override {
    std::size_t faster = 0;
    for (double d : diff_) faster += d > 0;
    write_json("", {{"measure", "flowing_layer"},
                    {"samples_with_both", diff_.size()},
                    {"share_first_faster", diff_.empty() ? 0.0 : double(faster) / double(diff_.size())},
                    {"mean_difference_m_s", mean_of(diff_)},
                    {"spread_m_s", stddev_of(diff_)}});
  }

 private:
  void save_state(BinaryWriter& w) const override { w.put_vector(diff_); }
  void load_state(BinaryReader& r) override { r.get_vector(diff_); }
  std::vector<double> diff_;
};

// The discharged stream: a particle is discharged when its centre passes the
// outlet plane (signed distance along outlet_normal > 0) or when it vanishes
// from the snapshot (it left the domain) after being seen inside.
class DischargeProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    const Vec3 n = unit(spec_.outlet_normal);
    const int ns = static_cast<int>(s.species_names.size());
    per_species_.resize(ns, 0.0);
    std::map<std::int64_t, Seen> now;
    double fines = 0, all = 0;
    auto discharge = [&](const Seen& p) {
      all += p.mass;
      if (p.species == spec_.species[0]) fines += p.mass;
      if (p.species >= 0 && p.species < ns) per_species_[p.species] += p.mass;
    };
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Seen p{s.species[i], s.mass[i]};
      if (done_.count(s.id[i])) continue;
      if (dot(s.x[i] - spec_.outlet_point, n) > 0) {
        done_.insert(s.id[i]);
        inside_.erase(s.id[i]);
        discharge(p);
      } else {
        now[s.id[i]] = p;
      }
    }
    for (const auto& [id, p] : inside_)
      if (!now.count(id)) {
        done_.insert(id);
        discharge(p);
      }
    inside_ = std::move(now);
    total_ += all;
    fines_total_ += fines;
    const double rate = has_last_ && s.time > last_time_ ? all / (s.time - last_time_) : 0.0;
    std::string header =
        "time_s,discharged_mass_kg,mass_flow_kg_s,fines_mass_kg,fines_fraction_cumulative,fines_fraction_interval";
    for (int sp = 0; sp < ns; ++sp) header += fmt::format(",discharged_{}_kg", species_name(s, sp));
    auto& k = sink("", header);
    k.out() << fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", s.time, total_, rate, fines_total_,
                           total_ > 0 ? fines_total_ / total_ : 0.0, all > 0 ? fines / all : 0.0);
    for (double m : per_species_) k.out() << fmt::format(",{:.9g}", m);
    k.end_row();
    last_time_ = s.time;
    has_last_ = true;
  }

 private:
  struct Seen {
    int species = 0;
    double mass = 0;
  };
  void save_state(BinaryWriter& w) const override {
    std::vector<std::int64_t> ids;
    std::vector<int> sp;
    std::vector<double> m;
    for (const auto& [id, p] : inside_) ids.push_back(id), sp.push_back(p.species), m.push_back(p.mass);
    w.put_vector(ids);
    w.put_vector(sp);
    w.put_vector(m);
    w.put_vector(std::vector<std::int64_t>(done_.begin(), done_.end()));
    w.put_vector(per_species_);
    w.put(total_);
    w.put(fines_total_);
    w.put(last_time_);
    w.put(has_last_);
  }
  void load_state(BinaryReader& r) override {
    std::vector<std::int64_t> ids, done;
    std::vector<int> sp;
    std::vector<double> m;
    r.get_vector(ids);
    r.get_vector(sp);
    r.get_vector(m);
    inside_.clear();
    for (std::size_t k = 0; k < ids.size(); ++k) inside_[ids[k]] = {sp[k], m[k]};
    r.get_vector(done);
    done_ = std::set<std::int64_t>(done.begin(), done.end());
    r.get_vector(per_species_);
    r.get(total_);
    r.get(fines_total_);
    r.get(last_time_);
    r.get(has_last_);
  }
  std::map<std::int64_t, Seen> inside_;
  std::set<std::int64_t> done_;
  std::vector<double> per_species_;
  double total_ = 0, fines_total_ = 0, last_time_ = 0;
  bool has_last_ = false;
};

}  // namespace

std::unique_ptr<Probe> make_flow_probe(const ProbeSpec& spec, const std::string& dir) {
  switch (spec.measure) {
    case Measure::Annuli: return std::make_unique<AnnuliProbe>(spec, dir);
    case Measure::RadialArea: return std::make_unique<RadialAreaProbe>(spec, dir);
    case Measure::FlowingLayer: return std::make_unique<FlowingLayerProbe>(spec, dir);
    case Measure::Discharge: return std::make_unique<DischargeProbe>(spec, dir);
    default: return nullptr;
  }
}

}  // namespace demix
