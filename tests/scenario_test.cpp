// Scenario files: parse_scenario on in-memory TOML. A valid file gives the
// values it says and the documented defaults; every mistake a user can make
// is an InputError that names the file, the line and column of the offending
// value (or of the table it belongs to) and the dotted key, and what() starts
// with "file:line:col" so that editors can jump there.
#include <gtest/gtest.h>

#include <fstream>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "scenario/scenario.hpp"

namespace demix {
namespace {

constexpr const char* kFile = "test.toml";
constexpr double kPi = std::numbers::pi;

// 1-based line and column of a place in the text.
struct Loc {
  int line = 0;
  int column = 0;
};

// Where `needle` starts (its `nth` occurrence), plus `shift` characters.
Loc find_loc(const std::string& text, const std::string& needle, std::size_t shift = 0, int nth = 0) {
  std::size_t pos = text.find(needle);
  for (int k = 0; k < nth && pos != std::string::npos; ++k) pos = text.find(needle, pos + 1);
  if (pos == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << needle << "' is not in the scenario text";
    return {};
  }
  pos += shift;
  Loc loc{1, 1};
  for (std::size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++loc.line;
      loc.column = 1;
    } else {
      ++loc.column;
    }
  }
  return loc;
}

// Where the value after "key = " starts (the needle includes "= ").
Loc value_loc(const std::string& text, const std::string& needle, int nth = 0) {
  return find_loc(text, needle, needle.size(), nth);
}

// A small valid scenario assembled from parts, so that each test changes only
// the part it is about.
struct Doc {
  std::string top;  // top-level keys (before any table)
  std::string simulation = "time_step = 1e-5\n";
  std::string species =
      "[[species]]\n"
      "name = \"glass\"\n"
      "density = 2500.0\n"
      "youngs_modulus = 1e7\n"
      "poisson_ratio = 0.25\n";
  std::string contact;
  std::string walls;
  std::string stages =
      "[[stage]]\n"
      "name = \"settle\"\n"
      "end = { steps = 10 }\n";

  std::string str() const {
    return top + "[simulation]\n" + simulation + "\n" + species + "\n" + contact + "\n" + walls + "\n" + stages;
  }
};

const std::string kFloor =
    "[[wall]]\n"
    "name = \"floor\"\n"
    "species = \"glass\"\n"
    "type = \"plane\"\n"
    "point = [0.0, 0.0, 0.0]\n"
    "normal = [0.0, 0.0, 1.0]\n";

const std::string kInsertHead =
    "[[stage]]\n"
    "name = \"fill\"\n"
    "end = { steps = 10 }\n"
    "[[stage.insert]]\n"
    "region = { box = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.1] } }\n"
    "count = 10\n"
    "[[stage.insert.component]]\n"
    "species = \"glass\"\n";

std::optional<InputError> parse_error(const std::string& text) {
  try {
    parse_scenario(text, kFile);
  } catch (const InputError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected an InputError, got another exception: " << e.what();
    return std::nullopt;
  }
  ADD_FAILURE() << "expected an InputError, but the scenario parsed:\n" << text;
  return std::nullopt;
}

// The error names the file, the expected line:column and key, what() holds
// "test.toml:line:col", and the message holds `message_part`.
void check_error(const std::string& text, const std::string& key, Loc loc, const std::string& message_part) {
  const std::optional<InputError> e = parse_error(text);
  if (!e) return;
  const SourcePlace& p = e->place();
  const std::string what = e->what();
  EXPECT_EQ(p.file, kFile) << what;
  EXPECT_EQ(p.key, key) << what;
  EXPECT_EQ(p.line, loc.line) << what;
  EXPECT_EQ(p.column, loc.column) << what;
  EXPECT_GT(p.line, 0) << what;
  EXPECT_GT(p.column, 0) << what;
  const std::string where = std::string(kFile) + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
  EXPECT_NE(what.find(where), std::string::npos) << "what() = " << what << "\nexpected to contain " << where;
  if (!key.empty()) EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
  EXPECT_NE(what.find(message_part), std::string::npos) << "what() = " << what << "\nexpected to contain '"
                                                         << message_part << "'";
}

#define EXPECT_INPUT_ERROR(text, key, loc, message_part) \
  do {                                                    \
    SCOPED_TRACE(text);                                   \
    check_error((text), (key), (loc), (message_part));    \
  } while (0)

// ---------------------------------------------------------------------------
// Valid files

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

TEST(ScenarioErrors, TomlSyntaxError) {
  Doc d;
  d.simulation = "time_step = = 1e-5\n";
  const std::string text = d.str();
  const std::optional<InputError> e = parse_error(text);
  ASSERT_TRUE(e);
  const SourcePlace& p = e->place();
  const std::string what = e->what();
  EXPECT_EQ(p.file, kFile);
  EXPECT_EQ(p.line, 2) << what;
  EXPECT_GE(p.column, 12) << what;  // at or after the first '='
  EXPECT_LE(p.column, 14) << what;
  EXPECT_TRUE(p.key.empty()) << what;  // no key can be named in a file that does not parse
  EXPECT_NE(what.find("test.toml:2:" + std::to_string(p.column)), std::string::npos) << what;
  EXPECT_NE(what.find("TOML syntax error"), std::string::npos) << what;
}

TEST(ScenarioErrors, SyntaxErrorOnALaterLine) {
  Doc d;
  d.stages = "[[stage]]\nname = \"settle\nend = { steps = 10 }\n";  // unterminated string
  const std::string text = d.str();
  const std::optional<InputError> e = parse_error(text);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->place().file, kFile);
  EXPECT_EQ(e->place().line, find_loc(text, "name = \"settle").line) << e->what();
}

