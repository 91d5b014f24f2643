// Wall motions and wall geometry.
//
// Motion laws (walls/motion.hpp), with s = t - t_start:
//   vibration  Z(s) = A sin(2 pi f s),  Z'(s) = 2 pi f A cos(2 pi f s);
//              Gamma = 4 pi^2 f^2 A / g  (the usual dimensionless vibration
//              intensity, e.g. Jaeger, Nagel & Behringer 1996), so A = Gamma g / (4 pi^2 f^2);
//   rotation   theta(s) = omega s about the axis through the pivot, material
//              velocity omega axis x (p - pivot);
//   conveyor   fixed geometry whose surface moves at the belt velocity.
// Dynamics, rigid-body mechanics of a sphere (m, r, I = 2/5 m r^2) on a
// surface whose material moves at V relative to it, friction mu, initially
// at rest and not spinning: the contact slides with slip speed V, so friction
// mu m g drives the centre, a = mu g, and spins the sphere, alpha = 5 mu g / (2r);
// the slip V - a t - alpha r t vanishes at t* = 2 V / (7 mu g), after which the
// sphere rolls with centre speed 2/7 V (the launched-sliding-sphere result in
// the belt's frame; see rolling_test.cpp). With type A rolling resistance the
// spin relative to the belt then decays at 5/7 mu_r g / r and the sphere ends
// up carried at the belt speed.
// Vibrated plate (e.g. Mehta & Luck 1990; Luck & Mehta 1993): a sphere resting
// on it feels N = m (g + Z''); with Gamma < 1 it never leaves, with Gamma > 1
// it takes off when Z'' = -g, at phase 2 pi f t = asin(1 / Gamma).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;

