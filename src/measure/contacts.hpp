#pragma once
// Contact statistics (studies 003 and 004): coordination number, contact
// counts and mean normal force by contact type, rose diagrams of contact
// normals and of the mean normal force per direction.
#include <vector>

#include "measure/snapshot.hpp"

namespace demix {

struct ContactStats {
  int species_count = 0, wall_count = 0;
  std::size_t particles = 0, pair_contacts = 0, wall_contacts = 0;
  // Z = 2 N_c / N_p over particle-particle contacts (study 004); the second
  // also counts each wall contact once.
  double coordination = 0, coordination_with_walls = 0;
  // [a * species_count + b] with a <= b: contacts between species a and b and
  // the sum of their normal forces.
  std::vector<std::size_t> pair_count;
  std::vector<double> pair_force;
  // [a * wall_count + w]: contacts of species a with wall w.
  std::vector<std::size_t> wall_count_by;
  std::vector<double> wall_force;
  double mean_pair_force(int a, int b) const;
  double mean_wall_force(int a, int w) const;
};
ContactStats contact_stats(const Snapshot& s);

// Contact normals projected on the plane of unit vectors (u, v): the angle
// atan2(n.v, n.u), binned over [0, 360) degrees. A normal has no sign, so
// each contact counts half in its bin and half in the opposite one.
// `share[k]` is the share of contacts in bin k (the shares sum to 1),
// `mean_force[k]` the mean normal force of the contacts there (N).
struct RoseDiagram {
  std::vector<double> share;
  std::vector<double> mean_force;
  double bin_degrees = 0;
};
RoseDiagram rose_diagram(const Snapshot& s, Vec3 u, Vec3 v, int bins, bool with_walls);

}  // namespace demix
