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

using V3 = Vec3T<Lanes>;

// touching_on_lanes (header): the lanes' solutions placed in the world as
// place_contact places one (the same operations in the same order, so the
// same bits), the warm starts updated as it updates them.
template <class B>
void touching_impl(const PlacedSuperquadric* const* i, const B* const* j, PairWarmStart* const* warm, int count,
                   TouchingLanes& out) {
  thread_local growth::LanePair lanes[kLanes];
  for (int l = 0; l < count; ++l) fill_lane_pair(*i[l], *j[l], *warm[l], lanes[l]);
  growth::LaneSolutions s;
  growth::solve_on_lanes(lanes, count, s);
  auto pick = [count](std::size_t l) { return std::min(static_cast<int>(l), count - 1); };
  Lanes rot[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rot[r][c] = Lanes([&](auto l) { return i[pick(l)]->rotation(r, c); });
  const V3 centre = gather_lanes([&](std::size_t l) { return &i[pick(l)]->centre; });
  auto turn = [&](const V3& v) {  // Mat3 * Vec3's order
    return V3{rot[0][0] * v.x + rot[0][1] * v.y + rot[0][2] * v.z, rot[1][0] * v.x + rot[1][1] * v.y + rot[1][2] * v.z,
              rot[2][0] * v.x + rot[2][1] * v.y + rot[2][2] * v.z};
  };
  const growth::LocalContactT<Lanes>& c = s.local;
  out.count = count;
  out.solved = s.solved;
  out.normal = turn(c.normal);
  out.midway = centre + turn(s.x);
  out.growth = c.sigma;
  out.slope = c.slope;
  out.point_i = centre + turn(c.pa);
  out.point_j = centre + turn(c.pb);
  out.overlap = c.overlap;
  out.point = centre + turn(c.point);
  for (int l = 0; l < count; ++l) {
    NarrowPhaseCounts& counts = out.counts[l];
    const int iterations = static_cast<int>(s.iterations[l]), evaluations = static_cast<int>(s.evaluations[l]);
    if (!s.solved[l]) {
      // From the same warm start: the lanes left it alone.
      PairContact& f = out.fallback[l];
      f = scalar_contact(*i[l], *j[l], warm[l]);
      f.counts.iterations += iterations;
      f.counts.evaluations += evaluations;
      counts = f.counts;
      continue;
    }
    counts = NarrowPhaseCounts{};
    counts.iterations = iterations;
    counts.evaluations = evaluations;
    counts.on_lanes = true;
    const double sigma = c.sigma[l];
    growth::remember_solution({s.x.x[l], s.x.y[l], s.x.z[l]}, s.mu[l], {c.normal.x[l], c.normal.y[l], c.normal.z[l]},
                              sigma, sigma < 1, *warm[l]);
  }
}

template <class B>
void contacts_on_lanes(const PlacedSuperquadric* i, const B* j, PairWarmStart* const* warm, std::size_t count,
                       PairContact* out) {
  // Two batches: pairs that touched at the last step (Newton on the lanes),
  // pairs that were apart (the separating axis on the lanes).
  struct {
    std::size_t which[kLanes];
    int filled = 0;
  } touching;
  struct {
    growth::LanePair pair[kLanes];
    Vec3 normal[kLanes];
    std::size_t which[kLanes];
    int filled = 0;
  } apart;
  auto flush_touching = [&] {
    const PlacedSuperquadric* first[kLanes];
    const B* second[kLanes];
    PairWarmStart* warms[kLanes];
    for (int l = 0; l < touching.filled; ++l) {
      const std::size_t k = touching.which[l];
      first[l] = &i[k];
      second[l] = &j[k];
      warms[l] = warm[k];
    }
    thread_local TouchingLanes solved;
    touching_impl(first, second, warms, touching.filled, solved);
    for (int l = 0; l < touching.filled; ++l) out[touching.which[l]] = solved.contact(l);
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
    if (touched_last_step(*warm[k])) {
      touching.which[touching.filled++] = k;
      if (touching.filled == static_cast<int>(kLanes)) flush_touching();
      continue;
    }
    if (still_apart(i[k], j[k], *warm[k], out[k])) continue;
    fill_lane_pair(i[k], j[k], *warm[k], apart.pair[apart.filled]);
    apart.normal[apart.filled] = warm[k]->normal_in_i;
    apart.which[apart.filled++] = k;
    if (apart.filled == static_cast<int>(kLanes)) flush_apart();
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
  return !touched_last_step(warm) && norm2(i.centre - j.centre) < reach * reach &&
         proof_holds(i, j, warm, gap, proof_reach);
}
}  // namespace

bool lanes_proof_holds(const PlacedSuperquadric& i, const PlacedSuperquadric& j, const PairWarmStart& warm) {
  return proof_before_batch(i, j, warm);
}
bool lanes_proof_holds(const PlacedSuperquadric& i, const PlacedSphere& j, const PairWarmStart& warm) {
  return proof_before_batch(i, j, warm);
}

PairContact TouchingLanes::contact(int l) const {
  if (!solved[l]) return fallback[l];
  PairContact c;
  c.growth = growth[l];
  c.touching = c.growth < 1;
  auto at = [l](const Vec3T<Lanes>& v) { return Vec3{v.x[l], v.y[l], v.z[l]}; };
  c.normal = at(normal);
  c.midway = at(midway);
  c.gauge_slope = slope[l];
  c.point_i = at(point_i);
  c.point_j = at(point_j);
  c.overlap = overlap[l];
  c.point = at(point);
  c.counts = counts[l];
  return c;
}

void touching_on_lanes(const PlacedSuperquadric* const* i, const PlacedSuperquadric* const* j,
                       PairWarmStart* const* warm, int count, TouchingLanes& out) {
  touching_impl(i, j, warm, count, out);
}
void touching_on_lanes(const PlacedSuperquadric* const* i, const PlacedSphere* const* j, PairWarmStart* const* warm,
                       int count, TouchingLanes& out) {
  touching_impl(i, j, warm, count, out);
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
