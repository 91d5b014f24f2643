#include "shape/superquadric_contact.hpp"

#include <algorithm>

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

namespace {

// The lanes' start: the last solution moved on by its last change, a
// first-order prediction of this step's (the bodies move little between
// steps, so Newton's quadratic convergence then needs one iteration where
// the last solution itself needed two).
Vec3 predicted_midway(const PairWarmStart& w) {
  return w.midway_in_i + Vec3{double(w.drift[0]), double(w.drift[1]), double(w.drift[2])};
}
double predicted_mu(const PairWarmStart& w) { return std::clamp(w.mu + double(w.mu_drift), 1e-9, 1 - 1e-9); }

// The lanes' description of the pair (i, j) with j seen in i's frame (the
// numbers of in_frame_of), written field by field into its batch's slot: a
// LanePair built whole and then copied made the copy's wide loads wait for
// the narrow stores that had just built it (a store-forwarding stall).
void fill_common(const PlacedSuperquadric& i, const Vec3& j_centre, const PairWarmStart& w, growth::LanePair& out) {
  out.a = i.shape;
  out.b_centre = transpose_times(i.rotation, j_centre - i.centre);
  out.midway = predicted_midway(w);
  out.mu = predicted_mu(w);
}
void fill_lane_pair(const PlacedSuperquadric& i, const PlacedSuperquadric& j, const PairWarmStart& w,
                    growth::LanePair& out) {
  fill_common(i, j.centre, w, out);
  out.b = j.shape;
  out.b_radius = 0.0;
  out.b_rotation = transpose(i.rotation) * j.rotation;
}
void fill_lane_pair(const PlacedSuperquadric& i, const PlacedSphere& j, const PairWarmStart& w, growth::LanePair& out) {
  fill_common(i, j.centre, w, out);
  out.b = nullptr;
  out.b_radius = j.radius;
  out.b_rotation = Mat3::identity();
}

PairContact scalar_contact(const PlacedSuperquadric& i, const PlacedSuperquadric& j, PairWarmStart* w) {
  return superquadric_contact(i, j, w);
}
PairContact scalar_contact(const PlacedSuperquadric& i, const PlacedSphere& j, PairWarmStart* w) {
  return superquadric_sphere_contact(i, j, w);
}

// Where the last step's axis no longer separates the pair: the oriented
// boxes (for two superquadrics), then the scalar solver.
PairContact after_axis(const PlacedSuperquadric& i, const PlacedSuperquadric& j, PairWarmStart* w) {
  return boxes_overlap(bounding_box(i), bounding_box(j)) ? superquadric_contact(i, j, w) : PairContact{};
}
PairContact after_axis(const PlacedSuperquadric& i, const PlacedSphere& j, PairWarmStart* w) {
  return superquadric_sphere_contact(i, j, w);
}

// Whether the lanes' last separation proof of a pair apart at the last step
// still holds at the bodies' new poses, without a support evaluation. The
// proof was hsum <= gap on an axis n fixed in i's frame, hsum = h_i(-n) +
// h_j(n); h_i(-n) has not changed, and h_j, the support function of a body
// inside a ball of radius r_j about its centre, changes by at most r_j |du|
// when its direction turns by du in j's frame. So
//   h_i(-n) + h_j(n) <= hsum_0 + r_j |n_j - n_j0|
// (n_j0 stored as floats: 1e-6 covers their rounding), and the pair is apart
// when that reaches no further than this step's gap along n. A margin of 1e-9
// of the reach keeps the answer the one the full test gives in its own
// round-off; the contact is then the full test's (apart, the same axis), with
// gap / reach as its lower bound on sigma*.
// How far j's reach along the kept axis can have grown since the proof: as
// it turned (a sphere's support does not turn).
double turned_reach(const PlacedSuperquadric& i, const PlacedSuperquadric& j, const PairWarmStart& w) {
  const Vec3 n_j = transpose_times(j.rotation, i.rotation * w.normal_in_i);
  return j.bounding_radius() * (norm(n_j - Vec3{w.axis_in_j[0], w.axis_in_j[1], w.axis_in_j[2]}) + 1e-6);
}
double turned_reach(const PlacedSuperquadric&, const PlacedSphere&, const PairWarmStart&) { return 0; }

// The proof's gap and reach along its axis at the bodies' new poses.
template <class B>
bool proof_holds(const PlacedSuperquadric& i, const B& j, const PairWarmStart& w, double& gap, double& reach) {
  if (!(w.apart_reach > 0)) return false;
  gap = -dot(w.normal_in_i, transpose_times(i.rotation, j.centre - i.centre));
  reach = w.apart_reach * (1 + 1e-9) + turned_reach(i, j, w);
  return reach <= gap;
}

template <class B>
bool still_apart(const PlacedSuperquadric& i, const B& j, const PairWarmStart& w, PairContact& out) {
  double gap, reach;
  if (!proof_holds(i, j, w, gap, reach)) return false;
  out = PairContact{};
  out.normal = i.rotation * w.normal_in_i;
  out.growth = gap / reach;
  out.counts.on_lanes = true;
  return true;
}
// Records the lanes' proof for still_apart.
void record_proof(const PlacedSuperquadric& i, const PlacedSuperquadric& j, double hsum, PairWarmStart& w) {
  const Vec3 n_j = transpose_times(j.rotation, i.rotation * w.normal_in_i);
  for (int k = 0; k < 3; ++k) w.axis_in_j[k] = static_cast<float>(n_j[k]);
  w.apart_reach = hsum;
}
void record_proof(const PlacedSuperquadric&, const PlacedSphere&, double hsum, PairWarmStart& w) { w.apart_reach = hsum; }

template <class B>
void contacts_on_lanes(const PlacedSuperquadric* i, const B* j, PairWarmStart* const* warm, std::size_t count,
                       PairContact* out) {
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
        out[k] = scalar_contact(i[k], j[k], warm[k]);  // from the same warm start: the lanes left it alone
        out[k].counts.iterations += s.iterations;
        out[k].counts.evaluations += s.evaluations;
        continue;
      }
      out[k] = PairContact{};
      out[k].counts.iterations = s.iterations;
      out[k].counts.evaluations = s.evaluations;
      out[k].counts.on_lanes = true;
      growth::place_contact(i[k], s.x, s.mu, s.local, false, warm[k], out[k]);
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
        record_proof(i[k], j[k], hsum[l], *warm[k]);
      } else {
        out[k] = after_axis(i[k], j[k], warm[k]);
        out[k].counts.evaluations += 2;
      }
    }
    apart.filled = 0;
  };
  for (std::size_t k = 0; k < count; ++k) {
    // The bounding spheres first, as the scalar calls take them.
    const double reach = i[k].bounding_radius() + j[k].bounding_radius();
    if (!warm[k] || !lanes_take(i[k], j[k], *warm[k]) || !(norm2(i[k].centre - j[k].centre) < reach * reach)) {
      out[k] = scalar_contact(i[k], j[k], warm[k]);
      continue;
    }
    const bool was_touching = warm[k]->has_midway && warm[k]->growth < 1;
    if (!was_touching && still_apart(i[k], j[k], *warm[k], out[k])) continue;
    Batch& batch = was_touching ? touching : apart;
    fill_lane_pair(i[k], j[k], *warm[k], batch.pair[batch.filled]);
    batch.normal[batch.filled] = warm[k]->normal_in_i;
    batch.which[batch.filled++] = k;
    if (batch.filled == static_cast<int>(kLanes)) was_touching ? flush_touching() : flush_apart();
  }
  if (touching.filled > 0) flush_touching();
  if (apart.filled > 0) flush_apart();
}

}  // namespace