TEST(ScenarioErrors, UnknownTopLevelKey) {
  Doc d;
  d.top = "seeed = 3\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "seeed", value_loc(t, "seeed = "), "unknown key");
}

TEST(ScenarioErrors, UnknownTopLevelTable) {
  Doc d;
  d.walls = "[[walls]]\nname = \"floor\"\n";  // [[wall]] was meant
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "walls", find_loc(t, "[[walls]]"), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInSimulation) {
  Doc d;
  d.simulation = "time_step = 1e-5\ngravty = [0.0, 0.0, -9.81]\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "simulation.gravty", value_loc(t, "gravty = "), "unknown key");
  // The message lists the valid keys.
  const auto e = parse_error(t);
  ASSERT_TRUE(e);
  EXPECT_NE(std::string(e->what()).find("gravity"), std::string::npos) << e->what();
}

TEST(ScenarioErrors, UnknownKeyInSpecies) {
  Doc d;
  d.species += "[[species]]\nname = \"steel\"\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\ndensty = 7800.0\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "species[1].densty", value_loc(t, "densty = "), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInContact) {
  Doc d;
  d.contact = "[contact]\nrestitutoin = 0.5\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact.restitutoin", value_loc(t, "restitutoin = "), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInWall) {
  Doc d;
  d.walls = kFloor + "restitutoin = 0.5\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].restitutoin", value_loc(t, "restitutoin = "), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInWallMotion) {
  Doc d;
  d.walls = kFloor + "motion = { type = \"translation\", velocity = [0, 0, 1], sped = 2.0 }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].motion.sped", value_loc(t, "sped = "), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInStage) {
  Doc d;
  d.stages += "frame_intervall = 0.1\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].frame_intervall", value_loc(t, "frame_intervall = "), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInStageEnd) {
  Doc d;
  d.stages = "[[stage]]\nname = \"settle\"\nend = { step = 10 }\n";
  const std::string t = d.str();
  // 'step' instead of 'steps': there is then no end condition at all.
  EXPECT_INPUT_ERROR(t, "stage[0].end", find_loc(t, "{ step = 10 }"), "exactly one of");
}

TEST(ScenarioErrors, UnknownKeyInInsert) {
  Doc d;
  d.stages = kInsertHead + "diameter = 0.002\n";
  d.stages.insert(d.stages.find("count = 10\n"), "cuont = 5\n");
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].insert[0].cuont", value_loc(t, "cuont = "), "unknown key");
}

TEST(ScenarioErrors, UnknownKeyInInsertComponent) {
  Doc d;
  d.stages = kInsertHead + "diameter = 0.002\nrestitutoin = 0.5\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].insert[0].component[0].restitutoin", value_loc(t, "restitutoin = "),
                     "unknown key");
}

TEST(ScenarioErrors, MissingTimeStep) {
  Doc d;
  d.simulation = "name = \"no step\"\n";
  const std::string t = d.str();
  // A missing key is reported at the table that should hold it.
  EXPECT_INPUT_ERROR(t, "simulation.time_step", find_loc(t, "[simulation]"), "required");
}

TEST(ScenarioErrors, MissingSimulationTable) {
  const std::string t = "[[species]]\nname = \"glass\"\ndensity = 1.0\nyoungs_modulus = 1e7\npoisson_ratio = 0.2\n";
  const auto e = parse_error(t);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->place().file, kFile);
  EXPECT_EQ(e->place().key, "simulation");
  EXPECT_EQ(e->place().line, 1) << e->what();
}

