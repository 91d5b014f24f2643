// Scenario files: parse_scenario on in-memory TOML. A valid file gives the
// values it says and the documented defaults (mistakes: scenario_errors_test.cpp).
#include "scenario_text.hpp"

namespace demix {
namespace {

TEST(ScenarioParse, MinimalScenarioHasItsValuesAndTheDefaults) {
  const Scenario s = parse_scenario(Doc{}.str(), kFile);
  EXPECT_EQ(s.file, kFile);
  EXPECT_EQ(s.name, "");
  EXPECT_DOUBLE_EQ(s.time_step, 1e-5);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_DOUBLE_EQ(s.gravity.x, 0);
  EXPECT_DOUBLE_EQ(s.gravity.y, 0);
  EXPECT_DOUBLE_EQ(s.gravity.z, -9.81);
  EXPECT_FALSE(s.domain.has_value());
  EXPECT_DOUBLE_EQ(s.skin, 0);
  ASSERT_EQ(s.materials.count(), 1);
  const Species& g = s.materials.species(0);
  EXPECT_EQ(g.name, "glass");
  EXPECT_DOUBLE_EQ(g.density, 2500);
  EXPECT_DOUBLE_EQ(g.youngs_modulus, 1e7);
  EXPECT_DOUBLE_EQ(g.poisson_ratio, 0.25);
  // Contact defaults (docs/scenario.md): Hertz-Mindlin, e = 0.5, mu = 0.5, no rolling.
  const PairInput& c = s.materials.input(0, 0);
  EXPECT_EQ(c.law, NormalLaw::HertzMindlin);
  EXPECT_DOUBLE_EQ(c.restitution, 0.5);
  EXPECT_DOUBLE_EQ(c.friction, 0.5);
  EXPECT_EQ(c.rolling, RollingLaw::None);
  EXPECT_DOUBLE_EQ(c.rolling_friction, 0);
  EXPECT_DOUBLE_EQ(c.rolling_damping, 0.3);
  EXPECT_DOUBLE_EQ(c.stiffness, 0);
  EXPECT_DOUBLE_EQ(c.collision_time, 0);
  EXPECT_DOUBLE_EQ(c.tangential_stiffness_ratio, 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(s.materials.pair(0, 0).friction, 0.5);  // finalized
  EXPECT_TRUE(s.walls.empty());
  EXPECT_FALSE(s.initial.has_value());
  EXPECT_DOUBLE_EQ(s.output.frame_interval, 0);
  EXPECT_DOUBLE_EQ(s.output.timeseries_interval, 0);
  EXPECT_TRUE(s.output.vtk);
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_EQ(s.stages[0].name, "settle");
  EXPECT_EQ(s.stages[0].end.kind, StageEnd::Kind::Steps);
  EXPECT_EQ(s.stages[0].end.steps, 10);
  EXPECT_TRUE(s.stages[0].actions.empty());
  EXPECT_TRUE(s.stages[0].pours.empty());
  EXPECT_FALSE(s.stages[0].frame_interval.has_value());
  EXPECT_TRUE(s.warnings.empty());
}

TEST(ScenarioParse, GivenValuesOverrideTheDefaults) {
  Doc d;
  d.simulation =
      "name = \"given\"\n"
      "time_step = 2e-6\n"
      "seed = 42\n"
      "gravity = [0.0, -1.0, -2.0]\n"
      "skin = 0.001\n"
      "domain = { min = [-1, -1, -1], max = [1, 2, 3] }\n";
  d.contact =
      "[contact]\n"
      "law = \"linear\"\n"
      "collision_time = 1e-4\n"
      "restitution = 1.0\n"  // the upper end of (0, 1] is valid
      "friction = 0.0\n"     // and so is zero friction
      "[output]\n"
      "frame_interval = 0.5\n"
      "timeseries_interval = 0.01\n"
      "vtk = false\n";
  d.walls = kFloor;
  d.stages =
      "[[stage]]\n"
      "name = \"a\"\n"
      "end = { time = 0.25 }\n"
      "frame_interval = 0.05\n"
      "[[stage]]\n"
      "name = \"b\"\n"
      "end = { kinetic_energy_below = 1e-6, min_time = 0.1, max_time = 2.0 }\n"
      "[[stage.action]]\n"
      "remove_wall = \"floor\"\n";
  const Scenario s = parse_scenario(d.str(), kFile);
  EXPECT_EQ(s.name, "given");
  EXPECT_DOUBLE_EQ(s.time_step, 2e-6);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_DOUBLE_EQ(s.gravity.y, -1.0);
  EXPECT_DOUBLE_EQ(s.gravity.z, -2.0);
  EXPECT_DOUBLE_EQ(s.skin, 0.001);
  ASSERT_TRUE(s.domain.has_value());
  EXPECT_DOUBLE_EQ(s.domain->hi.z, 3.0);
  EXPECT_DOUBLE_EQ(s.domain->lo.x, -1.0);
  const PairInput& c = s.materials.input(0, 0);
  EXPECT_EQ(c.law, NormalLaw::Linear);
  EXPECT_DOUBLE_EQ(c.collision_time, 1e-4);
  EXPECT_DOUBLE_EQ(c.restitution, 1.0);
  EXPECT_DOUBLE_EQ(c.friction, 0.0);
  EXPECT_DOUBLE_EQ(s.output.frame_interval, 0.5);
  EXPECT_DOUBLE_EQ(s.output.timeseries_interval, 0.01);
  EXPECT_FALSE(s.output.vtk);
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_EQ(s.walls[0].name, "floor");
  EXPECT_EQ(s.walls[0].species, 0);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].end.kind, StageEnd::Kind::Time);
  EXPECT_DOUBLE_EQ(s.stages[0].end.time, 0.25);
  ASSERT_TRUE(s.stages[0].frame_interval.has_value());
  EXPECT_DOUBLE_EQ(*s.stages[0].frame_interval, 0.05);
  EXPECT_EQ(s.stages[1].end.kind, StageEnd::Kind::KineticEnergyBelow);
  EXPECT_DOUBLE_EQ(s.stages[1].end.energy, 1e-6);
  EXPECT_DOUBLE_EQ(s.stages[1].end.min_time, 0.1);
  EXPECT_DOUBLE_EQ(s.stages[1].end.max_time, 2.0);
  ASSERT_EQ(s.stages[1].actions.size(), 1u);
  EXPECT_EQ(s.stages[1].actions[0].kind, StageAction::Kind::RemoveWall);
  EXPECT_EQ(s.stages[1].actions[0].wall, "floor");
}

TEST(ScenarioParse, InsertionWithComponentsAndSizeTables) {
  Doc d;
  d.stages =
      "[[stage]]\n"
      "name = \"fill\"\n"
      "end = { steps = 10 }\n"
      "[[stage.insert]]\n"
      "region = { cylinder = { base = [0, 0, 0], radius = 0.05, height = 0.1 } }\n"
      "fractions = \"number\"\n"
      "mass = 0.5\n"
      "velocity = [0.0, 0.0, -1.0]\n"
      "[[stage.insert.component]]\n"
      "species = \"glass\"\n"
      "fraction = 0.25\n"
      "size = { sieve = [[0.001, 0.002, 0.5], [0.002, 0.002, 0.5]] }\n"  // lower == upper is allowed
      "[[stage.insert.component]]\n"
      "species = \"glass\"\n"
      "fraction = 0.75\n"
      "diameter = 0.004\n";
  const Scenario s = parse_scenario(d.str(), kFile);
  ASSERT_EQ(s.stages.size(), 1u);
  ASSERT_EQ(s.stages[0].actions.size(), 1u);
  const StageAction& a = s.stages[0].actions[0];
  ASSERT_EQ(a.kind, StageAction::Kind::Insert);
  EXPECT_EQ(a.insert.name, "fill.insert[0]");
  EXPECT_EQ(a.insert.region.kind, Region::Kind::Cylinder);
  EXPECT_DOUBLE_EQ(a.insert.region.radius, 0.05);
  EXPECT_EQ(a.insert.basis, FractionBasis::Number);
  EXPECT_EQ(a.insert.target, InsertSpec::Target::Mass);
  EXPECT_DOUBLE_EQ(a.insert.amount, 0.5);
  EXPECT_DOUBLE_EQ(a.insert.velocity.z, -1.0);
  EXPECT_EQ(a.insert.attempts_per_particle, 5000);
  ASSERT_EQ(a.insert.components.size(), 2u);
  EXPECT_EQ(a.insert.components[0].size.kind, SizeDistribution::Kind::Sieve);
  ASSERT_EQ(a.insert.components[0].size.lower.size(), 2u);
  EXPECT_DOUBLE_EQ(a.insert.components[0].size.upper[0], 0.002);
  EXPECT_DOUBLE_EQ(a.insert.components[0].fraction, 0.25);
  EXPECT_EQ(a.insert.components[1].size.kind, SizeDistribution::Kind::Discrete);
  EXPECT_DOUBLE_EQ(a.insert.components[1].size.largest(), 0.004);
  EXPECT_DOUBLE_EQ(smallest_radius(s), 0.0005);
}

// Study 003's 15 parameters: mu_s, mu_r, e for five pairs of three species.
TEST(ScenarioParse, FifteenParameterTableGivesEachPairItsValuesSymmetrically) {
  const std::string text = R"(
[simulation]
time_step = 1e-6

[[species]]
name = "pellet"
density = 3500.0
youngs_modulus = 1e8
poisson_ratio = 0.25

[[species]]
name = "sinter"
density = 3000.0
youngs_modulus = 2e8
poisson_ratio = 0.3

[[species]]
name = "geometry"
youngs_modulus = 2e11
poisson_ratio = 0.29

[contact]
rolling = "constant_torque"
restitution = 0.5
friction = 0.5
rolling_friction = 0.05

[[contact.pair]]
species = ["pellet", "pellet"]
friction = 0.31
rolling_friction = 0.11
restitution = 0.61

[[contact.pair]]
species = ["sinter", "sinter"]
friction = 0.32
rolling_friction = 0.12
restitution = 0.62

[[contact.pair]]
species = ["sinter", "pellet"]
friction = 0.33
rolling_friction = 0.13
restitution = 0.63

[[contact.pair]]
species = ["pellet", "geometry"]
friction = 0.34
rolling_friction = 0.14
restitution = 0.64

[[contact.pair]]
species = ["geometry", "sinter"]
friction = 0.35
rolling_friction = 0.15
restitution = 0.65

[[stage]]
name = "settle"
end = { steps = 1 }
)";
  const Scenario s = parse_scenario(text, kFile);
  const MaterialTable& m = s.materials;
  ASSERT_EQ(m.count(), 3);
  const int pellet = m.find("pellet"), sinter = m.find("sinter"), geometry = m.find("geometry");
  ASSERT_GE(pellet, 0);
  ASSERT_GE(sinter, 0);
  ASSERT_GE(geometry, 0);
  EXPECT_DOUBLE_EQ(m.species(geometry).density, 0);  // a wall-only species
  struct Row {
    int a, b;
    double mu_s, mu_r, e;
  };
  const Row rows[] = {{pellet, pellet, 0.31, 0.11, 0.61},
                      {sinter, sinter, 0.32, 0.12, 0.62},
                      {pellet, sinter, 0.33, 0.13, 0.63},
                      {pellet, geometry, 0.34, 0.14, 0.64},
                      {sinter, geometry, 0.35, 0.15, 0.65}};
  for (const Row& r : rows) {
    for (const auto& [a, b] : {std::pair{r.a, r.b}, std::pair{r.b, r.a}}) {
      SCOPED_TRACE(m.species(a).name + " - " + m.species(b).name);
      const PairInput& in = m.input(a, b);
      EXPECT_DOUBLE_EQ(in.friction, r.mu_s);
      EXPECT_DOUBLE_EQ(in.rolling_friction, r.mu_r);
      EXPECT_DOUBLE_EQ(in.restitution, r.e);
      // Keys a pair does not give are inherited from [contact].
      EXPECT_EQ(in.rolling, RollingLaw::ConstantTorque);
      EXPECT_EQ(in.law, NormalLaw::HertzMindlin);
      // The finalized constants follow the inputs.
      EXPECT_DOUBLE_EQ(m.pair(a, b).friction, r.mu_s);
      EXPECT_DOUBLE_EQ(m.pair(a, b).rolling_friction, r.mu_r);
      EXPECT_DOUBLE_EQ(m.pair(a, b).log_e, std::log(r.e));
    }
  }
  // The sixth pair (geometry - geometry) is not given: it has the defaults.
  const PairInput& gg = m.input(geometry, geometry);
  EXPECT_DOUBLE_EQ(gg.friction, 0.5);
  EXPECT_DOUBLE_EQ(gg.rolling_friction, 0.05);
  EXPECT_DOUBLE_EQ(gg.restitution, 0.5);
}

