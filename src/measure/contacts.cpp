#include "measure/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace demix {

double ContactStats::mean_pair_force(int a, int b) const {
  const std::size_t k = static_cast<std::size_t>(std::min(a, b) * species_count + std::max(a, b));
  return pair_count[k] ? pair_force[k] / static_cast<double>(pair_count[k]) : 0.0;
}

double ContactStats::mean_wall_force(int a, int w) const {
  const std::size_t k = static_cast<std::size_t>(a * wall_count + w);
  return wall_count_by[k] ? wall_force[k] / static_cast<double>(wall_count_by[k]) : 0.0;
}

ContactStats contact_stats(const Snapshot& s) {
  ContactStats c;
  c.species_count = static_cast<int>(s.species_names.size());
  for (int sp : s.species) c.species_count = std::max(c.species_count, sp + 1);
  c.wall_count = static_cast<int>(s.wall_names.size());
  for (const ContactRecord& r : s.contacts)
    if (r.with_wall()) c.wall_count = std::max(c.wall_count, r.wall() + 1);
  const auto ns = static_cast<std::size_t>(c.species_count);
  c.pair_count.assign(ns * ns, 0);
  c.pair_force.assign(ns * ns, 0.0);
  c.wall_count_by.assign(ns * static_cast<std::size_t>(c.wall_count), 0);
  c.wall_force.assign(c.wall_count_by.size(), 0.0);
  c.particles = s.size();
  for (const ContactRecord& r : s.contacts) {
    const int a = s.species[r.i];
    if (r.with_wall()) {
      ++c.wall_contacts;
      const std::size_t k = static_cast<std::size_t>(a * c.wall_count + r.wall());
      ++c.wall_count_by[k];
      c.wall_force[k] += r.normal_force;
    } else {
      ++c.pair_contacts;
      const int b = s.species[r.j];
      const std::size_t k = static_cast<std::size_t>(std::min(a, b) * c.species_count + std::max(a, b));
      ++c.pair_count[k];
      c.pair_force[k] += r.normal_force;
    }
  }
  if (c.particles) {
    c.coordination = 2.0 * static_cast<double>(c.pair_contacts) / static_cast<double>(c.particles);
    c.coordination_with_walls =
        (2.0 * static_cast<double>(c.pair_contacts) + static_cast<double>(c.wall_contacts)) /
        static_cast<double>(c.particles);
  }
  return c;
}

RoseDiagram rose_diagram(const Snapshot& s, Vec3 u, Vec3 v, int bins, bool with_walls) {
  RoseDiagram r;
  r.bin_degrees = 360.0 / bins;
  r.share.assign(static_cast<std::size_t>(bins), 0.0);
  std::vector<double> force(static_cast<std::size_t>(bins), 0.0), weight(static_cast<std::size_t>(bins), 0.0);
  double total = 0;
  for (const ContactRecord& c : s.contacts) {
    if (c.with_wall() && !with_walls) continue;
    const double pu = dot(c.normal, u), pv = dot(c.normal, v);
    if (pu == 0 && pv == 0) continue;  // normal perpendicular to the plane
    for (double flip : {0.0, std::numbers::pi}) {
      double phi = std::atan2(pv, pu) + flip;
      phi = std::fmod(phi + 4 * std::numbers::pi, 2 * std::numbers::pi);
      const int k = std::min(bins - 1, static_cast<int>(phi / (2 * std::numbers::pi) * bins));
      weight[k] += 0.5;
      force[k] += 0.5 * c.normal_force;
    }
    total += 1;
  }
  for (int k = 0; k < bins; ++k) {
    r.share[k] = total > 0 ? weight[k] / total : 0;
    r.mean_force.push_back(weight[k] > 0 ? force[k] / weight[k] : 0);
  }
  return r;
}

}  // namespace demix
