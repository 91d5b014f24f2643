// Fitting the continuum model: parameters recovered from a synthetic run of
// the solver itself, exactly without noise and within their standard errors
// with noise; model and fit files rejected with file:line:key errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "continuum/fit.hpp"
#include "continuum/model.hpp"

namespace demix::continuum {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("demix_continuum_fit_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// A column of 40 cells, large over small from a homogeneous start, at
// S = 1.2 m/s and D = 0.04 m^2/s, compared at t = 0.25 s (before the steady
// state, which would depend on S / D alone).
const char* kColumn = R"([model]
species = ["large", "small"]

[run]
end_time = 0.25
scheme = "muscl"

[grid]
cells = [1, 40]
size = [1.0, 1.0]

[segregation]
diffusion = 0.04
[[segregation.pair]]
rising = "large"
sinking = "small"
velocity = 1.2

[initial]
fractions = [0.5, 0.5]
)";

// The small species' concentration at the cell centres, written as a profile data file.
void write_profile(const fs::path& file, const ModelConfig& m, double noise, unsigned seed) {
  const ModelRun r = run_model(m);
  std::mt19937_64 rng(seed);
  // A normal distribution needs a positive deviation (libstdc++'s assertions check it); without noise it
  // is never drawn.
  std::normal_distribution<double> n(0, noise > 0 ? noise : 1.0);
  std::ofstream o(file);
  o << "z_m,small\n";
  const FieldSnapshot& f = r.fields.back();
  for (int k = 0; k < r.grid.nz; ++k) o << r.grid.zc(k) << "," << f.fraction[1][k] + (noise > 0 ? n(rng) : 0.0) << "\n";
}

std::string fit_text(double s0, double d0) {
  return "[fit]\nmodel = \"column.toml\"\n"
         "[[fit.parameter]]\nname = \"velocity\"\npair = [\"large\", \"small\"]\nstart = " +
         std::to_string(s0) +
         "\nupper = 10.0\n"
         "[[fit.parameter]]\nname = \"diffusion\"\nstart = " +
         std::to_string(d0) +
         "\nupper = 1.0\n"
         "[fit.data]\nobservable = \"profile\"\nfile = \"profile.csv\"\nspecies = [\"small\"]\n";
}

TEST(ContinuumFit, RecoversTheParametersOfItsOwnRunExactly) {
  const fs::path dir = scratch("exact");
  write(dir / "column.toml", kColumn);
  const ModelConfig truth = load_model((dir / "column.toml").string());
  write_profile(dir / "profile.csv", truth, 0, 0);
  // setprecision: the data file holds the model's values to 6 digits only by
  // default; write them to 17 so that the truth is an exact zero of the residuals.
  {
    const ModelRun r = run_model(truth);
    std::ofstream o(dir / "profile.csv");
    o.precision(17);
    o << "z_m,small\n";
    for (int k = 0; k < r.grid.nz; ++k) o << r.grid.zc(k) << "," << r.fields.back().fraction[1][k] << "\n";
  }
  write(dir / "fit.toml", fit_text(0.5, 0.1));
  const FitConfig f = load_fit((dir / "fit.toml").string());
  const FitReport rep = run_fit(f, (dir / "out").string());
  ASSERT_TRUE(rep.result.converged) << rep.result.message;
  EXPECT_NEAR(rep.result.parameters[0], 1.2, 1e-6 * 1.2);
  EXPECT_NEAR(rep.result.parameters[1], 0.04, 1e-6 * 0.04);
  EXPECT_LT(rep.fit.rms, 1e-8);
  EXPECT_GT(rep.solves, 3);
  EXPECT_TRUE(fs::exists(dir / "out" / "fit.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "points.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "fit" / "fields.csv"));
}

// Gaussian noise of sigma = 0.01 on the 40 values: the fitted values lie
// within three standard errors of the truth (a 99.7 % interval each; the
// seed is fixed, so the test is deterministic), the residual variance is
// sigma^2 within its sampling spread (chi-square with 38 degrees of freedom:
// 0.55 to 1.6 sigma^2 at 99 %), and the standard errors shrink with the noise.
TEST(ContinuumFit, RecoversTheParametersWithinTheirErrorsFromNoisyData) {
  const double sigma = 0.01;
  const fs::path dir = scratch("noisy");
  write(dir / "column.toml", kColumn);
  const ModelConfig truth = load_model((dir / "column.toml").string());
  write_profile(dir / "profile.csv", truth, sigma, 42);
  write(dir / "fit.toml", fit_text(0.8, 0.08));
  const FitReport rep = run_fit(load_fit((dir / "fit.toml").string()), (dir / "out").string());
  ASSERT_TRUE(rep.result.converged) << rep.result.message;
  const double s = rep.result.parameters[0], d = rep.result.parameters[1];
  const double se_s = rep.result.standard_errors[0], se_d = rep.result.standard_errors[1];
  std::printf("noisy fit: S = %.4f +- %.4f (1.2), D = %.5f +- %.5f (0.04)\n", s, se_s, d, se_d);
  EXPECT_GT(se_s, 0);
  EXPECT_GT(se_d, 0);
  EXPECT_LT(std::fabs(s - 1.2), 3 * se_s);
  EXPECT_LT(std::fabs(d - 0.04), 3 * se_d);
  const double variance = rep.fit.rss / (rep.fit.points - 2);
  EXPECT_GT(variance, 0.55 * sigma * sigma);
  EXPECT_LT(variance, 1.6 * sigma * sigma);
  // Ten times the noise, about ten times the errors.
  write_profile(dir / "profile.csv", truth, 10 * sigma, 42);
  const FitReport loud = run_fit(load_fit((dir / "fit.toml").string()), (dir / "loud").string());
  EXPECT_GT(loud.result.standard_errors[0], 5 * se_s);
}

void expect_error(const std::string& text, const std::string& where, const std::string& what) {
  const fs::path dir = scratch("errors");
  write(dir / "m.toml", text);
  try {
    const ModelConfig m = load_model((dir / "m.toml").string());
    (void)run_model(m);
    ADD_FAILURE() << "no error for: " << what;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto at = s.find(a);
  if (at == std::string::npos) throw std::logic_error("test text lacks " + a);
  return s.replace(at, a.size(), b);
}

TEST(ContinuumModelFile, UnphysicalInputGivesFileLineKeyErrors) {
  const std::string base = kColumn;
  expect_error(replace(base, "diffusion = 0.04", "diffusion = -0.04"), "m.toml:13:", "key 'segregation.diffusion': must be zero or positive");
  expect_error(replace(base, "fractions = [0.5, 0.5]", "fractions = [0.7, 0.5]"), "key 'initial.fractions'", "sum to 1.2, not 1");
  expect_error(replace(base, "fractions = [0.5, 0.5]", "fractions = [1.5, -0.5]"), "key 'initial.fractions'", "[0, 1], found 1.5");
  expect_error(replace(base, "velocity = 1.2", "velocity = 1.2\nspeed = 3"), "key 'segregation.pair[0].speed'", "unknown key");
  expect_error(replace(base, "sinking = \"small\"", "sinking = \"tiny\""), "key 'segregation.pair[0].sinking'",
               "no species named \"tiny\"");
  expect_error(replace(base, "end_time = 0.25", "end_time = 0"), "key 'run.end_time'", "must be positive");
  // A silo whose outlet spans fewer than two cells.
  const std::string silo = R"([model]
species = ["fine", "coarse"]
[run]
end_time = 1.0
[grid]
geometry = "axisymmetric"
cells = [8, 20]
size = [0.08, 0.2]
[flow]
type = "nedderman_tuzun"
B = 0.02
rate = 1e-3
outlet_radius = 0.015
radius = 0.08
[initial]
fractions = [0.2, 0.8]
)";
  expect_error(silo, "key 'flow.outlet_radius'", "too coarse for the outlet");
  expect_error(replace(silo, "geometry = \"axisymmetric\"", "geometry = \"cartesian\""), "key 'flow.type'",
               "needs an axisymmetric [grid]");
  // An initial field on another grid than the model's.
  const fs::path dir = scratch("field");
  write(dir / "f.csv",
        "time_start_s,time_end_s,samples,ir,iz,r_m,z_m,solid_fraction,density_kg_m3,fraction_fine,fraction_coarse,"
        "velocity_r_m_s,velocity_theta_m_s,velocity_z_m_s,shear_rate_1_s\n"
        "0,0,1,0,0,0.005,0.005,0.6,1500,0.2,0.8,0,0,0,nan\n");
  expect_error(replace(replace(silo, "outlet_radius = 0.015", "outlet_radius = 0.03"), "fractions = [0.2, 0.8]",
                       "field = \"" + (dir / "f.csv").string() + "\""),
               "key 'initial.field'", "is not the model's");
}

TEST(ContinuumFitFile, ParametersTheModelLacksAreErrors) {
  const fs::path dir = scratch("fit_errors");
  write(dir / "column.toml", kColumn);
  write(dir / "profile.csv", "z_m,small\n0.5,0.5\n0.6,0.4\n0.7,0.3\n");
  auto expect = [&](const std::string& text, const std::string& key, const std::string& what) {
    write(dir / "fit.toml", text);
    try {
      (void)load_fit((dir / "fit.toml").string());
      ADD_FAILURE() << "no error for: " << what;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("fit.toml:"), std::string::npos) << msg;
      EXPECT_NE(msg.find(key), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  const std::string good = fit_text(0.5, 0.1);
  expect(replace(good, "name = \"diffusion\"", "name = \"viscosity\""), "key 'fit.parameter[1].name'", "is not valid");
  expect(replace(good, "pair = [\"large\", \"small\"]", "pair = [\"small\", \"large\"]"), "",
         "no [[segregation.pair]] with rising = \"small\"");
  expect(replace(good, "start = 0.500000", "start = 20.0"), "key 'fit.parameter[0].start'", "outside [lower, upper]");
  expect(replace(good, "observable = \"profile\"", "observable = \"heights\""), "key 'fit.data.observable'", "is not valid");
  expect(replace(good, "species = [\"small\"]", "species = [\"medium\"]"), "key 'fit.data.file'", "no column 'medium'");
}

// Nedderman & Tuzun (1979): in a silo much wider than the spread of the flow,
// the downward velocity above a small outlet approaches the point source's
// v = Q / (4 pi B z) exp(-r^2 / (4 B z)) once z >> a^2 / B (a the outlet's
// radius). Checked at z = 0.1 to 0.3 m, where a^2 / (4 B z) <= 1.6e-3 and the
// spread sqrt(4 B z) <= 0.11 m stays well inside the 0.4 m wall.
TEST(NeddermanTuzun, FarAboveASmallOutletTheVelocityIsThePointSources) {
  Grid g;
  g.geometry = Geometry::Axisymmetric;
  g.nx = 200;
  g.nz = 80;
  g.dx = 0.002;
  g.dz = 0.005;
  SiloShape s;
  s.r_outlet = 0.004;
  s.radius = 0.4;
  s.top = 0.4;
  g.inside.assign(g.cells(), 1);
  const double B = 0.01, Q = 1e-3;
  const Flow f = nedderman_tuzun_flow(g, s, B, Q, 16);
  const auto div = divergence(g, f);
  for (int c = 0; c < g.cells(); ++c) EXPECT_LT(std::fabs(div[c]), 1e-15);
  for (double z : {0.1, 0.2, 0.3}) {
    const int k = static_cast<int>(std::lround(z / g.dz));
    double worst = 0;
    for (int i = 0; i < 60; ++i) {  // r < 0.12 m
      const double v = -f.fz[i + g.nx * k] / g.area_z(i);
      const double r = g.xc(i);
      const double exact = Q / (4 * std::numbers::pi * B * z) * std::exp(-r * r / (4 * B * z));
      worst = std::max(worst, std::fabs(v - exact) / (Q / (4 * std::numbers::pi * B * z)));
    }
    // Implicit Euler in z over steps of dz / 16 (first order in z), the
    // radial cells and the outlet's finite size: measured 0.19, 0.09 and
    // 0.06 % of the axis value at z = 0.1, 0.2 and 0.3 m. A B off by 1 %
    // moves the axis value by 1 %.
    EXPECT_LT(worst, 0.005) << "z = " << z;
  }
}

// The silo model conserves each species to round-off (what is in the silo
// plus what left), keeps every fraction in [0, 1], and holds the discharge
// at the rate asked for while the outlet is covered.
TEST(SiloModel, ConservesBoundsAndHoldsTheDischargeRate) {
  const std::string text = R"([model]
species = ["fine", "coarse"]
densities = [2500.0, 2500.0]
[run]
end_time = 2.0
scheme = "muscl"
discharge_interval = 0.1
[grid]
geometry = "axisymmetric"
cells = [16, 40]
size = [0.08, 0.2]
[flow]
type = "nedderman_tuzun"
B = 0.01
rate = 5e-4
outlet_radius = 0.02
radius = 0.08
hopper_half_angle_deg = 30.0
discharge_times = [0.0, 2.0]
discharge_rates = [1.0, 1.0]
[segregation]
diffusion = 1e-6
[[segregation.pair]]
rising = "coarse"
sinking = "fine"
velocity = 0.01
shear_coefficient = 1e-3
[initial]
solid_fraction = 0.6
[[initial.layer]]
top = 0.08
fractions = [0.4, 0.6]
[[initial.layer]]
top = 0.2
fractions = [0.1, 0.9]
)";
  const ModelConfig m = parse_model(text, "silo.toml");
  const ModelRun r = run_model(m);
  for (int s = 0; s < 2; ++s)
    EXPECT_NEAR(r.final_volume[s] + r.outflow[s], r.initial_volume[s], 1e-13 * r.initial_volume[s]);
  EXPECT_GE(r.min_fraction, 0.0);
  EXPECT_LE(r.max_fraction, 1.0 + 1e-12);
  // 1 kg/s of 2500 kg/m^3: 4e-4 m^3/s of solid, for as long as the outlet
  // is covered (the charge is 3.8 kg, so the first second).
  const DischargeRow& one = r.discharge[10];
  ASSERT_NEAR(one.time, 1.0, 1e-12);
  EXPECT_NEAR(one.volume[0] + one.volume[1], 4e-4, 1e-9);
}

}  // namespace
}  // namespace demix::continuum
