#include "shape/superquadric_contact.hpp"


#include "shape/growth_distance.hpp"
#include "shape/growth_lanes.hpp"

namespace demix {

PairContact superquadric_contact(const PlacedSuperquadric& i, const PlacedSuperquadric& j, PairWarmStart* warm) {
  if (!bounding_spheres_overlap(i, j)) return {};
  return growth::solve<PlacedSuperquadric>(i, j, warm);
}

PairContact superquadric_sphere_contact(const PlacedSuperquadric& i, const PlacedSphere& j, PairWarmStart* warm) {
  const double r = i.bounding_radius() + j.radius;
  if (norm2(i.centre - j.centre) >= r * r) return {};
  return growth::solve<PlacedSphere>(i, j, warm);
}

void superquadric_contacts(const PlacedSuperquadric* i, const PlacedSuperquadric* j, PairWarmStart* const* warm,
                           std::size_t count, PairContact* out) {
  growth::LanePair lane[kLanes];
  growth::LaneSolution solution[kLanes];
  std::size_t which[kLanes];
  int filled = 0;
  auto flush = [&] {
    growth::solve_on_lanes(lane, filled, solution);
    for (int l = 0; l < filled; ++l) {
      const std::size_t k = which[l];
      const growth::LaneSolution& s = solution[l];
      if (!s.solved) {
        out[k] = superquadric_contact(i[k], j[k], warm[k]);  // from the same warm start: the lanes left it alone
        out[k].counts.iterations += s.iterations;
        out[k].counts.evaluations += s.evaluations;
        continue;
      }
      out[k] = PairContact{};
      out[k].counts.iterations = s.iterations;
      out[k].counts.evaluations = s.evaluations;
      out[k].counts.on_lanes = true;
      growth::contact_at(i[k], lane[l].b_centre, s.x, s.mu, s.value_a, s.value_b, s.grad_a, s.grad_b, false, warm[k],
                         out[k]);
    }
    filled = 0;
  };
  for (std::size_t k = 0; k < count; ++k) {
    if (!warm[k] || !lanes_take(i[k], j[k], *warm[k])) {
      out[k] = superquadric_contact(i[k], j[k], warm[k]);
      continue;
    }
    const PlacedSuperquadric b = in_frame_of(i[k], j[k]);
    lane[filled] = {i[k].shape, j[k].shape, b.centre, b.rotation, warm[k]->midway_in_i, warm[k]->mu};
    which[filled++] = k;
    if (filled == static_cast<int>(kLanes)) flush();
  }
  if (filled > 0) flush();
}

}  // namespace demix
