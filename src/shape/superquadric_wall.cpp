#include "shape/superquadric_wall.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "shape/growth_distance.hpp"

namespace demix {
namespace {

constexpr int kMaxLineIterations = 60;   // bracketed Newton on a segment or an arc
constexpr int kMaxAscentIterations = 100; // Frank-Wolfe steps on a concave wall, per start (3 starts)
constexpr int kCircleSamples = 16;

// Whether the particle's oriented box (half-axes a, b, c about its axes,
// which holds it) stays clear of the plane through `point` with unit normal
// m towards it: the box reaches sum a_i |m . e_i| towards the plane, no less
// than the particle's support h(-m). Then it does not touch the plane, nor
// any part of it, and no power need be taken (most of a mesh's candidate
// triangles are clear).
bool box_clears_plane(const PlacedSuperquadric& s, const Vec3& point, const Vec3& m) {
  return dot(s.centre - point, m) >= reach_along(bounding_box(s), m);
}

// The contact with the plane through `point` (unit normal m towards the
// particle) from the particle's support along -m: its reach and deepest point.
SurfaceContact plane_contact(const PlacedSuperquadric& s, const Vec3& point, const Vec3& m, double reach,
                             const Vec3& deepest, SurfaceContact out) {
  const double overlap = reach - dot(s.centre - point, m);
  if (!(overlap > 0)) return out;
  out.touching = true;
  out.normal = m;
  out.overlap = overlap;
  out.particle_point = deepest;
  out.point = out.particle_point + m * overlap;
  return out;
}

// The particle against a plane through `point` with unit normal m towards it.
SurfaceContact plane_side(const PlacedSuperquadric& s, const Vec3& point, const Vec3& m, SurfaceContact out) {
  if (box_clears_plane(s, point, m)) return out;
  Vec3 deepest;
  const double reach = s.support_and_point_world(-m, deepest);  // how far the particle extends towards the plane
  out.counts.evaluations += 2;
  return plane_contact(s, point, m, reach, deepest, out);
}

// Where the particle, grown about its centre by sigma = dist / reach, first
// touches the plane: the homothetic image of its deepest point.
// (sigma is left at 1e300 when the box clears the plane: no touch.)
Vec3 plane_touch_point(const PlacedSuperquadric& s, const Vec3& point, const Vec3& m, double& sigma) {
  if (box_clears_plane(s, point, m)) {
    sigma = 1e300;
    return s.centre;
  }
  Vec3 deepest;
  const double reach = s.support_and_point_world(-m, deepest);
  sigma = dot(s.centre - point, m) / reach;
  return s.centre + (deepest - s.centre) * sigma;
}

// The next point of a Newton iteration on a derivative D (value d, slope
// dd at t) kept inside the bracket [lo, hi] of its root: bisection where the
// Newton point would leave the bracket, or where its step would be more
// than half the last step taken. This is the test of rtsafe (Press et al.,
// Numerical Recipes) made stricter: rtsafe compares with the step before
// last. Newton alone, on the flat faces of a blocky particle, could take
// steps that stayed inside the bracket yet shrank it by little, and ran into
// the iteration cap (5 of 39 million wall tests on study 002's quick shape
// drum). Here the steps at least halve from one to the next, or the bracket
// does; the first step is not limited.
class SafeNewton {
 public:
  double next(double t, double d, double dd, double lo, double hi) {
    const double newton = dd > 0 ? t - d / dd : lo - 1;
    if (newton > lo && newton < hi && std::fabs(2 * d) <= std::fabs(last_ * dd)) {
      last_ = t - newton;
      return newton;
    }
    last_ = 0.5 * (hi - lo);
    return lo + last_;
  }

