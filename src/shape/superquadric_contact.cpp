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
  // Two batches: pairs that touched at the last step (Newton on the lanes),
  // pairs that were apart (the separating axis on the lanes).
  struct Batch {
    growth::LanePair pair[kLanes];
    Vec3 normal[kLanes];
    std::size_t which[kLanes];
    int filled = 0;
  } touching, apart;
  auto flush_touching = [&] {
    growth::LaneSolution solution[kLanes];
    growth::solve_on_lanes(touching.pair, touching.filled, solution);
    for (int l = 0; l < touching.filled; ++l) {
      const std::size_t k = touching.which[l];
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
      growth::contact_at(i[k], touching.pair[l].b_centre, s.x, s.mu, s.value_a, s.value_b, s.grad_a, s.grad_b, false,
                         warm[k], out[k]);
    }
    touching.filled = 0;
  };
  auto flush_apart = [&] {
    double hsum[kLanes], gap[kLanes];
    growth::separation_on_lanes(apart.pair, apart.normal, apart.filled, hsum, gap);
    for (int l = 0; l < apart.filled; ++l) {
      const std::size_t k = apart.which[l];
      if (hsum[l] <= gap[l]) {
        out[k] = PairContact{};
        out[k].counts.evaluations = 2;
        out[k].counts.on_lanes = true;
        growth::apart_on_axis(i[k].rotation, apart.normal[l], hsum[l], gap[l], warm[k], out[k]);
      } else {
        out[k] = boxes_overlap(bounding_box(i[k]), bounding_box(j[k])) ? superquadric_contact(i[k], j[k], warm[k])
                                                                         : PairContact{};
        out[k].counts.evaluations += 2;
      }
    }
    apart.filled = 0;
  };
  for (std::size_t k = 0; k < count; ++k) {
    if (!warm[k] || !lanes_take(i[k], j[k], *warm[k])) {
      out[k] = superquadric_contact(i[k], j[k], warm[k]);
      continue;
    }
    const PlacedSuperquadric b = in_frame_of(i[k], j[k]);
    const bool was_touching = warm[k]->has_midway && warm[k]->growth < 1;
    Batch& batch = was_touching ? touching : apart;
    batch.pair[batch.filled] = {i[k].shape, j[k].shape, b.centre, b.rotation, warm[k]->midway_in_i, warm[k]->mu};
    batch.normal[batch.filled] = warm[k]->normal_in_i;
    batch.which[batch.filled++] = k;
    if (batch.filled == static_cast<int>(kLanes)) was_touching ? flush_touching() : flush_apart();
  }
  if (touching.filled > 0) flush_touching();
  if (apart.filled > 0) flush_apart();
}

}  // namespace demix
