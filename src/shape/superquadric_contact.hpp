#pragma once
// Contact detection between a superquadric and another convex body (a
// superquadric, a sphere), robust at every pose and bounded in work.
//
// Definition. Scale both bodies about their centres by a common factor
// sigma: they just touch at sigma* (the growth distance of Ong & Gilbert,
// IEEE Trans. Robotics 12, 1996), at the midway point X where the two scaled
// surfaces have opposite normals: Podlozhnyuk, Pirker & Kloss (2017)'s
// contact point, which LIGGGHTS and MercuryDPM solve for. sigma* < 1 exactly
// when the bodies overlap. The contact normal n is the common normal there,
// pointing from body j towards body i (as ContactGeometry's normal, from j to
// i); the witness points are each body's extreme point along the normal
// (point_i: i's extreme point towards j, where i's normal is -n; point_j:
// j's towards i, normal +n), the overlap is their distance along n,
//   delta = h_i(-n) + h_j(n) - n . (c_i - c_j)  (> 0 when touching),
// the overlap of the two bodies' projections on the normal, and the contact
// point is the midway point moved along the normal to halfway between the
// witness points (on a flat face or a straight edge of a blocky body the
// witness points can slide along it with round-off, the midway point does
// not). For two spheres this is the sphere contact exactly
// (normal along the centre line, delta = r_i + r_j - d, point at
// r_i - delta/2 from i's centre).
//
// Witness points and overlap come from the solution by the homothety that
// maps the scaled bodies onto the real ones (p_i = c_i + (X - c_i) / sigma),
// so delta = (1 / sigma - 1) n . (c_i - c_j), positive exactly when sigma < 1.
//
// Method. sigma* = min over X of max(g_i(X), g_j(X)), a convex problem with a
// unique solution (no local minima to get stuck in), written with the gauges
// g (homogeneous of degree 1, well scaled at every n). Its optimality
// conditions mu grad g_i + (1 - mu) grad g_j = 0, g_i = g_j (mu in (0, 1))
// are solved by Newton's method on the symmetric 4x4 system, from the
// previous step's solution (a warm start kept by the caller) or from the
// closed-form solution on the segment between the centres (exact for
// spheres), with a Levenberg regularisation, a step cap and a backtracking
// line search on the residual. At the flat faces of large n the system is
// nearly singular along the faces: there the solution's position along the
// face is poorly determined, but sigma and the normal are not, and the
// convergence test is on those. A pose where Newton stalls falls back to the
// ellipsoid method on max(g_i, g_j) (Shor; Bland, Goldfarb & Todd, Oper. Res.
// 29, 1981), which converges for every convex problem in a known number of
// steps, then a Newton polish. Separated pairs leave early through a
// separating-axis test on the current normal (cheapest with the warm start).
#include <cstddef>
#include <cstdint>

#include "core/lanes.hpp"
#include "shape/convex_body.hpp"
#include "shape/oriented_box.hpp"

namespace demix {

// Work done by one call, for the benchmark's counts.
struct NarrowPhaseCounts {
  std::int32_t iterations = 0;   // Newton iterations (and 1D iterations for walls)
  std::int32_t evaluations = 0;  // gauge or support evaluations of either body
  std::int32_t fallback_iterations = 0;  // ellipsoid-method steps (0 unless Newton stalled)
  bool converged = true;         // false: the iteration caps were hit; the best point found is reported
  bool on_lanes = false;         // solved on the SIMD lanes (superquadric_contacts, touching_on_lanes)
};

// Kept by the caller per pair, from one step to the next (a small value):
// the last midway point and normal in body i's frame, so they follow i's
// motion. A default-constructed one means "no history".
struct PairWarmStart {
  Vec3 midway_in_i;
  Vec3 normal_in_i;
  double mu = 0.5;
  double growth = 0;        // sigma* of the last call
  bool has_midway = false;  // a solution of the last call
  bool has_normal = false;  // a normal (a separating axis when the pair was apart)
  // The last call's change of the midway point and multiplier, when the pair
  // touched at both of the last two calls (0 otherwise: set so by the calls
  // that find it apart, and by ShapePairForces when the bounding spheres are
  // apart and no call is made): the SIMD lanes start
  // from midway_in_i + drift (superquadric_contacts, touching_on_lanes). Floats: a prediction
  // needs no more, and the pair's record stays small.
  float drift[3] = {0, 0, 0};
  float mu_drift = 0;
  // The last separation proof on the lanes (0: none since): its reach
  // hsum = h_i(-n) + h_j(n) on normal_in_i, and that axis in j's frame.
  // While j's centre stays far enough along the axis, the proof still holds
  // without a support evaluation (superquadric_contacts: still_apart).
  float axis_in_j[3] = {0, 0, 0};
  double apart_reach = 0;

