// Probes: the contact census against Hertz, probe files by construction,
// and the same numbers online (during a run) and offline (demix analyze on
// the run's frames).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/frame_reader.hpp"
#include "measure/probe.hpp"
#include "measure/snapshot_of.hpp"
#include "run/analyze.hpp"
#include "run/run.hpp"
#include "scenario/scenario.hpp"
#include "probe_files.hpp"
#include "test_support.hpp"

namespace demix {
namespace {

namespace fs = std::filesystem;

using testing::read_text;
fs::path fresh_dir(const std::string& name) { return testing::fresh_dir("demix_probes_test_", name); }

// Two spheres pressed together at rest on a floor: the census finds the
// pair and both wall contacts with the Hertz force 4/3 E* sqrt(R*) delta^1.5
// (no damping at rest), and changes nothing in the run.
TEST(ContactCensus, FindsEveryContactWithItsHertzForce) {
  const Species glass{"glass", 2500, 1e7, 0.25};
  PairInput pair;
  pair.restitution = 0.5;
  Simulation sim = testing::make_sim(glass, glass, pair, 1e-6);
  Wall floor;
  floor.name = "floor";
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  const double r = 0.002, d_pair = 4e-5, d_wall = 1e-5;
  sim.add_particle(0, r, {0, 0, r - d_wall});
  sim.add_particle(0, r, {2 * r - d_pair, 0, r - d_wall});
  sim.compute_forces();
  std::vector<ContactRecord> c;
  sim.contact_census(c);
  ASSERT_EQ(c.size(), 3u);
  const double e_star = glass.youngs_modulus / (2 * (1 - 0.25 * 0.25));  // same material for the wall
  int pairs = 0, walls = 0;
  for (const ContactRecord& k : c) {
    if (k.with_wall()) {
      ++walls;
      EXPECT_EQ(k.wall(), 0);
      EXPECT_NEAR(k.normal_force, 4.0 / 3 * e_star * std::sqrt(r) * std::pow(d_wall, 1.5), 1e-9);
      EXPECT_NEAR(k.normal.z, 1.0, 1e-12);
      EXPECT_NEAR(k.point.z, 0.0, 1e-12);
    } else {
      ++pairs;
      EXPECT_NEAR(k.normal_force, 4.0 / 3 * e_star * std::sqrt(r / 2) * std::pow(d_pair, 1.5), 1e-9);
      EXPECT_NEAR(std::fabs(k.normal.x), 1.0, 1e-12);
      EXPECT_NEAR(k.point.x, r - d_pair / 2, 1e-12);
    }
  }
  EXPECT_EQ(pairs, 1);
  EXPECT_EQ(walls, 2);
}

// Measuring changes nothing: a run that takes a census after every step
// (sliding contacts with tangential history, pair and wall) ends bit for bit
// where a run without one does.
TEST(ContactCensus, LeavesTheRunUnchanged) {
  const Species glass{"glass", 2500, 1e7, 0.25};
  PairInput pair;
  pair.friction = 0.5;
  auto run = [&](bool census) {
    Simulation sim = testing::make_sim(glass, glass, pair, 1e-6, {0, 0, -9.81});
    Wall floor;
    floor.species = 1;
    floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(floor);
    sim.add_particle(0, 0.002, {0, 0, 0.00199}, {0.2, 0, 0});
    sim.add_particle(0, 0.002, {0.00398, 0, 0.00199}, {-0.1, 0.05, 0});
    sim.compute_forces();
    std::vector<ContactRecord> c;
    for (int k = 0; k < 2000; ++k) {
      sim.step();
      if (census) sim.contact_census(c);
    }
    return std::pair{sim.particles().x, sim.particles().omega};
  };
  const auto [xa, wa] = run(false);
  const auto [xb, wb] = run(true);
  for (std::size_t i = 0; i < xa.size(); ++i) {
    EXPECT_EQ(xa[i].x, xb[i].x);
    EXPECT_EQ(xa[i].z, xb[i].z);
    EXPECT_EQ(wa[i].y, wb[i].y);
  }
  EXPECT_NE(wa[0].y, 0.0);  // the spheres did roll: there was tangential history to keep
}

ProbeSpec spec(Measure m, const std::string& name) {
  ProbeSpec s;
  s.name = name;
  s.measure = m;
  s.every = 0.1;
  return s;
}

Snapshot two_species(double t) {
  Snapshot s;
  s.time = t;
  s.species_names = {"pellet", "sinter"};
  return s;
}

void add(Snapshot& s, std::int64_t id, int species, Vec3 x, double mass) {
  s.id.push_back(id);
  s.species.push_back(species);
  s.radius.push_back(0.001);
  s.mass.push_back(mass);
  s.x.push_back(x);
  s.v.push_back({});
}

// Study 003: SI = |x - x0| / |1 - x0| while the region holds more than 20 % of
// its full mass. The region drains: full (x = x0), then pellet-rich, then
// almost empty (left out of the window).
TEST(SamplingIndexProbe, WindowNormalisedTimeAndMean) {
  const fs::path dir = fresh_dir("si");
  ProbeSpec p = spec(Measure::SamplingIndex, "kpi");
  p.species = {0};
  Region box;
  box.lo = {-1, -1, -1};
  box.hi = {1, 1, 0};
  p.region = box;
  auto probe = make_probe(p, dir.string());
  // x0 from the first sample: 4 kg pellets of 10 kg, all inside.
  Snapshot a = two_species(0.0);
  for (int k = 0; k < 10; ++k) add(a, k, k < 4 ? 0 : 1, {0, 0, -0.5}, 1.0);
  probe->sample(a);
  // 0.2 s: 5 kg inside, 4 of them pellets: x = 0.8, SI = 0.4/0.6.
  Snapshot b = two_species(0.2);
  for (int k = 0; k < 10; ++k) add(b, k, k < 4 ? 0 : 1, {0, 0, k < 4 || k == 9 ? -0.5 : 0.5}, 1.0);
  probe->sample(b);
  // 0.4 s: 1 kg inside (10 % of full): outside the window.
  Snapshot c = two_species(0.4);
  for (int k = 0; k < 10; ++k) add(c, k, k < 4 ? 0 : 1, {0, 0, k == 0 ? -0.5 : 0.5}, 1.0);
  probe->sample(c);
  probe->finish();
  const auto j = nlohmann::json::parse(read_text(dir / "kpi.json"));
  EXPECT_DOUBLE_EQ(j["x0"].get<double>(), 0.4);
  EXPECT_EQ(j["samples"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(j["t_max_s"].get<double>(), 0.2);
  EXPECT_NEAR(j["mean_SI"].get<double>(), (0 + 0.4 / 0.6) / 2, 1e-12);
  EXPECT_EQ(read_text(dir / "kpi_normalised.csv"), "normalised_time,SI\n0,0\n1,0.666666667\n");
}

// The discharged stream: particles count once, when they pass the outlet
// plane or vanish from the snapshot.
TEST(DischargeProbe, MassFlowAndFinesFraction) {
  const fs::path dir = fresh_dir("discharge");
  ProbeSpec p = spec(Measure::Discharge, "out");
  p.species = {1};
  p.outlet_point = {0, 0, 0};
  p.outlet_normal = {0, 0, -1};
  auto probe = make_probe(p, dir.string());
  Snapshot a = two_species(0.0);
  for (int k = 0; k < 4; ++k) add(a, k, k % 2, {0, 0, 0.1}, 1.0 + k);
  probe->sample(a);
  Snapshot b = two_species(0.5);  // id 1 (fines, 2 kg) below the outlet; id 2 (3 kg) gone
  add(b, 0, 0, {0, 0, 0.1}, 1.0);
  add(b, 1, 1, {0, 0, -0.1}, 2.0);
  add(b, 3, 1, {0, 0, 0.1}, 4.0);
  probe->sample(b);
  Snapshot c = two_species(1.0);  // id 1 still below: not counted again
  add(c, 0, 0, {0, 0, 0.1}, 1.0);
  add(c, 1, 1, {0, 0, -0.2}, 2.0);
  add(c, 3, 1, {0, 0, -0.1}, 4.0);
  probe->sample(c);
  const std::string csv = read_text(dir / "out.csv");
  std::istringstream in(csv);
  std::string header, r0, r1, r2;
  std::getline(in, header);
  std::getline(in, r0);
  std::getline(in, r1);
  std::getline(in, r2);
  EXPECT_EQ(header,
            "time_s,discharged_mass_kg,mass_flow_kg_s,fines_mass_kg,fines_fraction_cumulative,fines_fraction_interval,"
            "discharged_pellet_kg,discharged_sinter_kg");
  EXPECT_EQ(r0, "0,0,0,0,0,0,0,0");
  EXPECT_EQ(r1, "0.5,5,10,2,0.4,0.4,3,2");
  EXPECT_EQ(r2, "1,9,8,6,0.666666667,1,3,6");
}

// Study 002's normalised radial area: the core boundary comes from the last
// sample (cells where the core species is at least half), and is applied to
// every sample.
TEST(RadialAreaProbe, BoundaryFromTheReferenceAppliedToEverySample) {
  const fs::path dir = fresh_dir("radial_area");
  ProbeSpec p = spec(Measure::RadialArea, "core");
  p.species = {0};
  p.plane_u = {1, 0, 0};
  p.plane_v = {0, 0, 1};
  p.cell = 0.01;
  auto probe = make_probe(p, dir.string());
  // Early: the 4 core particles spread over cells far apart, 4 others at the centre.
  Snapshot a = two_species(0.0);
  add(a, 0, 0, {0.005, 0, 0.005}, 1);
  add(a, 1, 0, {0.035, 0, 0.005}, 1);
  add(a, 2, 0, {0.035, 0, 0.035}, 1);
  add(a, 3, 0, {0.005, 0, 0.035}, 1);
  for (int k = 0; k < 4; ++k) add(a, 4 + k, 1, {0.011 + 0.002 * k, 0, 0.015}, 1);
  probe->sample(a);
  // Final: the core particles in the centre cell, the others outside.
  Snapshot b = two_species(1.0);
  for (int k = 0; k < 4; ++k) add(b, k, 0, {0.011 + 0.002 * k, 0, 0.015}, 1);
  add(b, 4, 1, {0.005, 0, 0.005}, 1);
  add(b, 5, 1, {0.035, 0, 0.005}, 1);
  add(b, 6, 1, {0.035, 0, 0.035}, 1);
  add(b, 7, 1, {0.005, 0, 0.035}, 1);
  probe->sample(b);
  probe->finish();
  EXPECT_EQ(read_text(dir / "core_mask.csv"), "u_m,v_m\n0.015,0.015\n");
  // Early: no core particle inside the boundary; final: 4 of 8.
  EXPECT_EQ(read_text(dir / "core.csv"), "time_s,normalised_radial_area\n0,0\n1,0.5\n");
}

// Study 002's flowing layer: only particles faster than the threshold
// (relative to the drum's rotation) count; the first species is faster in
// two samples of three.
TEST(FlowingLayerProbe, ShareFasterMeanDifferenceAndSpread) {
  const fs::path dir = fresh_dir("flowing_layer");
  ProbeSpec p = spec(Measure::FlowingLayer, "layer");
  p.species = {0, 1};
  p.speed_threshold = 0.05;
  auto probe = make_probe(p, dir.string());
  const double first[3] = {0.3, 0.2, 0.1}, second[3] = {0.1, 0.1, 0.2};
  for (int k = 0; k < 3; ++k) {
    Snapshot s = two_species(k);
    add(s, 0, 0, {0, 0, 0}, 1);
    s.v.back() = {first[k], 0, 0};
    add(s, 1, 1, {0, 0, 0}, 1);
    s.v.back() = {0, second[k], 0};
    add(s, 2, 1, {0, 0, 0}, 1);
    s.v.back() = {0.01, 0, 0};  // below the threshold: not in the layer
    probe->sample(s);
  }
  probe->finish();
  const auto j = nlohmann::json::parse(read_text(dir / "layer.json"));
  EXPECT_EQ(j["samples_with_both"].get<int>(), 3);
  EXPECT_NEAR(j["share_first_faster"].get<double>(), 2.0 / 3.0, 1e-12);
  // Differences 0.2, 0.1, -0.1: mean 0.0667, sample standard deviation 0.1528.
  EXPECT_NEAR(j["mean_difference_m_s"].get<double>(), 0.2 / 3, 1e-12);
  EXPECT_NEAR(j["spread_m_s"].get<double>(), std::sqrt((std::pow(0.2 - 0.2 / 3, 2) + std::pow(0.1 - 0.2 / 3, 2) +
                                                        std::pow(-0.1 - 0.2 / 3, 2)) / 2),
              1e-12);
}

const char* kRunScenario = R"(
[simulation]
time_step = 2e-5
seed = 3
domain = { min = [-0.05, -0.05, -0.05], max = [0.05, 0.05, 0.2] }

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
name = "floor"
species = "big"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[[wall]]
name = "tube"
species = "big"
type = "cylinder"
base = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
radius = 0.01
length = 0.2

[output]
frame_interval = 0.025
contacts = true

[[stage]]
name = "pour"
end = { time = 0.2 }
[[stage.insert]]
region = { cylinder = { base = [0.0, 0.0, 0.003], radius = 0.0075, height = 0.06 } }
count = 80
[[stage.insert.component]]
species = "big"
diameter = 0.005
fraction = 0.5
[[stage.insert.component]]
species = "fine"
diameter = 0.003
fraction = 0.5
)";

const char* kProbes = R"(
[[probe]]
name = "dsv"
measure = "vertical_radial"
species = ["big", "fine"]
every = 0.025
[[probe]]
name = "net"
measure = "contacts"
every = 0.025
with_walls = true
[[probe]]
name = "chains"
measure = "force_chains"
every = 0.025
[[probe]]
name = "lacey"
measure = "mixing"
species = ["fine"]
grid = "radial"
bin_sizes = [0.0025, 0.005]
every = 0.025
[[probe]]
name = "grid"
measure = "local_grid"
species = ["fine"]
origin = [-0.01, 0.0, 0.0]
width = 0.02
height = 0.03
cell = 0.005
thickness = 0.01
every = 0.025
[[probe]]
name = "si"
measure = "sampling_index"
species = ["fine"]
region = { cylinder = { base = [0.0, 0.0, 0.0], radius = 0.01, height = 0.01 } }
every = 0.025
[[probe]]
name = "rings"
measure = "annuli"
species = ["big", "fine"]
thickness = 0.0025
r_max = 0.01
every = 0.025
[[probe]]
name = "core"
measure = "radial_area"
species = ["fine"]
axis = [0.0, 1.0, 0.0]
every = 0.025
[[probe]]
name = "layer"
measure = "flowing_layer"
species = ["big", "fine"]
speed_threshold = 0.01
every = 0.025
[[probe]]
name = "pdf"
measure = "distribution"
species = ["big", "fine"]
every = 0.025
[[probe]]
name = "paths"
measure = "trajectories"
ids = [0, 5, 9]
every = 0.025
[[probe]]
name = "stream"
measure = "discharge"
species = ["fine"]
outlet = { point = [0.0, 0.0, 0.01] }
every = 0.025
)";

// Every file a probe writes online is written identically by demix analyze
// from the run's frames.
TEST(Probes, OnlineAndOfflineGiveTheSameNumbers) {
  const fs::path dir = fresh_dir("online_offline");
  const Scenario sc = parse_scenario(std::string(kRunScenario) + kProbes, "probes.toml");
  ASSERT_EQ(sc.probes.size(), 12u);
  RunOptions opt;
  opt.out_dir = (dir / "run").string();
  opt.progress = false;
  run_scenario(sc, opt);
  const AnalyzeReport rep = analyze_run(sc, opt.out_dir, (dir / "offline").string());
  EXPECT_EQ(rep.frames, 9u);  // t = 0, 0.025, ..., 0.2
  EXPECT_TRUE(rep.warnings.empty());
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "run" / "probes")) {
    const fs::path off = dir / "offline" / e.path().filename();
    ASSERT_TRUE(fs::exists(off)) << off;
    EXPECT_EQ(read_text(e.path()), read_text(off)) << e.path().filename();
    ++files;
  }
  EXPECT_GT(files, 20);
  // The contacts saw a real bed: particles resting on each other and the floor.
  const std::string net = read_text(dir / "run" / "probes" / "net.csv");
  const auto last = net.substr(net.rfind('\n', net.size() - 2) + 1);
  std::istringstream row(last);
  std::string cell;
  std::vector<double> v;
  while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
  EXPECT_EQ(v[1], 80);   // particles
  EXPECT_GT(v[2], 80);   // pair contacts
  EXPECT_GT(v[3], 10);   // wall contacts
  EXPECT_GT(v[4], 2.0);  // coordination
}

TEST(FrameReader, NamesTheFileAndTheProblem) {
  const fs::path dir = fresh_dir("reader");
  std::ofstream(dir / "bad.vtu") << "<VTKFile header_type=\"UInt64\"><DataArray Name=\"id\" format=\"binary\">AAA";
  try {
    read_frame({0, (dir / "bad.vtu").string(), ""});
    FAIL() << "a truncated frame was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.vtu"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(list_frames(dir.string()), InputError);  // no particles.pvd
}

}  // namespace
}  // namespace demix