TEST(ScenarioErrors, TimeStepZeroOrNegative) {
  for (const std::string v : {"0.0", "0", "-1e-5"}) {
    Doc d;
    d.simulation = "time_step = " + v + "\n";
    const std::string t = d.str();
    EXPECT_INPUT_ERROR(t, "simulation.time_step", value_loc(t, "time_step = "), "must be positive");
  }
}

TEST(ScenarioErrors, NegativeWallRadius) {
  Doc d;
  d.walls =
      "[[wall]]\nname = \"plate\"\nspecies = \"glass\"\ntype = \"disk\"\ncenter = [0, 0, 0]\n"
      "normal = [0, 0, 1]\nradius = -0.1\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].radius", value_loc(t, "radius = "), "must be positive");
}

TEST(ScenarioErrors, NegativeDiameter) {
  Doc d;
  d.stages = kInsertHead + "diameter = -0.002\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].insert[0].component[0].diameter", value_loc(t, "diameter = "),
                     "must be positive");
}

TEST(ScenarioErrors, NegativeDiameterInSizeTable) {
  Doc d;
  d.stages = kInsertHead + "size = { diameters = [0.002, -0.001], fractions = [0.5, 0.5] }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].insert[0].component[0].size.diameters", value_loc(t, "diameters = "),
                     "must be positive");
}

TEST(ScenarioErrors, RestitutionZeroOrAboveOne) {
  for (const std::string v : {"0.0", "1.5", "-0.2"}) {
    Doc d;
    d.contact = "[contact]\nrestitution = " + v + "\n";
    const std::string t = d.str();
    EXPECT_INPUT_ERROR(t, "contact.restitution", value_loc(t, "restitution = "), "outside the valid range (0, 1]");
  }
}

TEST(ScenarioErrors, RestitutionOutOfRangeInAPair) {
  Doc d;
  d.contact = "[contact]\nrestitution = 0.5\n[[contact.pair]]\nspecies = [\"glass\", \"glass\"]\nrestitution = 1.5\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact.pair[0].restitution", value_loc(t, "restitution = ", 1), "outside the valid range");
}

TEST(ScenarioErrors, NegativeFriction) {
  Doc d;
  d.contact = "[contact]\nfriction = -0.1\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact.friction", value_loc(t, "friction = "), "must be zero or positive");
}

TEST(ScenarioErrors, PoissonRatioAboveHalf) {
  Doc d;
  d.species = "[[species]]\nname = \"glass\"\ndensity = 2500.0\nyoungs_modulus = 1e7\npoisson_ratio = 0.6\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "species[0].poisson_ratio", value_loc(t, "poisson_ratio = "), "outside the valid range");
}

TEST(ScenarioErrors, UnknownSpeciesInWall) {
  Doc d;
  d.walls = kFloor;
  d.walls.replace(d.walls.find("\"glass\""), 7, "\"steel\"");
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].species", find_loc(t, "\"steel\""),
                     "no species named \"steel\"; defined species are: glass");
}

TEST(ScenarioErrors, UnknownSpeciesInContactPair) {
  Doc d;
  d.contact = "[contact]\n[[contact.pair]]\nspecies = [\"glass\", \"steel\"]\nfriction = 0.3\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact.pair[0].species", find_loc(t, "[\"glass\", \"steel\"]"), "no species named \"steel\"");
}

TEST(ScenarioErrors, UnknownSpeciesInInsertComponent) {
  Doc d;
  d.stages = kInsertHead + "diameter = 0.002\n";
  d.stages.replace(d.stages.find("species = \"glass\""), 17, "species = \"sand\"");
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].insert[0].component[0].species", find_loc(t, "\"sand\""), "no species named \"sand\"");
}

TEST(ScenarioErrors, DuplicateContactPair) {
  Doc d;
  d.species += "[[species]]\nname = \"steel\"\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\n";
  d.contact =
      "[contact]\n"
      "[[contact.pair]]\nspecies = [\"glass\", \"steel\"]\nfriction = 0.3\n"
      "[[contact.pair]]\nspecies = [\"steel\", \"glass\"]\nfriction = 0.4\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact.pair[1].species", find_loc(t, "[\"steel\", \"glass\"]"), "given twice");
}

TEST(ScenarioErrors, UnknownWallInMotionAction) {
  Doc d;
  d.walls = kFloor;
  d.stages += "[[stage.action]]\nmotion = { wall = \"lid\", type = \"fixed\" }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].action[0].motion.wall", find_loc(t, "\"lid\""), "no wall named \"lid\"");
}