void expect_vec_near(const Vec3& a, const Vec3& b, double tol, const char* what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

// ---------------------------------------------------------------- motion laws

TEST(WallMotion, VibrationPoseIsSineAndItsDerivative) {
  Motion m;
  m.type = MotionType::Vibration;
  m.axis = normalized(Vec3{0, 0.6, 0.8});
  m.amplitude = 1.5e-3;
  m.frequency = 25;
  m.start_time = 0.3;
  const double w = 2 * kPi * m.frequency;
  for (double t : {0.3, 0.301, 0.31, 0.3123, 0.35, 1.0, 7.77}) {
    const Pose p = pose_at(m, t);
    const double s = t - m.start_time;
    expect_vec_near(p.displacement, m.axis * (m.amplitude * std::sin(w * s)), 1e-15, "displacement");
    expect_vec_near(p.velocity, m.axis * (m.amplitude * w * std::cos(w * s)), 1e-13, "velocity");
    EXPECT_EQ(p.angle, 0.0);
    // The velocity is the derivative of the displacement (central difference).
    const double h = 1e-7;
    const Vec3 fd = (pose_at(m, t + h).displacement - pose_at(m, t - h).displacement) / (2 * h);
    if (t - h >= m.start_time) expect_vec_near(p.velocity, fd, 1e-7 * m.amplitude * w, "finite difference");
  }
}

TEST(WallMotion, AmplitudeFromGamma) {
  for (double gamma : {0.5, 1.0, 2.5, 6.0})
    for (double f : {5.0, 20.0, 60.0}) {
      EXPECT_NEAR(Motion::amplitude_from_gamma(gamma, f), gamma * 9.81 / (4 * kPi * kPi * f * f), 1e-15);
      EXPECT_NEAR(Motion::amplitude_from_gamma(gamma, f, 1.62), gamma * 1.62 / (4 * kPi * kPi * f * f), 1e-15);
      // And back: the peak acceleration A (2 pi f)^2 is Gamma g.
      const double a = Motion::amplitude_from_gamma(gamma, f);
      EXPECT_NEAR(a * std::pow(2 * kPi * f, 2) / 9.81, gamma, 1e-12);
    }
}

TEST(WallMotion, RotationAngleAndMaterialVelocity) {
  Motion m;
  m.type = MotionType::Rotation;
  m.axis = normalized(Vec3{1, 2, 2});
  m.pivot = {0.1, -0.2, 0.3};
  m.omega = 3.5;
  m.start_time = 1.0;
  for (double t : {1.0, 1.25, 2.0, 10.0}) {
    const Pose p = pose_at(m, t);
    EXPECT_NEAR(p.angle, m.omega * (t - m.start_time), 1e-14);
    expect_vec_near(p.angular_velocity, m.axis * m.omega, 1e-15, "angular velocity");
    expect_vec_near(p.displacement, {}, 0, "displacement");
    Wall w;
    w.motion = m;
    w.pose = p;
    // Frames: a point fixed in the wall returns to itself, and is rotated by
    // the angle about the axis through the pivot.
    const Vec3 q{0.7, 0.1, -0.4};
    expect_vec_near(w.to_local(w.to_world(q)), q, 1e-14, "frame round trip");
    expect_vec_near(w.to_world(q), m.pivot + rotate(q - m.pivot, m.axis, p.angle), 1e-14, "to_world");
    expect_vec_near(w.velocity_at(q), cross(m.axis * m.omega, q - m.pivot), 1e-14, "material velocity");
  }
}

TEST(WallMotion, TranslationAndConveyorPoses) {
  Motion tr;
  tr.type = MotionType::Translation;
  tr.velocity = {0.1, -0.2, 0.05};
  tr.start_time = 2;
  const Pose p = pose_at(tr, 5);
  expect_vec_near(p.displacement, tr.velocity * 3.0, 1e-15, "translation displacement");
  expect_vec_near(p.velocity, tr.velocity, 0, "translation velocity");
  Motion cv;
  cv.type = MotionType::Conveyor;
  cv.velocity = {0.4, 0, 0};
  const Pose c = pose_at(cv, 5);
  expect_vec_near(c.displacement, {}, 0, "conveyor does not move");
  expect_vec_near(c.velocity, {}, 0, "conveyor geometry at rest");
  expect_vec_near(c.surface_velocity, cv.velocity, 0, "belt");
}

// ------------------------------------------------------------ wall dynamics

const Species kBall{"ball", 2500, 1.0e8, 0.25};
const Species kSteel{"steel", 7800, 2.0e11, 0.3};

double mass(double r) { return kBall.density * 4.0 / 3.0 * kPi * r * r * r; }
double static_overlap(double r, double load) {
  return std::pow(load / (4.0 / 3.0 * effective_youngs(kBall, kSteel) * std::sqrt(r)), 2.0 / 3.0);
}

// A sphere resting at the bottom of a drum of radius Rd rotating at omega
// about +y: the wall material at the contact point moves at -omega Rd x.
// Tolerance 5e-3: the sphere climbs the wall by s = mu g t^2 / 2, tilting the
// normal by s / (Rd - r) < 1e-3 rad over the sliding phase, which changes the
// friction drive by < 1e-3 relative and adds a gravity component g s / (Rd - r)
// < 2e-3 mu g.
TEST(WallMotion, RotatingDrumDragsRestingSphere) {
  const double rd = 0.1, r = 0.005, omega = 2.0, mu = 0.5, dt = 2e-6;
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = mu;
  Simulation sim = testing::make_sim(kBall, kSteel, pi, dt, {0, 0, -kG});
  Wall drum;
  drum.species = 1;
  drum.motion.type = MotionType::Rotation;
  drum.motion.axis = {0, 1, 0};
  drum.motion.omega = omega;
  drum.primitives.push_back(make_cylinder({0, 0, 0}, {0, 1, 0}, rd, -0.05, 0.05, true));
  sim.add_wall(drum);
  const double d = static_overlap(r, mass(r) * kG);
  sim.add_particle(0, r, {0, 0, -(rd - r) - d});
  sim.compute_forces();
  const double v_wall = omega * rd;
  const double t_star = 2 * v_wall / (7 * mu * kG);
  while (sim.time() < 0.5 * t_star) sim.step();
  const auto& p = sim.particles();
  const double t = sim.time();
  EXPECT_NEAR(p.v[0].x / (-mu * kG * t), 1.0, 5e-3);
  EXPECT_NEAR(p.omega[0].y / (5 * mu * kG * t / (2 * r)), 1.0, 5e-3);
  // Past t*, the contact point moves with the wall (rolling on the drum).
  while (sim.time() < 1.5 * t_star) sim.step();
  const Vec3 cp_velocity = p.v[0] + cross(p.omega[0], Vec3{0, 0, -r});
  const Vec3 wall_velocity = sim.walls()[0].velocity_at(p.x[0] + Vec3{0, 0, -r});
  EXPECT_LT(norm(cp_velocity - wall_velocity), 1e-2 * v_wall);
  EXPECT_NEAR(p.v[0].x / (-2.0 / 7.0 * v_wall), 1.0, 2e-2);
}

// A conveyor belt under a sphere at rest. With type A rolling resistance the
// resisting torque mu_r r N opposes the spin from the start, so while sliding
// alpha = 5 (mu - mu_r) g / (2 r) and the slip ends at t* = 2 V / ((7 mu - 5 mu_r) g);
// then, rolling on the belt, the speed relative to the belt u = v - V starts at
// u* = mu g t* - V and decays at 5/7 mu_r g (rolling_test.cpp) until the
// sphere is carried at V. The tolerances cover the tangential spring's
// ring-down after the stick (damped, e = 0.5).
TEST(WallMotion, ConveyorAcceleratesRestingSphereTowardBeltSpeed) {
  const double r = 0.005, belt = 0.3, mu = 0.4, dt = 2e-6;
  for (bool resistance : {false, true}) {
    PairInput pi;
    pi.restitution = 0.5;
    pi.friction = mu;
    const double mu_r = resistance ? 0.05 : 0.0;
    if (resistance) {
      pi.rolling = RollingLaw::ConstantTorque;
      pi.rolling_friction = mu_r;
    }
    Simulation sim = testing::make_sim(kBall, kSteel, pi, dt, {0, 0, -kG});
    Wall w;
    w.species = 1;
    w.motion.type = MotionType::Conveyor;
    w.motion.velocity = {belt, 0, 0};
    w.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(w);
    sim.add_particle(0, r, {0, 0, r - static_overlap(r, mass(r) * kG)});
    sim.compute_forces();
    const double t_star = 2 * belt / ((7 * mu - 5 * mu_r) * kG);
    while (sim.time() < 0.5 * t_star) sim.step();
    const auto& p = sim.particles();
    EXPECT_NEAR(p.v[0].x / (mu * kG * sim.time()), 1.0, 1e-3) << resistance;
    EXPECT_NEAR(p.omega[0].y / (-5 * (mu - mu_r) * kG * sim.time() / (2 * r)), 1.0, 1e-3) << resistance;
    // The geometry does not move.
    expect_vec_near(sim.walls()[0].pose.displacement, {}, 0, "belt geometry");
    if (!resistance) {
      while (sim.time() < 2 * t_star) sim.step();
      EXPECT_NEAR(p.v[0].x / (2.0 / 7.0 * belt), 1.0, 1e-3);
      EXPECT_NEAR(p.omega[0].y * r / (-5.0 / 7.0 * belt), 1.0, 1e-3);
    } else {
      const double u_star = mu * kG * t_star - belt;
      const double t_carried = t_star - u_star / (5.0 / 7.0 * mu_r * kG);
      while (sim.time() < 0.5 * (t_star + t_carried)) sim.step();
      const double u = p.v[0].x - belt;
      EXPECT_NEAR(u / (u_star + 5.0 / 7.0 * mu_r * kG * (sim.time() - t_star)), 1.0, 1e-3);
      EXPECT_NEAR((p.v[0].x - p.omega[0].y * r) / belt, 1.0, 1e-3) << "rolling on the belt";
      while (sim.time() < t_carried + 0.1) sim.step();
      EXPECT_NEAR(p.v[0].x / belt, 1.0, 1e-3);
      EXPECT_LT(std::fabs(p.omega[0].y) * r, 1e-3 * belt);
    }
  }
}

// A steel sphere on a vibrating steel plate. The contact is stiff: its normal
// frequency omega_n = sqrt(S_n / m), S_n = 2 E* sqrt(R d), is ~2.4e4 rad/s
// against 2 pi f = 63 rad/s, so the sphere follows the plate quasi-statically
// (N deviates from m (g + Z'') by ~(2 pi f / omega_n) Gamma < 1%, damped by
// e = 0.9 well before take-off). It leaves when the overlap, not N, reaches
// zero: the unclamped dashpot holds it a little longer, for a fraction of a
// contact period. The take-off phase is therefore checked to within one
// contact period, 2 pi f * 2 pi / omega_n ~ 0.016 rad (take-off at Gamma = 2 is
// at 0.52 rad).
TEST(WallMotion, SphereOnVibratingPlateStaysBelowGammaOneAndTakesOffAbove) {
  const double r = 0.005, f = 10, dt = 1e-6;
  const double m = kSteel.density * 4.0 / 3.0 * kPi * r * r * r;
  const double es = effective_youngs(kSteel, kSteel);
  const double d0 = std::pow(m * kG / (4.0 / 3.0 * es * std::sqrt(r)), 2.0 / 3.0);
  const double omega_n = std::sqrt(2 * es * std::sqrt(r * d0) / m);
  const double phase_tol = 2 * kPi * f * 2 * kPi / omega_n;
  ASSERT_LT(phase_tol, 0.02);
  for (double gamma : {0.5, 0.9, 2.0, 4.0}) {
    PairInput pi;
    pi.restitution = 0.9;
    pi.friction = 0.5;
    Simulation sim = testing::make_sim(kSteel, kSteel, pi, dt, {0, 0, -kG});
    Wall plate;
    plate.species = 1;
    plate.motion.type = MotionType::Vibration;
    plate.motion.axis = {0, 0, 1};
    plate.motion.frequency = f;
    plate.motion.amplitude = Motion::amplitude_from_gamma(gamma, f);
    plate.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(plate);
    // Start moving with the plate (Z'(0) = A 2 pi f), so that only the plate's
    // acceleration acts on the contact.
    sim.add_particle(0, r, {0, 0, r - d0}, {0, 0, plate.motion.amplitude * 2 * kPi * f});
    sim.compute_forces();
    const double period = 1 / f;
    double takeoff = -1;
    double worst_gap = -1e300;
    while (sim.time() < 2 * period && takeoff < 0) {
      sim.step();
      const double z_plate = sim.walls()[0].pose.displacement.z;
      worst_gap = std::max(worst_gap, sim.particles().x[0].z - r - z_plate);
      if (sim.stats().wall_contacts == 0) takeoff = sim.time();
    }
    if (gamma < 1) {
      EXPECT_LT(takeoff, 0) << "left the plate at Gamma = " << gamma;
      EXPECT_LT(worst_gap, 0) << gamma;  // always overlapping
      // And moves with it: overlap stays within a factor (1 +- Gamma)^(2/3) of static.
      const double d = r + sim.walls()[0].pose.displacement.z - sim.particles().x[0].z;
      EXPECT_GT(d, 0.9 * std::pow(1 - gamma, 2.0 / 3.0) * d0);
      EXPECT_LT(d, 1.1 * std::pow(1 + gamma, 2.0 / 3.0) * d0);
    } else {
      ASSERT_GT(takeoff, 0) << "never left the plate at Gamma = " << gamma;
      const double phase = 2 * kPi * f * takeoff;
      EXPECT_NEAR(phase, std::asin(1 / gamma), phase_tol) << "Gamma = " << gamma;
    }
  }
}

// ------------------------------------------------------------ touch()

void expect_contact(const std::optional<WallContact>& c, Vec3 normal, double overlap, Vec3 point,
                    const char* what) {
  ASSERT_TRUE(c.has_value()) << what;
  expect_vec_near(c->normal, normal, 1e-12, what);
  EXPECT_NEAR(c->overlap, overlap, 1e-12) << what;
  expect_vec_near(c->point, point, 1e-12, what);
}

TEST(WallTouch, Plane) {
  const Primitive p = make_plane({0, 0, 1}, {0, 0, 2});
  expect_contact(touch(p, {0.3, 0.4, 1.07}, 0.1), {0, 0, 1}, 0.03, {0.3, 0.4, 1}, "above");
  EXPECT_FALSE(touch(p, {0.3, 0.4, 1.1}, 0.1)) << "just touching is no contact";
  expect_contact(touch(p, {0, 0, 0.98}, 0.1), {0, 0, 1}, 0.12, {0, 0, 1}, "centre behind: one-sided");
}

TEST(WallTouch, CylinderInsideAndOutside) {
  const Vec3 axis = normalized(Vec3{0, 0, 1});
  const Primitive in = make_cylinder({0, 0, 0}, axis, 1.0, -1, 1, true);
  const Primitive out = make_cylinder({0, 0, 0}, axis, 1.0, -1, 1, false);
  const Vec3 e{0.6, 0.8, 0};
  expect_contact(touch(in, e * 0.95 + Vec3{0, 0, 0.3}, 0.1), -e, 0.05, e + Vec3{0, 0, 0.3}, "inside");
  EXPECT_FALSE(touch(in, e * 0.85, 0.1)) << "inside, clear of the wall";
  EXPECT_FALSE(touch(in, e * 0.95 + Vec3{0, 0, 1.2}, 0.1)) << "beyond s_max";
  expect_contact(touch(out, e * 1.05 + Vec3{0, 0, -0.5}, 0.1), e, 0.05, e + Vec3{0, 0, -0.5}, "outside");
  EXPECT_FALSE(touch(out, e * 1.15, 0.1)) << "outside, clear";
  // A tilted axis through an offset point.
  const Vec3 a = normalized(Vec3{1, 1, 0}), c{1, 2, 3};
  const Primitive tilted = make_cylinder(c, a, 0.5, -10, 10, true);
  const Vec3 radial{0, 0, 1};  // perpendicular to a
  expect_contact(touch(tilted, c + a * 2.0 + radial * 0.42, 0.1), -radial, 0.02, c + a * 2.0 + radial * 0.5,
                 "tilted");
}

TEST(WallTouch, ConeFaceAndRims) {
  // Funnel widening upwards: radius 0.1 at s = 0, 0.2 at s = 0.1 (45 degrees).
  const Primitive cone = make_cone({0, 0, 0}, {0, 0, 1}, 0.0, 0.1, 0.1, 0.2);
  const double h = std::sqrt(0.5);
  {
    // Centre at (rho, s) = (0.14, 0.05): distance to the line rho = 0.1 + s is
    // |0.14 - 0.15| / sqrt 2; the inward normal is (-1, 0, 1) / sqrt 2.
    const double dist = 0.01 * h;
    const Vec3 x{0.14, 0, 0.05}, n{-h, 0, h};
    expect_contact(touch(cone, x, 0.01), n, 0.01 - dist, x - n * dist, "face");
    // The same in another azimuth.
    const Vec3 e{0.6, -0.8, 0};
    const Vec3 x2 = e * 0.14 + Vec3{0, 0, 0.05}, n2 = e * -h + Vec3{0, 0, h};
    expect_contact(touch(cone, x2, 0.01), n2, 0.01 - dist, x2 - n2 * dist, "face, rotated azimuth");
    EXPECT_FALSE(touch(cone, x, 0.007)) << "face, clear";
  }
  // Above the top rim (rho = 0.2, s = 0.1): closest point is the rim.
  expect_contact(touch(cone, {0.2, 0, 0.105}, 0.01), {0, 0, 1}, 0.005, {0.2, 0, 0.1}, "top rim");
  // Below the bottom rim (rho = 0.1, s = 0), approached from below and outside.
  expect_contact(touch(cone, {0.1 + 0.006, 0, -0.008}, 0.02), {0.6, 0, -0.8}, 0.01, {0.1, 0, 0}, "bottom rim");
  // Hopper narrowing upwards: radius 0.2 at s = 0, 0.1 at s = 0.1; inward normal (-1, 0, -1)/sqrt 2.
  const Primitive hopper = make_cone({0, 0, 0}, {0, 0, 1}, 0.0, 0.2, 0.1, 0.1);
  {
    const Vec3 x{0.14, 0, 0.05}, n{-h, 0, -h};
    const double dist = 0.01 * h;  // |0.14 + 0.05 - 0.2| / sqrt 2
    expect_contact(touch(hopper, x, 0.01), n, 0.01 - dist, x - n * dist, "hopper face");
  }
  // Against an independent oracle: the distance from the centre's meridional
  // point (s, rho) to the generator segment, sampled finely.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 200; ++k) {
    const double s = 0.1 * u(rng), phi = 2 * kPi * u(rng);
    const double wall_rho = 0.1 + s;
    const double rho = wall_rho - 0.002 - 0.01 * u(rng);  // inside, near the wall
    const Vec3 e{std::cos(phi), std::sin(phi), 0};
    const Vec3 x = e * rho + Vec3{0, 0, s};
    double best = 1e300, bs = 0, br = 0;
    for (int i = 0; i <= 200000; ++i) {
      const double t = i / 200000.0, ss = 0.1 * t, rr = 0.1 + 0.1 * t;
      const double d2 = (ss - s) * (ss - s) + (rr - rho) * (rr - rho);
      if (d2 < best) best = d2, bs = ss, br = rr;
    }
    const double dist = std::sqrt(best);
    const double radius = dist + 0.002;
    const auto c = touch(cone, x, radius);
    ASSERT_TRUE(c) << k;
    EXPECT_NEAR(c->overlap, radius - dist, 1e-6) << k;
    expect_vec_near(c->point, e * br + Vec3{0, 0, bs}, 1e-6, "oracle contact point");
  }
}

