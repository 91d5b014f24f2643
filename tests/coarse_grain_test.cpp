// Coarse-grained fields against configurations whose fields are known:
// lattices (uniform by translation symmetry), rigid rotation and simple
// shear (velocity linear in position, so the centroid velocity and the
// least-squares gradient are exact for any packing), mass and force
// balances summed over the grid; the probe online and from frames.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "measure/coarse_grain.hpp"
#include "run/analyze.hpp"
#include "run/run.hpp"
#include "scenario/scenario.hpp"

namespace demix {
namespace {

namespace fs = std::filesystem;

void add(Snapshot& s, int species, Vec3 x, Vec3 v, double radius, double density = 2500) {
  s.id.push_back(static_cast<std::int64_t>(s.id.size()));
  s.species.push_back(species);
  s.radius.push_back(radius);
  s.mass.push_back(density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
  s.x.push_back(x);
  s.v.push_back(v);
}

// A simple cubic lattice of spacing a filling [0, n a)^3, every second
// particle of species 1.
Snapshot lattice(int n, double a, double radius) {
  Snapshot s;
  s.species_names = {"a", "b"};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) add(s, (i + j + k) % 2, {(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a}, {}, radius);
  return s;
}

// Random positions in a box, away from its faces by `margin`.
Snapshot random_bed(int count, Vec3 lo, Vec3 hi, double radius, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Snapshot s;
  s.species_names = {"a", "b"};
  for (int p = 0; p < count; ++p) {
    const Vec3 x{lo.x + (hi.x - lo.x) * u(rng), lo.y + (hi.y - lo.y) * u(rng), lo.z + (hi.z - lo.z) * u(rng)};
    add(s, p % 2, x, {}, radius * (0.7 + 0.6 * u(rng)));
  }
  return s;
}

CoarseGrainSpec cartesian(int nu, int nv, int nw, double h, double width) {
  CoarseGrainSpec g;
  g.cells[0] = nu;
  g.cells[1] = nv;
  g.cells[2] = nw;
  g.cell[0] = g.cell[1] = g.cell[2] = h;
  g.width = width;
  g.species = 2;
  return g;
}

// On a simple cubic lattice of spacing a with cells of size a centred on the
// particles, every interior cell sees the same particles at the same
// distances, so the solid fraction is the lattice's, (4/3) pi r^3 / a^3,
// to round-off, in 1D, 2D and 3D grids, and each species holds half.
TEST(CoarseGrain, LatticeGivesAFlatSolidFractionEqualToThePackedOne) {
  const int n = 16;
  const double a = 0.004, r = 0.0018;
  const Snapshot s = lattice(n, a, r);
  const double packed = 4.0 / 3.0 * std::numbers::pi * r * r * r / (a * a * a);
  for (int dims = 1; dims <= 3; ++dims) {
    // Resolved axes: w; then u, w; then u, v, w. An averaged axis spans the whole lattice.
    CoarseGrainSpec g = cartesian(dims >= 2 ? n : 1, dims == 3 ? n : 1, n, a, 1.2 * a);
    for (int ax = 0; ax < 3; ++ax)
      if (g.cells[ax] == 1) g.cell[ax] = n * a;
    CoarseGrainer cg(g, 2);
    cg.add(s);
    const CgField f = cg.field();
    const int margin = 4;  // the kernel reaches 3 w = 3.6 a: cells beyond it from the edges are interior
    int checked = 0;
    for (int c = 0; c < f.count; ++c) {
      const Vec3 q = cg.centre(c);
      bool interior = true;
      for (int ax = 0; ax < 3; ++ax)
        if (g.cells[ax] > 1 && (q[ax] < margin * a || q[ax] > (n - margin) * a)) interior = false;
      if (!interior) continue;
      EXPECT_NEAR(f.solid_fraction[c], packed, 1e-12 * packed) << dims << "D cell " << c;
      EXPECT_NEAR(f.density[c], 2500 * packed, 1e-9);
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
  // The kernel's cell weights of one particle (w = 1.2 a) against erf
  // differences written out: the middle cell holds erf(0.5 a / (sqrt 2 w)).
  CoarseGrainSpec g = cartesian(1, 1, 9, a, 1.2 * a);
  CoarseGrainer one(g, 2);
  Snapshot p;
  add(p, 0, {0.5 * a, 0.5 * a, 4.5 * a}, {}, r);
  one.add(p);
  const CgField f = one.field();
  const double w = 1.2 * a, norm_c = std::erf(3 / std::sqrt(2.0));
  const double middle = std::erf(0.5 * a / (std::sqrt(2.0) * w)) / norm_c;
  EXPECT_NEAR(f.density[4] * f.volume[4], p.mass[0] * middle, 1e-15 * p.mass[0]);
}

// The integral of the density over the grid is the particles' mass, to
// round-off, when every kernel lies inside the grid: Cartesian 3D and 2D,
// and rings about an axis (where the kernel's radial part is Rice's).
TEST(CoarseGrain, MassIsConserved) {
  const double h = 0.005, w = 0.004;
  {
    const Snapshot s = random_bed(500, {0.02, 0.02, 0.02}, {0.08, 0.08, 0.08}, 0.0015, 5);
    double m = 0;
    for (double x : s.mass) m += x;
    CoarseGrainer cg(cartesian(20, 20, 20, h, w), 2);
    cg.add(s);
    EXPECT_NEAR(cg.field().mass, m, 1e-13 * m);
    CoarseGrainSpec g2 = cartesian(20, 1, 20, h, w);
    g2.cell[1] = 0.1;  // the slab holds every particle
    CoarseGrainer c2(g2, 2);
    c2.add(s);
    EXPECT_NEAR(c2.field().mass, m, 1e-13 * m);
  }
  {
    // Rings: particles anywhere within r < 0.05 (including on the axis) and
    // 0.02 < z < 0.08 on a grid r < 0.08, 0 < z < 0.1.
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    Snapshot s;
    while (s.size() < 400) {
      const Vec3 x{0.05 * u(rng), 0.05 * u(rng), 0.05 + 0.03 * u(rng)};
      if (x.x * x.x + x.y * x.y < 0.05 * 0.05) add(s, 0, x, {}, 0.0015);
    }
    add(s, 1, {0, 0, 0.05}, {}, 0.0015);  // on the axis itself
    double m = 0;
    for (double x : s.mass) m += x;
    CoarseGrainSpec g;
    g.geometry = CgGeometry::Axisymmetric;
    g.cells[0] = 16;
    g.cells[2] = 20;
    g.cell[0] = g.cell[2] = h;
    g.width = w;
    g.species = 2;
    CoarseGrainer cg(g, 2);
    cg.add(s);
    EXPECT_NEAR(cg.field().mass, m, 1e-13 * m);
  }
}

// A uniform bed reads uniform up to the axis on an r-z grid: the azimuthal
// average of a 3D Gaussian is Rice's distribution, so a fine lattice
// (spacing w/2, many particles per kernel) gives its solid fraction in every
// ring, the innermost included. Tolerance: the lattice sum of a Gaussian
// cut off at 5 w deviates from its integral by about exp(-12.5) = 4e-6 of
// the peak per cell edge; 2e-3 covers that and the cut rings at the bed's edge.
TEST(CoarseGrain, UniformBedIsUniformUpToTheAxisOnRings) {
  const double a = 0.001, w = 0.002, r = 0.0004;
  Snapshot s;
  for (int k = 0; k < 60; ++k)
    for (int j = -40; j < 40; ++j)
      for (int i = -40; i < 40; ++i) {
        const Vec3 x{(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a};
        if (x.x * x.x + x.y * x.y < 0.04 * 0.04) add(s, 0, x, {}, r);
      }
  CoarseGrainSpec g;
  g.geometry = CgGeometry::Axisymmetric;
  g.cells[0] = 10;
  g.cells[2] = 12;
  g.cell[0] = g.cell[2] = 0.005;
  g.width = w;
  g.cutoff = 5;
  g.species = 1;
  CoarseGrainer cg(g, 1);
  cg.add(s);
  const CgField f = cg.field();
  const double packed = 4.0 / 3.0 * std::numbers::pi * r * r * r / (a * a * a);
  for (int iz = 3; iz < 9; ++iz)  // 15 to 45 mm: 1.5 cells of kernel from the bed's base and top
    for (int ir = 0; ir < 5; ++ir) {  // to 25 mm: the bed reaches 40 mm
      const int c = ir + 10 * iz;
      EXPECT_NEAR(f.solid_fraction[c], packed, 2e-3 * packed) << "ring " << ir << " row " << iz;
    }
}

// v = omega x (x - c) is linear in x, so each cell's mean velocity is the
// velocity at its mass centroid and the least-squares gradient is exact:
// shear rate zero to round-off, for a random packing. About the grid's w
// axis in a drum-like cross-section (u, w resolved, v averaged), and about
// the axis of an r-z grid.
TEST(CoarseGrain, RigidRotationGivesOmegaCrossRAndNoShear) {
  const double omega = 2.0;
  Snapshot s = random_bed(3000, {0.0, 0.0, 0.0}, {0.1, 0.02, 0.1}, 0.0015, 11);
  const Vec3 c{0.05, 0.0, 0.05}, w_axis{0, omega, 0};
  for (std::size_t p = 0; p < s.size(); ++p) s.v[p] = cross(w_axis, s.x[p] - c);
  CoarseGrainSpec g = cartesian(20, 1, 20, 0.005, 0.005);
  g.cell[1] = 0.02;
  CoarseGrainer cg(g, 2);
  cg.add(s);
  const CgField f = cg.field();
  int checked = 0;
  for (int k = 0; k < f.count; ++k) {
    if (std::isnan(f.shear_rate[k])) continue;
    EXPECT_LT(f.shear_rate[k], 1e-11 * omega);
    const Vec3 x{f.centroid[k].x, 0.0, f.centroid[k].z};
    const Vec3 v = cross(w_axis, x - c);
    EXPECT_NEAR(f.velocity[k].x, v.x, 1e-13);
    EXPECT_NEAR(f.velocity[k].z, v.z, 1e-13);
    ++checked;
  }
  EXPECT_GT(checked, 300);
  // About the z axis on rings: u_theta = omega r at the centroid, zero shear rate.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Snapshot t;
  while (t.size() < 3000) {
    const Vec3 x{0.05 * u(rng), 0.05 * u(rng), 0.05 + 0.04 * u(rng)};
    if (x.x * x.x + x.y * x.y < 0.05 * 0.05) add(t, 0, x, cross(Vec3{0, 0, omega}, x), 0.0015);
  }
  CoarseGrainSpec r;
  r.geometry = CgGeometry::Axisymmetric;
  r.cells[0] = 10;
  r.cells[2] = 20;
  r.cell[0] = r.cell[2] = 0.005;
  r.width = 0.005;
  r.species = 1;
  CoarseGrainer rc(r, 1);
  rc.add(t);
  const CgField rf = rc.field();
  checked = 0;
  for (int k = 0; k < rf.count; ++k) {
    if (std::isnan(rf.shear_rate[k])) continue;
    EXPECT_LT(rf.shear_rate[k], 1e-11 * omega) << "ring cell " << k;
    EXPECT_NEAR(rf.velocity[k].y, omega * rf.centroid[k].x, 1e-13);
    EXPECT_NEAR(rf.velocity[k].x, 0.0, 1e-13);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// Simple shear v = (gamma z, 0, 0): shear rate gamma in every cell with a
// gradient, on a 1D column and on a 2D grid.
TEST(CoarseGrain, SimpleShearGivesItsShearRate) {
  const double gamma = 7.5;
  Snapshot s = random_bed(2000, {0, 0, 0}, {0.05, 0.05, 0.1}, 0.0015, 21);
  for (std::size_t p = 0; p < s.size(); ++p) s.v[p] = {gamma * s.x[p].z + 0.3, 0.0, 0.0};
  for (int nu : {1, 10}) {
    CoarseGrainSpec g = cartesian(nu, 1, 20, 0.005, 0.005);
    g.cell[0] = 0.05 / nu;
    g.cell[1] = 0.05;
    CoarseGrainer cg(g, 2);
    cg.add(s);
    const CgField f = cg.field();
    int checked = 0;
    for (int k = 0; k < f.count; ++k) {
      if (std::isnan(f.shear_rate[k])) continue;
      EXPECT_NEAR(f.shear_rate[k], gamma, 1e-10 * gamma);
      ++checked;
    }
    EXPECT_GT(checked, 10 * nu);
  }
}

// Stress: the kinetic part of two particles moving apart at +-V is m V^2 per
// volume (summed over the grid: 2 m V^2); the contact part of one pressed
// pair sums over the grid to F |b| (the line integral spreads all of it).
TEST(CoarseGrain, StressSumsToTheKineticAndContactTotals) {
  CoarseGrainSpec g = cartesian(10, 10, 10, 0.005, 0.005);
  g.stress = true;
  Snapshot s;
  const double V = 0.2;
  add(s, 0, {0.025, 0.025, 0.025}, {V, 0, 0}, 0.002);
  add(s, 0, {0.0285, 0.025, 0.025}, {-V, 0, 0}, 0.002);
  s.has_contacts = true;
  const double F = 3.0;
  s.contacts.push_back({0, 1, {0.02675, 0.025, 0.025}, {-1, 0, 0}, F});  // normal from 1 towards 0
  CoarseGrainer cg(g, 1);
  cg.add(s);
  const CgField f = cg.field();
  double kin_plus_contact = 0, yy = 0;
  for (int c = 0; c < f.count; ++c) {
    kin_plus_contact += f.stress[c][0] * f.volume[c];
    yy += f.stress[c][1] * f.volume[c];
  }
  // Kinetic: each cell's mean velocity is the weighted mean of +V and -V, so
  // sum_c (sum_i m_i v_i^2 W_ic - m_c u_c^2): exact total 2 m V^2 minus what
  // the cells' mean velocities carry; both particles overlap the same cells
  // nearly equally, which the test takes from the field itself.
  double mean_part = 0;
  for (int c = 0; c < f.count; ++c)
    if (!std::isnan(f.velocity[c].x)) mean_part += f.density[c] * f.volume[c] * f.velocity[c].x * f.velocity[c].x;
  const double m = s.mass[0];
  EXPECT_NEAR(kin_plus_contact, 2 * m * V * V - mean_part + F * 0.0035, 1e-12);
  EXPECT_NEAR(yy, 0.0, 1e-15);
  EXPECT_GT(F * 0.0035, 2 * m * V * V);  // the contact part dominates the check
}

const char* kScenario = R"(
[simulation]
time_step = 2e-5
seed = 4
domain = { min = [-0.03, -0.03, -0.01], max = [0.03, 0.03, 0.1] }

[[species]]
name = "big"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25

[[species]]
name = "fine"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25

[contact]
restitution = 0.3
friction = 0.5

[[wall]]
name = "box"
species = "big"
type = "box"
min = [-0.02, -0.02, 0.0]
max = [0.02, 0.02, 0.1]

[output]
frame_interval = 0.02
contacts = true

[[stage]]
name = "pour"
end = { time = 0.1 }
[[stage.insert]]
region = { box = { min = [-0.018, -0.018, 0.002], max = [0.018, 0.018, 0.04] } }
count = 60
[[stage.insert.component]]
species = "big"
diameter = 0.005
fraction = 0.5
[[stage.insert.component]]
species = "fine"
diameter = 0.003
fraction = 0.5

[[probe]]
name = "xz"
measure = "coarse_grain"
origin = [-0.02, -0.02, 0.0]
cells = [8, 1, 10]
cell = [0.005, 0.04, 0.005]
width = 0.004
stress = true
window = 0.04
every = 0.02

[[probe]]
name = "rz"
measure = "coarse_grain"
geometry = "axisymmetric"
species = ["fine"]
cells = [5, 10]
cell = 0.005
every = 0.02
)";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The probe's files are the same online and from the frames (demix analyze).
TEST(CoarseGrainProbe, OnlineAndOfflineGiveTheSameFiles) {
  const fs::path dir = fs::temp_directory_path() / "demix_coarse_grain_probe";
  fs::remove_all(dir);
  const Scenario sc = parse_scenario(kScenario, "cg.toml");
  RunOptions opt;
  opt.out_dir = (dir / "run").string();
  opt.progress = false;
  run_scenario(sc, opt);
  analyze_run(sc, opt.out_dir, (dir / "offline").string());
  for (const char* name : {"xz.csv", "xz.json", "rz.csv", "rz.json"}) {
    const std::string online = read_text(dir / "run" / "probes" / name);
    EXPECT_FALSE(online.empty()) << name;
    EXPECT_EQ(online, read_text(dir / "offline" / name)) << name;
  }
  // Windows of 0.04 s at samples every 0.02 s: t = 0, 0.02 | 0.04, 0.06 | 0.08, 0.1.
  const std::string j = read_text(dir / "run" / "probes" / "xz.json");
  EXPECT_NE(j.find("\"samples\": 2"), std::string::npos);
  const std::string head = read_text(dir / "run" / "probes" / "rz.csv").substr(0, 200);
  EXPECT_EQ(head.rfind("time_start_s,time_end_s,samples,ir,iz,r_m,z_m,solid_fraction,density_kg_m3,fraction_fine,", 0), 0u);
}

}  // namespace
}  // namespace demix