namespace {
template <class B>
bool proof_before_batch(const PlacedSuperquadric& i, const B& j, const PairWarmStart& warm) {
  const double reach = i.bounding_radius() + j.bounding_radius();
  double gap, proof_reach;
  return !(warm.has_midway && warm.growth < 1) && norm2(i.centre - j.centre) < reach * reach &&
         proof_holds(i, j, warm, gap, proof_reach);
}
}  // namespace

bool lanes_proof_holds(const PlacedSuperquadric& i, const PlacedSuperquadric& j, const PairWarmStart& warm) {
  return proof_before_batch(i, j, warm);
}
bool lanes_proof_holds(const PlacedSuperquadric& i, const PlacedSphere& j, const PairWarmStart& warm) {
  return proof_before_batch(i, j, warm);
}

void superquadric_contacts(const PlacedSuperquadric* i, const PlacedSuperquadric* j, PairWarmStart* const* warm,
                           std::size_t count, PairContact* out) {
  contacts_on_lanes(i, j, warm, count, out);
}

void superquadric_sphere_contacts(const PlacedSuperquadric* i, const PlacedSphere* j, PairWarmStart* const* warm,
                                  std::size_t count, PairContact* out) {
  contacts_on_lanes(i, j, warm, count, out);
}

}  // namespace demix
