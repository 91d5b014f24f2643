// Probes of the contact network: statistics by contact type and rose
// diagrams (studies 003, 004), force chains for ParaView, and trajectories.
#include <algorithm>
#include <unordered_map>

#include <fmt/format.h>

#include "io/vtk_writer.hpp"
#include "measure/contacts.hpp"
#include "measure/probe.hpp"
#include "measure/probes_internal.hpp"

namespace demix {
namespace {

class ContactsProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    const ContactStats c = contact_stats(s);
    std::string header = "time_s,particles,pair_contacts,wall_contacts,coordination,coordination_with_walls";
    for (int a = 0; a < c.species_count; ++a)
      for (int b = a; b < c.species_count; ++b)
        header += fmt::format(",contacts_{0}-{1},mean_normal_force_{0}-{1}_N", species_name(s, a), species_name(s, b));
    for (int a = 0; a < c.species_count; ++a)
      for (int w = 0; w < c.wall_count; ++w) {
        const std::string wn = w < static_cast<int>(s.wall_names.size()) ? s.wall_names[w] : fmt::format("wall{}", w);
        header += fmt::format(",contacts_{0}-wall:{1},mean_normal_force_{0}-wall:{1}_N", species_name(s, a), wn);
      }
    auto& k = sink("", header);
    k.out() << fmt::format("{:.9g},{},{},{},{:.9g},{:.9g}", s.time, c.particles, c.pair_contacts, c.wall_contacts,
                           c.coordination, c.coordination_with_walls);
    for (int a = 0; a < c.species_count; ++a)
      for (int b = a; b < c.species_count; ++b)
        k.out() << fmt::format(",{},{:.9g}", c.pair_count[static_cast<std::size_t>(a * c.species_count + b)],
                               c.mean_pair_force(a, b));
    for (int a = 0; a < c.species_count; ++a)
      for (int w = 0; w < c.wall_count; ++w)
        k.out() << fmt::format(",{},{:.9g}", c.wall_count_by[static_cast<std::size_t>(a * c.wall_count + w)],
                               c.mean_wall_force(a, w));
    k.end_row();
    const RoseDiagram r = rose_diagram(s, spec_.plane_u, spec_.plane_v, spec_.rose_bins, spec_.with_walls);
    auto& rk = sink("_rose", "time_s,angle_low_deg,angle_high_deg,share,mean_normal_force_N");
    for (int b = 0; b < spec_.rose_bins; ++b) {
      rk.out() << fmt::format("{:.9g},{:.6g},{:.6g},{:.9g},{:.9g}", s.time, b * r.bin_degrees, (b + 1) * r.bin_degrees,
                              r.share[b], r.mean_force[b]);
      rk.end_row();
    }
  }
};

// Strong force network (Radjai et al. 1998): contacts carrying more than
// force_factor times the mean normal force, as VTK lines between the centres.
class ForceChainsProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    double mean = 0;
    for (const ContactRecord& c : s.contacts) mean += c.normal_force;
    if (!s.contacts.empty()) mean /= static_cast<double>(s.contacts.size());
    const double threshold = spec_.force_factor * mean;
    std::vector<ContactRecord> strong;
    for (const ContactRecord& c : s.contacts)
      if (c.normal_force > threshold && (spec_.with_walls || !c.with_wall())) strong.push_back(c);
    const std::size_t n = strong.size();
    const std::string file = fmt::format("{}_{:06}.vtp", spec_.name, frame_);
    write_contacts_vtp(dir_ + "/" + file, s, strong);
    entries_.push_back({s.time, file, 0});
    write_pvd(path(".pvd"), entries_);
    ++frame_;
    auto& k = sink("", "time_s,file,contacts,strong_contacts,mean_normal_force_N,threshold_N");
    k.out() << fmt::format("{:.9g},{},{},{},{:.9g},{:.9g}", s.time, file, s.contacts.size(), n, mean, threshold);
    k.end_row();
  }

 private:
  void save_state(BinaryWriter& w) const override {
    w.put(frame_);
    w.put<std::uint64_t>(entries_.size());
    for (const PvdEntry& e : entries_) {
      w.put(e.time);
      w.put_string(e.file);
    }
  }
  void load_state(BinaryReader& r) override {
    r.get(frame_);
    entries_.resize(r.get<std::uint64_t>());
    for (PvdEntry& e : entries_) {
      r.get(e.time);
      e.file = r.get_string();
    }
  }
  int frame_ = 0;
  std::vector<PvdEntry> entries_;
};

class TrajectoriesProbe : public Probe {
 public:
  using Probe::Probe;
  void sample(const Snapshot& s) override {
    auto& k = sink("", "time_s,id,species,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s");
    std::unordered_map<std::int64_t, std::size_t> at;
    for (std::size_t i = 0; i < s.size(); ++i) at[s.id[i]] = i;
    for (std::int64_t id : spec_.ids) {
      const auto it = at.find(id);
      if (it == at.end()) continue;  // not inserted yet, or gone
      const std::size_t i = it->second;
      k.out() << fmt::format("{:.9g},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", s.time, id,
                             species_name(s, s.species[i]), s.x[i].x, s.x[i].y, s.x[i].z, s.v[i].x, s.v[i].y,
                             s.v[i].z);
      k.end_row();
    }
  }
};

}  // namespace

std::unique_ptr<Probe> make_contact_probe(const ProbeSpec& spec, const std::string& dir) {
  switch (spec.measure) {
    case Measure::Contacts: return std::make_unique<ContactsProbe>(spec, dir);
    case Measure::ForceChains: return std::make_unique<ForceChainsProbe>(spec, dir);
    case Measure::Trajectories: return std::make_unique<TrajectoriesProbe>(spec, dir);
    default: return nullptr;
  }
}

}  // namespace demix
