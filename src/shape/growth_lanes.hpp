#pragma once
// The growth-distance Newton iteration of shape/growth_distance.hpp on SIMD
// lanes: kLanes superquadric pairs at once, one pair per lane, for the pairs
// of a settled bed, which touched at the last step and start from that
// step's solution (the warm start).
//
// Why: a pair's iteration is a chain of small dependent steps (three powers
// per gauge, a 4x4 solve) that one pair at a time cannot spread over the
// vector units; the library's pow takes one value at a time. Here every
// operation works on all lanes, the powers through core/lane_math.hpp.
//
// What a lane does is the scalar solver's Newton step with its first
// (smallest) regularisation: the same weighted residual, Jacobian, step cap,
// acceptance test and convergence test (kTolAngle, kTolEqual), solved by a
// Cholesky factorisation of J^T J + lambda I, which is symmetric positive
// definite (the scalar solver takes Gaussian elimination with pivoting).
// A lane stops when it converges. It gives up, and the pair goes to the
// scalar solver (with its regularisation ladder, line search, separation
// proofs and fallback), when a full step does not lower the residual, when
// a point's gauge is not defined there, when either gauge exceeds 1 (the
// pair may have come apart: the scalar solver proves it), or after
// kLaneIterations. A lane's arithmetic never involves another lane, so a
// pair's result does not depend on which pairs share its batch.
#include "core/lanes.hpp"
#include "core/mat3.hpp"
#include "shape/local_contact.hpp"
#include "shape/superquadric.hpp"

namespace demix::growth {

inline constexpr int kLaneIterations = 8;

struct LanePair {
  const Superquadric* a = nullptr;     // the first body, in whose frame the pair is solved
  const Superquadric* b = nullptr;     // the second, a superquadric, or null and
  double b_radius = 0;                 // > 0: a sphere of this radius (b_rotation unused)
  Vec3 b_centre;                       // in a's frame
  Mat3 b_rotation = Mat3::identity();  // b's body axes in a's frame
  Vec3 midway;                         // the warm start, in a's frame
  double mu = 0.5;
};

// The solutions of a batch, on the lanes (lane l for pairs[l], l < count;
// the padding lanes repeat the last pair).
struct LaneSolutions {
  LaneMask solved;  // converged on the lanes; otherwise the scalar solver takes the pair
  Vec3T<Lanes> x;   // the midway point, in a's frame
  Lanes mu;
  LocalContactT<Lanes> local;  // the contact in a's frame there (local_contact)
  Lanes iterations, evaluations;
};

// Solves pairs[0 .. count-1], count <= kLanes; every superquadric has equal
// exponents (n1 = n2), and the second bodies of one call are all
// superquadrics or all spheres.
void solve_on_lanes(const LanePair* pairs, int count, LaneSolutions& out);

// The separating-axis test of solve() on the lanes, for pairs apart at the
// last step: on the last step's normal n (a's frame, from b towards a) the
// projections' reach hsum = h_a(-n) + h_b(n) and the centres' gap
// n . (c_a - c_b); the pair is apart when hsum <= gap. pairs[l].midway and
// mu are not used; normals[l] is the axis. One kind of second body per call,
// as for solve_on_lanes.
void separation_on_lanes(const LanePair* pairs, const Vec3* normals, int count, double* hsum, double* gap);

}  // namespace demix::growth