  void forget_drift() { drift[0] = drift[1] = drift[2] = mu_drift = 0; }
};

struct PairContact {
  bool touching = false;
  Vec3 normal;        // unit, from body j towards body i
  double overlap = 0; // delta > 0 when touching (when not touching: the projection overlap on the last normal, <= 0 or not meaningful)
  Vec3 point;         // contact point: X moved along the normal to halfway between point_i and point_j
  Vec3 point_i, point_j;
  double growth = 0;  // sigma* when touching (< 1); when not, a lower bound >= 1 on it from a separating axis (0: rejected by the bounding spheres)
  Vec3 midway;        // X
  double gauge_slope = 0;  // |grad g_i| at X (i the superquadric), for the force's magnitude
  NarrowPhaseCounts counts;
};

// Superquadric i against superquadric j. warm may be null (no warm start).
PairContact superquadric_contact(const PlacedSuperquadric& i, const PlacedSuperquadric& j, PairWarmStart* warm);
// Superquadric i against sphere j (swap and flip the normal for the other order).
PairContact superquadric_sphere_contact(const PlacedSuperquadric& i, const PlacedSphere& j, PairWarmStart* warm);

// Whether superquadric_contacts takes the pair i, j on the SIMD lanes
// (shape/growth_lanes.hpp): two superquadrics of equal exponents (n1 = n2),
// distinct centres, with a normal from the last step (warm start).
inline bool lanes_take(const PlacedSuperquadric& i, const PlacedSuperquadric& j, const PairWarmStart& warm) {
  return warm.has_normal && i.shape->equal_exponents && j.shape->equal_exponents && !(i.centre == j.centre);
}
// The same for a superquadric and a sphere (superquadric_sphere_contacts).
inline bool lanes_take(const PlacedSuperquadric& i, const PlacedSphere& j, const PairWarmStart& warm) {
  return warm.has_normal && i.shape->equal_exponents && !(i.centre == j.centre);
}
// Whether superquadric_contacts would find a pair that lanes_take apart at
// once, without a batch: it was apart at the last step, its bounding spheres
// overlap, and the lanes' last separation proof still holds (a third of the
// settled superquadric bed's calls). Such a pair is apart, touching nothing:
// the caller need not pass it in. Asked only of pairs that lanes_take (the
// caller checks that first, as superquadric_contacts does).
bool lanes_proof_holds(const PlacedSuperquadric& i, const PlacedSuperquadric& j, const PairWarmStart& warm);
bool lanes_proof_holds(const PlacedSuperquadric& i, const PlacedSphere& j, const PairWarmStart& warm);
// superquadric_contact(i[k], j[k], warm[k]) for k < count, the pairs that
// lanes_take on the SIMD lanes, kLanes at a time:
// - those that touched at the last step through the Newton iteration on the
//   lanes (the solution of the same optimality conditions to the same
//   tolerances, in other round-off);
// - those that were apart through the separating-axis test on the last
//   normal; where it no longer separates them, the oriented boxes, then the
//   scalar solver.
// The others (pairs whose bounding spheres are apart included), and those
// the lanes give up on, one by one.
void superquadric_contacts(const PlacedSuperquadric* i, const PlacedSuperquadric* j, PairWarmStart* const* warm,
                           std::size_t count, PairContact* out);
// superquadric_sphere_contact(i[k], j[k], warm[k]) for k < count, in the
// same way (a sphere's axis test needs no oriented boxes).
void superquadric_sphere_contacts(const PlacedSuperquadric* i, const PlacedSphere* j, PairWarmStart* const* warm,
                                  std::size_t count, PairContact* out);

// The contacts of pairs that touched at the last step, solved on the SIMD
// lanes and left there, in the world, for a caller that takes them on to the
// contact law on the lanes (sim/shape_pair_forces.cpp) without a PairContact
// per pair. Lane l < count is pair l; the padding lanes repeat the last pair.
// The numbers are superquadric_contacts' to the last bit.
struct TouchingLanes {
  int count = 0;
  LaneMask solved;  // solved on the lanes: the fields below; otherwise fallback[l]
  Vec3T<Lanes> normal, midway, point, point_i, point_j;  // as PairContact's
  Lanes growth, overlap, slope;                           // sigma*, delta, gauge_slope
  NarrowPhaseCounts counts[kLanes];
  PairContact fallback[kLanes];  // the lanes not solved there: the scalar solver's contact
  // Lane l as superquadric_contacts gives it.
  PairContact contact(int l) const;
};
// The pairs i[l], j[l] (l < count <= kLanes) that lanes_take, whose bounding
// spheres overlap and that touched at the last step (warm has a midway point
// and growth < 1): the Newton iteration on the lanes from the predicted warm
// start, the scalar solver for the lanes it gives up on; every warm start is
// updated as superquadric_contacts updates it.
void touching_on_lanes(const PlacedSuperquadric* const* i, const PlacedSuperquadric* const* j,
                       PairWarmStart* const* warm, int count, TouchingLanes& out);
void touching_on_lanes(const PlacedSuperquadric* const* i, const PlacedSphere* const* j, PairWarmStart* const* warm,
                       int count, TouchingLanes& out);
// Whether touching_on_lanes takes the pair (its bounding spheres overlapping
// and lanes_take checked by the caller): it touched at the last step.
inline bool touched_last_step(const PairWarmStart& warm) { return warm.has_midway && warm.growth < 1; }

// The contact with i and j exchanged: normal flipped, witness points swapped.
inline PairContact swapped(PairContact c) {
  c.normal = -c.normal;
  const Vec3 t = c.point_i;
  c.point_i = c.point_j;
  c.point_j = t;
  return c;
}

// Broad-phase helpers: the bounding sphere (centre, bounding_radius) and the
// oriented box (half-axes a, b, c along the body axes; the tightest box about
// the body axes).
inline OrientedBox bounding_box(const PlacedSuperquadric& s) { return {s.centre, s.rotation, s.shape->half_axes}; }
inline bool bounding_spheres_overlap(const PlacedSuperquadric& i, const PlacedSuperquadric& j) {
  const double r = i.bounding_radius() + j.bounding_radius();
  return norm2(i.centre - j.centre) < r * r;
}

}  // namespace demix