TEST(ScenarioParse, GammaConvertsToAmplitude) {
  const double gamma = 3.0, f = 15.0, g = 9.81;
  const double expected = gamma * g / (4 * kPi * kPi * f * f);  // A = Gamma g / (4 pi^2 f^2)
  Doc d;
  d.walls = kFloor + "motion = { type = \"vibration\", direction = [0, 0, 2], gamma = 3.0, frequency = 15.0 }\n";
  d.stages +=
      "[[stage.action]]\n"
      "motion = { wall = \"floor\", type = \"vibration\", gamma = 2.0, frequency = 10.0, g = 10.0 }\n";
  const Scenario s = parse_scenario(d.str(), kFile);
  ASSERT_EQ(s.walls.size(), 1u);
  const Motion& m = s.walls[0].motion;
  EXPECT_EQ(m.type, MotionType::Vibration);
  EXPECT_NEAR(m.amplitude, expected, 1e-15);
  EXPECT_NEAR(m.amplitude, 3.3132e-3, 1e-7);  // 3 * 9.81 / (4 pi^2 225)
  EXPECT_DOUBLE_EQ(m.frequency, 15.0);
  EXPECT_DOUBLE_EQ(m.axis.z, 1.0);  // direction is normalized
  // The same in a stage action, with its own g.
  ASSERT_EQ(s.stages[0].actions.size(), 1u);
  const StageAction& a = s.stages[0].actions[0];
  EXPECT_EQ(a.kind, StageAction::Kind::SetMotion);
  EXPECT_EQ(a.wall, "floor");
  EXPECT_NEAR(a.motion.amplitude, 2.0 * 10.0 / (4 * kPi * kPi * 100.0), 1e-15);
  // An amplitude is taken as given.
  Doc e;
  e.walls = kFloor + "motion = { type = \"vibration\", amplitude = 0.002, frequency = 20.0 }\n";
  EXPECT_DOUBLE_EQ(parse_scenario(e.str(), kFile).walls[0].motion.amplitude, 0.002);
}