TEST(WallTouch, DiskTwoSidedWithRoundedRim) {
  const Primitive d = make_disk({0, 0, 0}, {0, 0, 1}, 1.0);
  expect_contact(touch(d, {0.3, 0.2, 0.05}, 0.1), {0, 0, 1}, 0.05, {0.3, 0.2, 0}, "above");
  expect_contact(touch(d, {0.3, 0.2, -0.05}, 0.1), {0, 0, -1}, 0.05, {0.3, 0.2, 0}, "below");
  expect_contact(touch(d, {1.05, 0, 0}, 0.1), {1, 0, 0}, 0.05, {1, 0, 0}, "beside the rim");
  expect_contact(touch(d, {1.03, 0, 0.04}, 0.1), {0.6, 0, 0.8}, 0.05, {1, 0, 0}, "rim, diagonal");
  EXPECT_FALSE(touch(d, {1.08, 0, 0.08}, 0.1)) << "clear of the rim";
  EXPECT_FALSE(touch(d, {0.3, 0.2, 0.1}, 0.1)) << "just touching";
}

TEST(WallTouch, RectangleFaceEdgeCorner) {
  // Normal z, u along x (given tilted: the builder projects it into the plane).
  const Primitive rc = make_rectangle({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, 1.0, 0.5);
  expect_vec_near(rc.u, {1, 0, 0}, 1e-15, "u projected");
  expect_vec_near(rc.v, {0, 1, 0}, 1e-15, "v = n x u");
  expect_contact(touch(rc, {0.5, 0.2, 0.05}, 0.1), {0, 0, 1}, 0.05, {0.5, 0.2, 0}, "face above");
  expect_contact(touch(rc, {0.5, 0.2, -0.05}, 0.1), {0, 0, -1}, 0.05, {0.5, 0.2, 0}, "face below");
  expect_contact(touch(rc, {1.03, 0.2, 0.04}, 0.1), {0.6, 0, 0.8}, 0.05, {1, 0.2, 0}, "edge");
  expect_contact(touch(rc, {1.03, 0.54, 0}, 0.1), {0.6, 0.8, 0}, 0.05, {1, 0.5, 0}, "corner");
  EXPECT_FALSE(touch(rc, {1.2, 0.2, 0}, 0.1)) << "beyond the edge";
}

TEST(WallTouch, BoxFacesInwardNormalsAndOpenFaces) {
  const Vec3 lo{0, 0, 0}, hi{1, 2, 3};
  const auto faces = make_box(lo, hi, {"+z"});
  ASSERT_EQ(faces.size(), 5u);
  auto hits = [&](Vec3 x, double r) {
    std::vector<WallContact> out;
    for (const Primitive& f : faces)
      if (auto c = touch(f, x, r)) out.push_back(*c);
    return out;
  };
  // One face at a time, each with its inward normal.
  struct Probe {
    Vec3 x, n;
  };
  for (const Probe& pr : {Probe{{0.05, 1, 1.5}, {1, 0, 0}}, Probe{{0.95, 1, 1.5}, {-1, 0, 0}},
                          Probe{{0.5, 0.05, 1.5}, {0, 1, 0}}, Probe{{0.5, 1.95, 1.5}, {0, -1, 0}},
                          Probe{{0.5, 1, 0.05}, {0, 0, 1}}}) {
    const auto h = hits(pr.x, 0.1);
    ASSERT_EQ(h.size(), 1u);
    expect_vec_near(h[0].normal, pr.n, 1e-15, "face normal");
    EXPECT_NEAR(h[0].overlap, 0.05, 1e-12);
    expect_vec_near(h[0].point, pr.x - pr.n * 0.05, 1e-12, "face point");
  }
  // The open top: nothing.
  EXPECT_TRUE(hits({0.5, 1, 2.95}, 0.1).empty());
  // A corner: three faces, each overlap 0.05.
  const auto corner = hits({0.05, 0.05, 0.05}, 0.1);
  ASSERT_EQ(corner.size(), 3u);
  for (const auto& c : corner) EXPECT_NEAR(c.overlap, 0.05, 1e-12);
  // Clear of all faces in the middle.
  EXPECT_TRUE(hits({0.5, 1, 1.5}, 0.1).empty());
  // A face reaches r beyond its rectangle and no further (faces[0] is -x).
  EXPECT_TRUE(touch(faces[0], {0.05, -0.05, 1.5}, 0.1).has_value());
  EXPECT_FALSE(touch(faces[0], {0.05, -0.5, 1.5}, 0.1).has_value());
  EXPECT_FALSE(touch(faces[0], {0.05, 1, 3.2}, 0.1).has_value());
}

// The engine evaluates touch() in the wall's own frame (Wall::to_local) and
// turns the normal back (Wall::dir_to_world): a translated plane and a
// rectangle rotated by 90 degrees about x.
TEST(WallTouch, MovedWallsAreTouchedInTheirOwnFrame) {
  Wall plane;
  plane.motion.type = MotionType::Translation;
  plane.motion.velocity = {0, 0, 1};
  plane.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  plane.pose = pose_at(plane.motion, 0.5);  // the plane is at z = 0.5
  {
    const auto c = touch(plane.primitives[0], plane.to_local({0.2, 0.3, 0.59}), 0.1);
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->overlap, 0.01, 1e-12);
    expect_vec_near(plane.to_world(c->point), {0.2, 0.3, 0.5}, 1e-12, "point");
  }
  Wall plate;
  plate.motion.type = MotionType::Rotation;
  plate.motion.axis = {1, 0, 0};
  plate.motion.pivot = {0, 0, 0};
  plate.motion.omega = kPi / 2;  // a quarter turn after 1 s
  plate.primitives.push_back(make_rectangle({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 1.0, 0.5));
  plate.pose = pose_at(plate.motion, 1.0);
  // The plate's normal z is now -y... rotate((0,0,1), x, pi/2) = (0, -1, 0).
  const Vec3 x{0.5, -0.05, 0.2};
  const auto c = touch(plate.primitives[0], plate.to_local(x), 0.1);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->overlap, 0.05, 1e-12);
  expect_vec_near(plate.dir_to_world(c->normal), {0, -1, 0}, 1e-12, "rotated normal");
  expect_vec_near(plate.to_world(c->point), {0.5, 0, 0.2}, 1e-12, "rotated point");
}