 private:
  double last_ = 1e300;  // the last step taken (none yet: no limit)
};

struct GaugeMinimum {
  double sigma = 1e300;  // the smallest gauge found
  Vec3 y;                // where
  double t = 0;          // its parameter (segment: 0..1; circle: angle)
};

// The smallest gauge on the segment y0 + t e, t in [0, 1]: g is convex along
// it, so its derivative D(t) = grad g . e is non-decreasing; Newton on D kept
// inside a bracket that bisection shrinks when Newton would leave it.
// A search that cannot find less than `limit` stops early (sigma left at
// 1e300): g lies above its tangents at the bracket's ends, so its minimum is
// no less than where they cross. Most edges a blocky particle's searches
// reach in a meshed drum stay above 1 (study 002's quick shape drum: 3.8
// million searches, 6.7 Newton steps each, a fifth of its time), and the
// bound says so after the ends or a few steps. The margin of 1e-9 covers the
// round-off of a convex function's computed values and slopes; a search that
// goes on ends where it did, so the contacts are the same.
GaugeMinimum min_on_segment(const PlacedSuperquadric& s, const Vec3& y0, const Vec3& y1, double limit,
                            NarrowPhaseCounts& counts) {
  const Vec3 e = y1 - y0;
  auto at = [&](double t, double& d, double& dd) {
    const WorldGauge g = s.gauge_at(y0 + e * t);
    ++counts.evaluations;
    d = dot(g.grad, e);
    dd = dot(e, g.hess * e);
    return g;
  };
  double d0, dd0, d1, dd1;
  const WorldGauge g0 = at(0, d0, dd0);
  if (d0 >= 0) return {g0.value, y0, 0};
  const WorldGauge g1 = at(1, d1, dd1);
  if (d1 <= 0) return {g1.value, y1, 1};
  // The tangents at the bracket's ends: value, slope, place.
  double g_lo = g0.value, s_lo = d0, g_hi = g1.value, s_hi = d1;
  double lo = 0, hi = 1;
  auto bound_clears = [&] {
    const double cross = (g_hi - s_hi * hi - g_lo + s_lo * lo) / (s_lo - s_hi);
    return g_lo + s_lo * (cross - lo) > limit * (1 + 1e-9);
  };
  if (bound_clears()) return {};
  // Near the minimum g is flat to round-off over |t - t*| ~ 1e-8, so the
  // answer is the root of D, not the smallest value seen.
  double t = d0 / (d0 - d1);
  GaugeMinimum at_t;
  SafeNewton newton;
  for (int it = 0; it < kMaxLineIterations; ++it) {
    ++counts.iterations;
    double d, dd;
    const WorldGauge g = at(t, d, dd);
    at_t = {g.value, y0 + e * t, t};
    if (std::fabs(d) <= 1e-13 * norm(g.grad) * norm(e) || hi - lo < 1e-15) break;
    if (it + 1 == kMaxLineIterations) counts.converged = false;
    if (d < 0) {
      lo = t;
      g_lo = g.value;
      s_lo = d;
    } else {
      hi = t;
      g_hi = g.value;
      s_hi = d;
    }
    if (bound_clears()) return {};
    t = newton.next(t, d, dd, lo, hi);
  }
  return at_t;
}

// Whether the gauge stays at or above `limit` all along the segment y0 y1, so
// that its search can be skipped with the same result (an edge whose gauge
// is no smaller than the best found so far, or than 1, cannot be the
// contact). With w from the centre to the segment's closest point (|w| = d,
// u = w / d), every point x of the segment has u . (x - c) >= d, and
// u . (x - c) <= g(x) h(u) for any point of the body grown by g(x): so
// g >= d / h(u). h(u) is bounded above by the bounding radius and by the
// oriented box's reach (no powers), and then taken exactly.
bool segment_gauge_at_least(const PlacedSuperquadric& s, const Vec3& y0, const Vec3& y1, double limit,
                            NarrowPhaseCounts& counts) {
  const Vec3 e = y1 - y0;
  const double ee = dot(e, e);
  const double t = ee > 0 ? std::clamp(dot(s.centre - y0, e) / ee, 0.0, 1.0) : 0.0;
  const Vec3 w = y0 + e * t - s.centre;
  const double d = norm(w);
  if (!(d > 0)) return false;
  if (d >= limit * s.bounding_radius()) return true;
  if (d >= limit * reach_along(bounding_box(s), w / d)) return true;
  ++counts.evaluations;
  return d >= limit * s.support_about_centre(w / d);
}

// The smallest gauge on the edge y0 y1 where it can be below `limit`, the
// best edge so far or 1 (sigma left at 1e300 otherwise): the bound without
// powers first, then the search with its own.
GaugeMinimum edge_minimum(const PlacedSuperquadric& s, const Vec3& y0, const Vec3& y1, double limit,
                          NarrowPhaseCounts& counts) {
  if (segment_gauge_at_least(s, y0, y1, limit, counts)) return {};
  return min_on_segment(s, y0, y1, limit, counts);
}

// The smallest gauge on the circle centre + r (cos t u + sin t v): sampled,
// then a bracketed Newton iteration on dg/dt around the best sample.
GaugeMinimum min_on_circle(const PlacedSuperquadric& s, const Vec3& centre, const Vec3& u, const Vec3& v, double r,
                           NarrowPhaseCounts& counts) {
  auto point = [&](double t) { return centre + (u * std::cos(t) + v * std::sin(t)) * r; };
  auto deriv = [&](double t, double& d, double& dd) {
    const Vec3 y1 = (v * std::cos(t) - u * std::sin(t)) * r;  // dy/dt
    const Vec3 y2 = (u * std::cos(t) + v * std::sin(t)) * -r; // d2y/dt2
    const WorldGauge g = s.gauge_at(point(t));
    ++counts.evaluations;
    d = dot(g.grad, y1);
    dd = dot(y1, g.hess * y1) + dot(g.grad, y2);
    return g.value;
  };
  const double step = 2 * std::numbers::pi / kCircleSamples;
  int k_best = 0;
  double best_value = 1e300;
  for (int k = 0; k < kCircleSamples; ++k) {
    const double g = s.gauge_value(point(k * step));
    ++counts.evaluations;
    if (g < best_value) {
      best_value = g;
      k_best = k;
    }
  }
  double lo = (k_best - 1) * step, hi = (k_best + 1) * step, t = k_best * step;
  double dlo, ddx;
  deriv(lo, dlo, ddx);
  GaugeMinimum at_t{best_value, point(t), t};
  SafeNewton newton;
  for (int it = 0; it < kMaxLineIterations; ++it) {
    ++counts.iterations;
    double d, dd;
    const double g = deriv(t, d, dd);
    at_t = {g, point(t), t};
    if (hi - lo < 1e-15 || std::fabs(d) <= 1e-13 * g * r) break;
    // Keep the bracket where the derivative changes sign (its sign at lo is dlo's).
    ((d < 0) == (dlo < 0) ? lo : hi) = t;
    t = newton.next(t, d, dd, lo, hi);
  }
  return at_t.sigma <= best_value ? at_t : GaugeMinimum{best_value, point(k_best * step), k_best * step};
}

// The contact from the smallest gauge over a convex piece of surface at y:
// the particle grown by sigma touches it at y, with outward normal nu there;
// the real particle's deepest point is y's homothetic image.
SurfaceContact from_gauge_minimum(const PlacedSuperquadric& s, const GaugeMinimum& m, int feature,
                                  SurfaceContact out) {
  if (!(m.sigma < 1) || !(m.sigma > 0)) return out;
  const WorldGauge g = s.gauge_at(m.y);
  ++out.counts.evaluations;
  const Vec3 nu = normalized(g.grad);
  out.touching = true;
  out.normal = -nu;
  out.point = m.y;
  out.particle_point = s.centre + (m.y - s.centre) / m.sigma;
  out.overlap = dot(nu, out.particle_point - m.y);
  out.feature = feature;
  return out;
}

Vec3 side_of(const Vec3& x, const Vec3& point, const Vec3& normal) {
  return dot(x - point, normal) >= 0 ? normal : -normal;
}

// The particle's point farthest into a concave wall, by conditional gradient:
// p <- the support point along the wall's outward normal at p. `outward(p)`
// gives that normal (unit); `depth(p)` how far p lies beyond the wall;
// `wall_radius(p)` the wall's radius of curvature around `axis` there. The
// ascent finds a local maximum; a blocky particle can have several (the
// corners at both ends of an edge or a face lying along the wall, or a saddle
// at a face's middle), so the iteration also starts from the first direction
// turned by +-`turn` about `axis` and the deepest result counts. An
// ellipsoid more curved than the wall has one.
template <class Outward, class Depth, class WallRadius>
Vec3 deepest_in_concave(const PlacedSuperquadric& s, const Vec3& first, const Vec3& axis, double turn,
                        Outward&& outward, Depth&& depth, WallRadius&& wall_radius, NarrowPhaseCounts& counts) {
  auto ascend = [&](Vec3 dir) {
    Vec3 p = s.support_point_world(dir);
    ++counts.evaluations;
    double last_depth = depth(p);
    for (int it = 0;; ++it) {
      ++counts.iterations;
      const Vec3 next_dir = outward(p);
      const double change = norm2(next_dir - dir);
      // The direction to 1e-11, or to 1e-8 once the depth is still.
      if (change < 1e-22) break;
      const bool still = it > 0 && std::fabs(depth(p) - last_depth) <= 1e-14 * s.bounding_radius();
      if (change < 1e-16 && still) break;
      last_depth = depth(p);
      if (it == kMaxAscentIterations) {
        // Crawling (a deep overlap, the particle as curved as the wall): the
        // depth has settled if it no longer changes; the direction is then
        // known to about its last change over (1 - the contraction ratio).
        if (!still) counts.converged = false;
        break;
      }
      dir = next_dir;
      p = s.support_point_world(dir);
      ++counts.evaluations;
    }
    return p;
  };
  Vec3 best = ascend(first);
  // An ellipsoid (n = 2) has one deepest point for a wall of larger radius
  // than its own curvature radii; a blocky particle can have several (the
  // corners at both ends of an edge along the wall), so it also starts turned.
  const bool ellipsoid = s.shape->n1 == 2 && s.shape->n2 == 2;
  if (ellipsoid && principal_curvatures(*s.shape, transpose_times(s.rotation, best - s.centre)).k2 * wall_radius(best) > 1)
    return best;
  double best_depth = depth(best);
  for (const double angle : {turn, -turn}) {
    const Vec3 p = ascend(rotate(first, axis, angle));
    const double d = depth(p);
    if (d > best_depth) {
      best_depth = d;
      best = p;
    }
  }
  return best;
}

}  // namespace

SurfaceContact superquadric_plane_contact(const PlacedSuperquadric& s, const Vec3& point, const Vec3& normal) {
  return plane_side(s, point, normal, {});
}

SurfaceContact superquadric_box_face_contact(const PlacedSuperquadric& s, const Vec3& point, const Vec3& normal,
                                             const Vec3& u, const Vec3& v, double half_u, double half_v) {
  const Vec3 rel = s.centre - point;
  const double r = s.bounding_radius();
  if (std::fabs(dot(rel, u)) > half_u + r || std::fabs(dot(rel, v)) > half_v + r) return {};
  return plane_side(s, point, normal, {});
}

SurfaceContact superquadric_rectangle_contact(const PlacedSuperquadric& s, const Vec3& centre, const Vec3& normal,
                                              const Vec3& u, const Vec3& v, double half_u, double half_v) {
  SurfaceContact out;
  const Vec3 m = side_of(s.centre, centre, normal);
  double sigma;
  const Vec3 y = plane_touch_point(s, centre, m, sigma);
  out.counts.evaluations += 2;
  if (!(sigma < 1)) return out;
  const double a = dot(y - centre, u), b = dot(y - centre, v);
  if (std::fabs(a) <= half_u && std::fabs(b) <= half_v) return plane_side(s, centre, m, out);
  // Outside the face: the smallest gauge lies on the boundary.
  const Vec3 corner[4] = {centre - u * half_u - v * half_v, centre + u * half_u - v * half_v,
                          centre + u * half_u + v * half_v, centre - u * half_u + v * half_v};
  GaugeMinimum best;
  for (int k = 0; k < 4; ++k) {
    const GaugeMinimum g = edge_minimum(s, corner[k], corner[(k + 1) % 4], std::min(best.sigma, 1.0), out.counts);
    if (g.sigma < best.sigma) best = g;
  }
  return from_gauge_minimum(s, best, 1, out);
}

SurfaceContact superquadric_disk_contact(const PlacedSuperquadric& s, const Vec3& centre, const Vec3& normal,
                                         double radius) {
  SurfaceContact out;
  const Vec3 m = side_of(s.centre, centre, normal);
  double sigma;
  const Vec3 y = plane_touch_point(s, centre, m, sigma);
  out.counts.evaluations += 2;
  if (!(sigma < 1)) return out;
  const Vec3 inplane = (y - centre) - m * dot(y - centre, m);
  if (norm(inplane) <= radius) return plane_side(s, centre, m, out);
  const Vec3 u = normalized(inplane), v = cross(m, u);
  return from_gauge_minimum(s, min_on_circle(s, centre, u, v, radius, out.counts), 1, out);
}

SurfaceContact superquadric_cylinder_contact(const PlacedSuperquadric& s, const Vec3& axis_point, const Vec3& axis,
                                             double radius, double s_min, double s_max, bool inside) {
  SurfaceContact out;
  const Vec3 rel = s.centre - axis_point;
  const double sc = dot(rel, axis);
  if (sc < s_min || sc > s_max) return out;
  const Vec3 radial = rel - axis * sc;
  if (!(norm(radial) > 0)) return out;
  auto radial_of = [&](const Vec3& x) {
    const Vec3 r = x - axis_point;
    return r - axis * dot(r, axis);
  };
  if (inside) {
    if (radius - norm(radial) >= s.bounding_radius()) return out;  // too far from the wall to reach it
    auto outward = [&](const Vec3& p) { return normalized(radial_of(p)); };
    auto depth = [&](const Vec3& p) { return norm(radial_of(p)) - radius; };
    auto wall_radius = [&](const Vec3&) { return radius; };
    const double turn = std::min(0.5, 1.5 * s.bounding_radius() / radius);
    const Vec3 p = deepest_in_concave(s, normalized(radial), axis, turn, outward, depth, wall_radius, out.counts);
    const double overlap = depth(p);
    if (!(overlap > 0)) return out;
    const Vec3 e = outward(p);
    out.touching = true;
    out.normal = -e;
    out.overlap = overlap;
    out.particle_point = p;
    out.point = p - e * overlap;
    return out;
  }
  // Outside: the pillar as the second convex body of the growth distance.
  const PlacedPillar pillar{axis_point + axis * sc, axis, radius};
  const PairContact c = growth::solve<PlacedPillar>(s, pillar, nullptr);
  out.counts = c.counts;
  if (!c.touching) return out;
  out.touching = true;
  out.normal = c.normal;
  out.overlap = c.overlap;
  out.particle_point = c.point_i;
  out.point = c.point_j;
  return out;
}

SurfaceContact superquadric_cone_contact(const PlacedSuperquadric& s, const Vec3& axis_point, const Vec3& axis,
                                         double s0, double r0, double s1, double r1) {
  SurfaceContact out;
  // The meridional half-plane (s, rho) of a point, as touch() does for a sphere.
  auto meridian = [&](const Vec3& x, double& sx, double& rho, Vec3& e) {
    const Vec3 rel = x - axis_point;
    sx = dot(rel, axis);
    const Vec3 radial = rel - axis * sx;
    rho = norm(radial);
    e = rho > 0 ? radial / rho : any_perpendicular(axis);
  };
  const double ds = s1 - s0, dr = r1 - r0, len2 = ds * ds + dr * dr, len = std::sqrt(len2);
  // The generator line's normal towards the axis: (nsi, nri) in (s, rho).
  const double ns = dr / len, nr = -ds / len, sign = nr > 0 ? -1.0 : 1.0;
  const double nsi = ns * sign, nri = nr * sign;
  double sc, rhoc;
  Vec3 ec;
  meridian(s.centre, sc, rhoc, ec);
  const double t = ((sc - s0) * ds + (rhoc - r0) * dr) / len2;
  if (t >= 0 && t <= 1) {
    if ((sc - s0) * nsi + (rhoc - r0) * nri >= s.bounding_radius()) return out;  // too far from the wall
    auto inward = [&](const Vec3& x) {
      double sx, rho;
      Vec3 e;
      meridian(x, sx, rho, e);
      return axis * nsi + e * nri;
    };
    // Signed distance from the lateral surface, positive inside.
    auto inside_distance = [&](const Vec3& x) {
      double sx, rho;
      Vec3 e;
      meridian(x, sx, rho, e);
      return (sx - s0) * nsi + (rho - r0) * nri;
    };
    auto outward = [&](const Vec3& p) { return -inward(p); };
    auto depth = [&](const Vec3& p) { return -inside_distance(p); };
    // The cone's radius of curvature around the axis at meridional radius rho: rho / |n_rho|.
    auto wall_radius = [&](const Vec3& x) {
      double sx, rho;
      Vec3 e;
      meridian(x, sx, rho, e);
      return rho / std::max(std::fabs(nri), 1e-300);
    };
    const double turn = std::min(0.5, 1.5 * s.bounding_radius() / std::max(rhoc, 0.5 * (r0 + r1)));
    const Vec3 p = deepest_in_concave(s, outward(s.centre), axis, turn, outward, depth, wall_radius, out.counts);
    const double overlap = depth(p);
    if (!(overlap > 0)) return out;
    const Vec3 n = inward(p);
    out.touching = true;
    out.normal = n;
    out.overlap = overlap;
    out.particle_point = p;
    out.point = p + n * overlap;
    return out;
  }
  // Beyond the generator: the rim circle at the nearer end.
  const bool first = t < 0;
  const double s_rim = first ? s0 : s1, r_rim = first ? r0 : r1;
  const Vec3 v = cross(axis, ec);
  return from_gauge_minimum(s, min_on_circle(s, axis_point + axis * s_rim, ec, v, r_rim, out.counts), 1, out);
}

namespace {

// Whether y, in the plane of the triangle v (unit normal n), lies in it: on
// the inner side of all three edges.
bool in_triangle(const Vec3* v, const Vec3& y, const Vec3& n) {
  bool inside = true;
  for (int k = 0; k < 3 && inside; ++k) inside = dot(cross(v[(k + 1) % 3] - v[k], y - v[k]), n) >= 0;
  return inside;
}

// The particle against the edges and vertices of the triangle v: the
// smallest gauge over its edges, the feature where it lies.
SurfaceContact triangle_edges_contact(const PlacedSuperquadric& s, const Vec3* v, SurfaceContact out) {
  GaugeMinimum best;
  int feature = 0;
  for (int k = 0; k < 3; ++k) {
    const GaugeMinimum g = edge_minimum(s, v[k], v[(k + 1) % 3], std::min(best.sigma, 1.0), out.counts);
    if (g.sigma < best.sigma) {
      best = g;
      feature = g.t <= 0 ? 4 + k : (g.t >= 1 ? 4 + (k + 1) % 3 : 1 + k);
    }
  }
  return from_gauge_minimum(s, best, feature, out);
}

}  // namespace

SurfaceContact superquadric_triangle_contact(const PlacedSuperquadric& s, const Vec3& a, const Vec3& b,
                                             const Vec3& c) {
  SurfaceContact out;
  const Vec3 n = normalized(cross(b - a, c - a));
  const Vec3 m = side_of(s.centre, a, n);
  double sigma;
  const Vec3 y = plane_touch_point(s, a, m, sigma);
  out.counts.evaluations += 2;
  if (!(sigma < 1)) return out;
  const Vec3 v[3] = {a, b, c};
  if (in_triangle(v, y, n)) return plane_side(s, a, m, out);
  return triangle_edges_contact(s, v, out);
}

int superquadric_mesh_contacts(const PlacedSuperquadric& s, const std::array<Vec3, 3>* tri,
                               const std::array<int, 3>* adjacent, int count, MeshHit* out, int max_out,
                               NarrowPhaseCounts* counts, const Vec3* normals) {
  // First every triangle's plane: where the particle, grown about its
  // centre, first touches it (plane_touch_point), and whether that point
  // lies in the triangle. (Scratch kept per thread: a particle near a cap's
  // centre or a lifter can have a hundred candidates.)
  struct Face {
    Vec3 n, m, y, deepest;
    double sigma, reach;
    bool inside;
  };
  thread_local std::vector<Face> face;
  thread_local std::vector<MeshHit> all;
  if (face.size() < static_cast<std::size_t>(count)) {
    face.resize(static_cast<std::size_t>(count));
    all.resize(static_cast<std::size_t>(count));
  }
  for (int k = 0; k < count; ++k) {
    counts[k] = {};
    Face& f = face[k];
    f.sigma = 1e300;
    f.reach = 0;
    f.inside = false;
    const Vec3 &a = tri[k][0], &b = tri[k][1], &c = tri[k][2];
    f.n = normals ? normals[k] : normalized(cross(b - a, c - a));
    f.m = side_of(s.centre, a, f.n);
    if (box_clears_plane(s, a, f.m)) continue;
    int same = -1;
    for (int j = 0; j < k && same < 0; ++j)
      if (face[j].reach > 0 && face[j].m == f.m) same = j;
    if (same >= 0) {
      f.reach = face[same].reach;
      f.deepest = face[same].deepest;
    } else {
      f.reach = s.support_and_point_world(-f.m, f.deepest);
      counts[k].evaluations += 2;
    }
    f.sigma = dot(s.centre - a, f.m) / f.reach;
    f.y = s.centre + (f.deepest - s.centre) * f.sigma;
    f.inside = in_triangle(tri[k].data(), f.y, f.n);
  }
  // The flat regions holding a face contact: from each such triangle,
  // through neighbours in its plane (a seed's plane, so that a gently curved
  // tessellation does not drift into one region).
  thread_local std::vector<std::uint8_t> merged;
  thread_local std::vector<int> stack;
  merged.assign(static_cast<std::size_t>(count), 0);
  if (adjacent) {
    for (int j = 0; j < count; ++j) {
      const Face& a = face[j];
      if (!(a.inside && a.sigma < 1)) continue;
      const double off = 1e-4 * s.bounding_radius();
      auto in_plane = [&](int k) {
        return norm2(cross(a.n, face[k].n)) <= 1e-10 && std::fabs(dot(tri[k][0] - tri[j][0], a.n)) <= off &&
               std::fabs(dot(tri[k][1] - tri[j][0], a.n)) <= off && std::fabs(dot(tri[k][2] - tri[j][0], a.n)) <= off;
      };
      stack.assign(1, j);
      merged[static_cast<std::size_t>(j)] = 1;
      while (!stack.empty()) {
        const int k = stack.back();
        stack.pop_back();
        for (int e = 0; e < 3; ++e) {
          const int o = adjacent[k][e];
          if (o < 0 || merged[static_cast<std::size_t>(o)] || !in_plane(o)) continue;
          merged[static_cast<std::size_t>(o)] = 1;
          stack.push_back(o);
        }
      }
    }
  }
  int found = 0;
  for (int k = 0; k < count; ++k) {
    const Face& f = face[k];
    if (!(f.sigma < 1)) continue;
    if (!f.inside && merged[static_cast<std::size_t>(k)]) continue;  // in a flat region with a face contact
    SurfaceContact c;
    c.counts = counts[k];
    // The face: plane_side's contact from the support already taken.
    c = f.inside ? plane_contact(s, tri[k][0], f.m, f.reach, f.deepest, c) : triangle_edges_contact(s, tri[k].data(), c);
    counts[k] = c.counts;
    if (c.touching) all[found++] = {c, k};
  }
  std::stable_sort(all.begin(), all.begin() + found,
                   [](const MeshHit& a, const MeshHit& b) { return a.contact.overlap > b.contact.overlap; });
  int n = 0;
  for (int k = 0; k < found && n < max_out; ++k) {
    bool distinct = true;
    for (int a = 0; a < n && distinct; ++a) distinct = dot(out[a].contact.normal, all[k].contact.normal) < 0.95;
    if (distinct) out[n++] = all[k];
  }
  return n;
}

double superquadric_segment_minimum(const PlacedSuperquadric& s, const Vec3& y0, const Vec3& y1,
                                    NarrowPhaseCounts& counts) {
  return min_on_segment(s, y0, y1, std::numeric_limits<double>::infinity(), counts).sigma;
}

}  // namespace demix