TEST(ScenarioParse, RpmConvertsToRadiansPerSecond) {
  Doc d;
  d.walls = kFloor + "motion = { type = \"rotation\", axis = [0, 1, 0], point = [1.0, 2.0, 3.0], rpm = 30.0 }\n";
  d.stages +=
      "[[stage.action]]\n"
      "motion = { wall = \"floor\", type = \"rotation\", rpm = 120.0 }\n"
      "[[stage.action]]\n"
      "motion = { wall = \"floor\", type = \"rotation\", omega = 2.5 }\n";
  const Scenario s = parse_scenario(d.str(), kFile);
  const Motion& m = s.walls[0].motion;
  EXPECT_EQ(m.type, MotionType::Rotation);
  EXPECT_NEAR(m.omega, kPi, 1e-14);  // 30 rpm = pi rad/s
  EXPECT_DOUBLE_EQ(m.axis.y, 1.0);
  EXPECT_DOUBLE_EQ(m.pivot.z, 3.0);
  ASSERT_EQ(s.stages[0].actions.size(), 2u);
  EXPECT_NEAR(s.stages[0].actions[0].motion.omega, 4 * kPi, 1e-14);  // 120 rpm = 4 pi rad/s
  EXPECT_DOUBLE_EQ(s.stages[0].actions[1].motion.omega, 2.5);        // omega is rad/s as given
}

