#pragma once
// Superquadric particles (study 002's blocky particles), in the form of
// Podlozhnyuk, Pirker & Kloss, Comp. Part. Mech. 4 (2017), which LIGGGHTS uses:
//
//   f(x) = (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 - 1  (< 0 inside),
//
// half-axes a, b, c along the body axes, n1 the blockiness between z and the
// xy plane, n2 within the xy plane (n1 = n2 = n: |x/a|^n + |y/b|^n + |z/c|^n = 1;
// n = 2 an ellipsoid, n -> infinity a box). Valid here for 2 <= n <= 20.
//
// Everything in this file is in the body frame (origin at the centre, which
// is the centre of mass). Besides f, the kernels use the gauge
//   g(x) = (f(x) + 1)^(1/n1)
// (g < 1 inside, g = 1 on the surface, g(s x) = s g(x)): the same surface,
// but homogeneous of degree 1, so its gradient stays of order 1/size and its
// Hessian of order 1/size^2 at every n, where f's derivatives grow like n and
// vanish or explode off the surface. The contact kernels
// (shape/superquadric_contact.hpp) work with g and with the support function.
#include <string>

#include "core/mat3.hpp"
#include "shape/mass_properties.hpp"

namespace demix {

struct Superquadric {
  Vec3 half_axes{1, 1, 1};  // a, b, c (m)
  double n1 = 2, n2 = 2;    // blockiness exponents
  // Derived (make_superquadric fills them):
  Vec3 inv_half_axes{1, 1, 1};
  double q1 = 2, q2 = 2;    // dual exponents n / (n - 1) of the support function
  bool equal_exponents = true;
  double bounding_radius = 1;
  // Every field equal, the derived ones included: either may stand for the other.
  friend bool operator==(const Superquadric&, const Superquadric&) = default;
};

inline constexpr double kSuperquadricMinExponent = 2;
inline constexpr double kSuperquadricMaxExponent = 20;

// What is wrong with these parameters, in words a user can act on, or "".
std::string superquadric_problem(Vec3 half_axes, double n1, double n2);
// Throws std::invalid_argument when superquadric_problem is not empty.
Superquadric make_superquadric(Vec3 half_axes, double n1, double n2);
inline Superquadric make_superquadric(Vec3 half_axes, double n) { return make_superquadric(half_axes, n, n); }

// Podlozhnyuk et al.'s inside-outside function f (above) and its gradient.
double inside_outside(const Superquadric& s, const Vec3& x);
Vec3 inside_outside_gradient(const Superquadric& s, const Vec3& x);

// The gauge g = (f + 1)^(1/n1) with gradient and Hessian (x != 0).
struct GaugeDerivatives {
  double value = 0;
  Vec3 grad;
  Mat3 hess;
};
double gauge(const Superquadric& s, const Vec3& x);
GaugeDerivatives gauge_derivatives(const Superquadric& s, const Vec3& x);

// The surface point with latitude eta in [-pi/2, pi/2] and longitude omega:
// (a C(eta)^e1 C(omega)^e2, b C(eta)^e1 S(omega)^e2, c S(eta)^e1) with signed
// powers and e_k = 2 / n_k (the parametric form of Jaklic, Leonardis &
// Solina, Segmentation and Recovery of Superquadrics, 2000, ch. 2).
Vec3 surface_point(const Superquadric& s, double eta, double omega);

// The support function h(u) = max over the body of u . x and the point where
// it is reached (u need not be unit; h is homogeneous of degree 1). For equal
// exponents h(u) = (sum |a_i u_i|^q)^(1/q) with q = n / (n - 1), the dual norm;
// for n1 != n2 the nested dual h = (( |a u_x|^q2 + |b u_y|^q2 )^(q1/q2) + |c u_z|^q1)^(1/q1).
double support(const Superquadric& s, const Vec3& u);
Vec3 support_point(const Superquadric& s, const Vec3& u);
// Both at once (one set of powers): h(u), and the point in `point`.
double support_and_point(const Superquadric& s, const Vec3& u, Vec3& point);

// Radius of the smallest sphere about the centre that holds the body:
// the largest |x| on the surface, exact (a concave maximisation over the
// simplex of |x_i/a_i|^n, nested for n1 != n2).
double superquadric_bounding_radius(Vec3 half_axes, double n1, double n2);

// Volume and principal inertia (density 1) in closed form: the moments
// integral of x^2p y^2q z^2r over the body are Dirichlet integrals, products of
// gamma and beta functions (equivalent to the closed forms of Jaklic et al.
// 2000, which LIGGGHTS uses; derived in superquadric.cpp). The body frame
// is principal: principal_axes = identity and principal_moments = (I_xx,
// I_yy, I_zz) in the order of the body axes (not sorted).
MassProperties superquadric_mass_properties(const Superquadric& s);

// The same shape scaled so that its volume-equivalent diameter is d.
Superquadric with_volume_equivalent_diameter(const Superquadric& s, double d);

// Principal curvatures (kappa_1 >= kappa_2 >= 0, 1/m) of the surface at the
// surface point on the ray from the centre through x (x != 0), from the
// gauge's gradient and Hessian: the eigenvalues of the shape operator
// P H P / |grad| on the tangent plane (Goldman, Computer Aided Geometric
// Design 22, 2005, gives its mean and Gaussian curvature for any implicit
// surface; a level set of g is one).
struct Curvatures {
  double k1 = 0, k2 = 0;
  double mean() const { return 0.5 * (k1 + k2); }
  double gaussian() const { return k1 * k2; }
};
Curvatures principal_curvatures(const Superquadric& s, const Vec3& x);

// The curvature at the contact point that sets a contact radius, as
// LIGGGHTS's superquadric surface model does (Podlozhnyuk et al. 2017): the
// mean curvature H or the square root of the Gaussian curvature K (1/m).
enum class CurvatureKind { Mean, Gaussian };
double contact_curvature(const Superquadric& s, const Vec3& x, CurvatureKind kind);

// The effective contact radius R* from the two bodies' curvatures (kappa_j =
// 0 for a wall), 1 / (kappa_i + kappa_j), capped at cap_factor times the R*
// of the volume-equivalent spheres (r_eff_volume), LIGGGHTS's
// curvatureLimitFactor; cap_factor = 0 gives r_eff_volume itself. A flat face
// (curvature 0) thus gets the cap, not an infinite radius.
double curvature_limited_radius(double kappa_i, double kappa_j, double r_eff_volume, double cap_factor);

}  // namespace demix