// Wall::bake_pose makes the current pose the geometry (so that a new motion
// starts where the wall is): every primitive must touch every sphere exactly
// as before, in world coordinates, and the pose must be reset.
TEST(WallTouch, BakePoseKeepsTheWorldGeometry) {
  std::vector<Primitive> prims = {
      make_plane({0, 0, -0.5}, {0, 0.2, 1}),
      make_rectangle({0.1, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.4, 0.3),
      make_disk({0, 0.1, 0}, {0, 1, 0}, 0.35),
      make_cylinder({0, 0, 0}, {0, 0, 1}, 0.6, -0.5, 0.5, true),
      make_cylinder({0, 0, 0}, {1, 0, 0}, 0.2, -0.5, 0.5, false),
      make_cone({0, 0, 0}, {0, 0, 1}, -0.3, 0.2, 0.3, 0.5),
  };
  for (const Primitive& f : make_box({-0.7, -0.7, -0.7}, {0.7, 0.7, 0.7}, {"+y"})) prims.push_back(f);
  std::vector<Wall> walls(2);
  walls[0].motion.type = MotionType::Rotation;
  walls[0].motion.axis = normalized(Vec3{1, 1, 0});
  walls[0].motion.pivot = {0.1, 0.2, 0.3};
  walls[0].motion.omega = 1.3;
  walls[1].motion.type = MotionType::Vibration;
  walls[1].motion.axis = normalized(Vec3{0, 1, 1});
  walls[1].motion.amplitude = 0.05;
  walls[1].motion.frequency = 3;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (Wall& w : walls) {
    w.primitives = prims;
    w.pose = pose_at(w.motion, 0.7);
    Wall baked = w;
    baked.bake_pose();
    EXPECT_EQ(baked.pose.angle, 0.0);
    expect_vec_near(baked.pose.displacement, {}, 0, "pose reset");
    int compared = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vec3 x{u(rng), u(rng), u(rng)};
      const double r = 0.05 + 0.1 * (u(rng) + 0.8);
      for (std::size_t i = 0; i < prims.size(); ++i) {
        const auto before = touch(w.primitives[i], w.to_local(x), r);
        const auto after = touch(baked.primitives[i], baked.to_local(x), r);
        ASSERT_EQ(before.has_value(), after.has_value()) << "primitive " << i;
        if (!before) continue;
        ++compared;
        EXPECT_NEAR(before->overlap, after->overlap, 1e-12) << i;
        expect_vec_near(w.dir_to_world(before->normal), baked.dir_to_world(after->normal), 1e-12, "normal");
        expect_vec_near(w.to_world(before->point), baked.to_world(after->point), 1e-12, "point");
      }
    }
    EXPECT_GT(compared, 1000);
  }
}

}  // namespace
}  // namespace demix