// ---------------------------------------------------------------------------
// Errors: each names file, line:column and key.

}  // namespace
}  // namespace demix

namespace {

// A table motion reads its CSV relative to the scenario file; a broken table
// is an error naming the table file, the line and the column.
TEST(ScenarioMotionTable, ReadsTheTableAndRejectsABrokenOne) {
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "/motion_good.csv", bad = dir + "/motion_bad.csv";
  {
    std::ofstream(good) << "time,x,y,z,angle_deg\n0,0,0,0,0\n1,0.1,0,0,90\n";
    std::ofstream(bad) << "time,x,y,z\n0,0,0,0\n0.5,0,0,0.1\n0.4,0,0,0.2\n";
  }
  auto text = [&](const std::string& file) {
    return "[simulation]\ntime_step = 1e-5\n[[species]]\nname = \"s\"\ndensity = 1000.0\nyoungs_modulus = 1e7\n"
           "poisson_ratio = 0.3\n[[wall]]\nname = \"w\"\nspecies = \"s\"\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\n"
           "normal = [0.0, 0.0, 1.0]\nmotion = { type = \"table\", file = \"" + file + "\" }\n"
           "[[stage]]\nname = \"a\"\nend = { steps = 1 }\n";
  };
  const demix::Scenario sc = demix::parse_scenario(text(good), dir + "/scenario.toml");
  ASSERT_EQ(sc.motion_tables.size(), 1u);
  EXPECT_EQ(sc.motion_tables[0].time.size(), 2u);
  EXPECT_NEAR(sc.motion_tables[0].angle[1], 3.14159265358979323846 / 2, 1e-15);
  EXPECT_EQ(sc.walls[0].motion.type, demix::MotionType::Table);
  try {
    demix::parse_scenario(text(bad), dir + "/scenario.toml");
    FAIL() << "expected an InputError";
  } catch (const demix::InputError& e) {
    EXPECT_EQ(e.place().file, bad);
    EXPECT_EQ(e.place().line, 4);
    EXPECT_EQ(e.place().key, "time");
    EXPECT_NE(std::string(e.what()).find("increase strictly"), std::string::npos) << e.what();
  }
}

}  // namespace