TEST(ScenarioErrors, UnknownWallInRemoveAction) {
  Doc d;
  d.walls = kFloor;
  d.stages += "[[stage.action]]\nremove_wall = \"lid\"\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].action[0].remove_wall", find_loc(t, "\"lid\""), "no wall named \"lid\"");
}

TEST(ScenarioErrors, EndConditionWithTwoKinds) {
  Doc d;
  d.stages = "[[stage]]\nname = \"settle\"\nend = { time = 0.1, steps = 10 }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].end", value_loc(t, "end = "), "exactly one of 'time'");
}

TEST(ScenarioErrors, LinearLawWithoutStiffnessOrCollisionTime) {
  Doc d;
  d.contact = "[contact]\nlaw = \"linear\"\nrestitution = 0.8\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact", find_loc(t, "[contact]"), "'stiffness'");
}

TEST(ScenarioErrors, LinearLawWithBothStiffnessAndCollisionTime) {
  Doc d;
  d.contact = "[contact]\nlaw = \"linear\"\nstiffness = 1e4\ncollision_time = 1e-4\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact", find_loc(t, "[contact]"), "exactly one of 'stiffness'");
}

TEST(ScenarioErrors, InvalidChoiceListsTheValidOnes) {
  Doc d;
  d.contact = "[contact]\nlaw = \"hooke\"\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "contact.law", value_loc(t, "law = "),
                     "\"hooke\" is not valid; expected one of: hertz_mindlin, linear");
}

TEST(ScenarioErrors, InvalidWallType) {
  Doc d;
  d.walls = kFloor;
  d.walls.replace(d.walls.find("\"plane\""), 7, "\"sphere\"");
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].type", value_loc(t, "type = "),
                     "expected one of: plane, rectangle, disk, cylinder, cone, box");
}

TEST(ScenarioErrors, VibrationWithBothAmplitudeAndGamma) {
  Doc d;
  d.walls = kFloor + "motion = { type = \"vibration\", frequency = 10.0, amplitude = 0.001, gamma = 2.0 }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].motion", value_loc(t, "motion = "), "exactly one of 'amplitude'");
}

TEST(ScenarioErrors, VibrationWithBothAmplitudeAndGammaInAnAction) {
  Doc d;
  d.walls = kFloor;
  d.stages +=
      "[[stage.action]]\n"
      "motion = { wall = \"floor\", type = \"vibration\", frequency = 10.0, amplitude = 0.001, gamma = 2.0 }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].action[0].motion", value_loc(t, "motion = "), "exactly one of 'amplitude'");
}

TEST(ScenarioErrors, RotationWithBothRpmAndOmega) {
  Doc d;
  d.walls = kFloor + "motion = { type = \"rotation\", rpm = 10.0, omega = 1.0 }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "wall[0].motion", value_loc(t, "motion = "), "exactly one of 'omega'");
}

TEST(ScenarioErrors, SieveRowWithLowerAboveUpper) {
  Doc d;
  d.stages = kInsertHead + "size = { sieve = [[0.001, 0.002, 0.5], [0.004, 0.002, 0.5]] }\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "stage[0].insert[0].component[0].size.sieve", value_loc(t, "sieve = "),
                     "need 0 < lower <= upper");
}

TEST(ScenarioErrors, DuplicateWallAndStageNames) {
  {
    Doc d;
    d.walls = kFloor + kFloor;
    const std::string t = d.str();
    EXPECT_INPUT_ERROR(t, "wall[1].name", find_loc(t, "\"floor\"", 0, 1), "defined twice");
  }
  {
    Doc d;
    d.stages += d.stages;
    const std::string t = d.str();
    EXPECT_INPUT_ERROR(t, "stage[1].name", find_loc(t, "\"settle\"", 0, 1), "given twice");
  }
}

TEST(ScenarioErrors, WrongValueTypeSaysWhatWasFound) {
  Doc d;
  d.simulation = "time_step = \"1e-5\"\n";
  const std::string t = d.str();
  EXPECT_INPUT_ERROR(t, "simulation.time_step", value_loc(t, "time_step = "), "expected a number, found \"1e-5\"");
}

TEST(ScenarioErrors, LoadScenarioOfAMissingFileNamesTheFile) {
  try {
    load_scenario("/nonexistent/dir/none.toml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place().file, "/nonexistent/dir/none.toml");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/none.toml"), std::string::npos);
  }
}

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