namespace demix {
namespace {

// A table motion interpolates displacement and angle linearly, with the
// segment's slope as velocity, and holds the last row; a rotation with a
// pivot velocity is a rotation plus a translation.
TEST(WallMotion, TableAndComposedMotions) {
  MotionTable tb;
  tb.time = {0.0, 1.0, 3.0};
  tb.displacement = {{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.2, 0}};
  tb.angle = {0.0, 0.5, 0.5};
  Motion m;
  m.type = MotionType::Table;
  m.table = 0;
  m.axis = {0, 0, 1};
  m.start_time = 2.0;
  const std::vector<MotionTable> tables{tb};
  Pose p = pose_at(m, 2.5, tables);  // 0.5 s into the table
  EXPECT_NEAR(p.displacement.x, 0.05, 1e-15);
  EXPECT_NEAR(p.velocity.x, 0.1, 1e-15);
  EXPECT_NEAR(p.angle, 0.25, 1e-15);
  EXPECT_NEAR(p.angular_velocity.z, 0.5, 1e-15);
  p = pose_at(m, 4.0, tables);  // 2 s in: second segment
  EXPECT_NEAR(p.displacement.y, 0.1, 1e-15);
  EXPECT_NEAR(p.velocity.y, 0.1, 1e-15);
  EXPECT_NEAR(p.angle, 0.5, 1e-15);
  p = pose_at(m, 10.0, tables);  // after the end: held
  EXPECT_EQ(p.displacement, (Vec3{0.1, 0.2, 0}));
  EXPECT_EQ(p.velocity, Vec3{});

  Motion r;
  r.type = MotionType::Rotation;
  r.axis = {0, 0, 1};
  r.omega = 2.0;
  r.velocity = {0, 0, -0.5};
  p = pose_at(r, 0.3);
  EXPECT_NEAR(p.angle, 0.6, 1e-15);
  EXPECT_NEAR(p.displacement.z, -0.15, 1e-15);
  EXPECT_NEAR(p.velocity.z, -0.5, 1e-15);
}

}  // namespace
}  // namespace demix
