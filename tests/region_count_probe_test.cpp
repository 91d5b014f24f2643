// The region_count probe: how many particles of each species, and what mass,
// are inside a region over time (a silo's content, a drum's zones); by
// construction, and the same numbers online and from `demix analyze`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "measure/probe.hpp"
#include "run/analyze.hpp"
#include "run/run.hpp"
#include "scenario/scenario.hpp"
#include "probe_files.hpp"

namespace demix {
namespace {

namespace fs = std::filesystem;

using testing::read_text;
fs::path fresh_dir(const std::string& name) { return testing::fresh_dir("demix_region_count_test_", name); }

// Two species in a box that empties through its floor, removed after 0.05 s.
const char* kScenario = R"(
[simulation]
time_step = 2e-5
seed = 3
domain = { min = [-0.05, -0.05, -0.1], max = [0.05, 0.05, 0.1] }
[[species]]
name = "big"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25
[[species]]
name = "fine"
density = 2000.0
youngs_modulus = 1e7
poisson_ratio = 0.25
[contact]
restitution = 0.3
friction = 0.5
[[wall]]
name = "bin"
species = "big"
type = "box"
min = [-0.01, -0.01, 0.0]
max = [0.01, 0.01, 0.06]
open = ["+z", "-z"]
[[wall]]
name = "gate"
species = "big"
type = "rectangle"
center = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
size = [0.02, 0.02]
[output]
frame_interval = 0.02
[[stage]]
name = "fill"
end = { time = 0.06 }
[[stage.insert]]
region = { box = { min = [-0.01, -0.01, 0.0], max = [0.01, 0.01, 0.06] } }
count = 60
[[stage.insert.component]]
species = "big"
diameter = 0.004
[[stage.insert.component]]
species = "fine"
diameter = 0.003
[[stage]]
name = "empty"
end = { time = 0.1 }
[[stage.action]]
remove_wall = "gate"
)";

const char* kProbe = R"(
[[probe]]
name = "content"
measure = "region_count"
region = { box = { min = [-0.01, -0.01, 0.0], max = [0.01, 0.01, 0.06] } }
every = 0.02
)";

TEST(RegionCountProbe, CountsAndMassesPerSpeciesInsideTheRegion) {
  const fs::path dir = fresh_dir("unit");
  const Scenario sc = parse_scenario(std::string(kScenario) + kProbe, "count.toml");
  ASSERT_EQ(sc.probes.size(), 1u);
  auto probe = make_probe(sc.probes[0], dir.string());
  Snapshot s;
  s.time = 0.25;
  s.species_names = {"big", "fine"};
  auto add = [&](int species, Vec3 x, double mass) {
    s.id.push_back(static_cast<std::int64_t>(s.id.size()));
    s.species.push_back(species);
    s.radius.push_back(0.001);
    s.mass.push_back(mass);
    s.x.push_back(x);
    s.v.push_back({});
  };
  for (int k = 0; k < 3; ++k) add(0, {0, 0, 0.01 * (k + 1)}, 0.5);  // inside
  for (int k = 0; k < 2; ++k) add(1, {0.005, 0, 0.02}, 0.25);       // inside
  add(0, {0, 0, -0.01}, 0.5);                                       // below the bin
  add(1, {0.02, 0, 0.02}, 0.25);                                    // beside it
  probe->sample(s);
  probe->finish();
  EXPECT_EQ(read_text(dir / "content.csv"),
            "time_s,count,mass_kg,count_big,mass_big_kg,count_fine,mass_fine_kg\n"
            "0.25,5,2,3,1.5,2,0.5\n");
}

TEST(RegionCountProbe, ChosenSpeciesOnly) {
  std::string probe = kProbe;
  probe.insert(probe.find("every"), "species = [\"fine\"]\n");
  const fs::path dir = fresh_dir("species");
  const Scenario sc = parse_scenario(std::string(kScenario) + probe, "count.toml");
  auto p = make_probe(sc.probes[0], dir.string());
  Snapshot s;
  s.species_names = {"big", "fine"};
  s.id = {1, 2};
  s.species = {0, 1};
  s.radius = {0.001, 0.001};
  s.mass = {1.0, 2.0};
  s.x = {Vec3{0, 0, 0.01}, Vec3{0, 0, 0.02}};
  s.v = {Vec3{}, Vec3{}};
  p->sample(s);
  EXPECT_EQ(read_text(dir / "content.csv"), "time_s,count,mass_kg,count_fine,mass_fine_kg\n0,1,2,1,2\n");
}

TEST(RegionCountProbe, NeedsARegion) {
  const std::string text = std::string(kScenario) +
                           "[[probe]]\nname = \"content\"\nmeasure = \"region_count\"\nevery = 0.02\n";
  try {
    parse_scenario(text, "count.toml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place().key, "probe[0].region") << e.what();
  }
}

TEST(RegionCountProbe, OnlineAndOfflineGiveTheSameFileAsTheBinEmpties) {
  const fs::path dir = fresh_dir("run");
  const Scenario sc = parse_scenario(std::string(kScenario) + kProbe, "count.toml");
  RunOptions opt;
  opt.out_dir = (dir / "run").string();
  opt.progress = false;
  run_scenario(sc, opt);
  analyze_run(sc, opt.out_dir, (dir / "offline").string());
  const std::string online = read_text(dir / "run" / "probes" / "content.csv");
  EXPECT_EQ(online, read_text(dir / "offline" / "content.csv"));
  // Full while filling (60 particles), then emptying once the gate is gone.
  std::istringstream rows(online);
  std::string line;
  std::getline(rows, line);
  std::vector<int> counts;
  while (std::getline(rows, line)) counts.push_back(std::stoi(line.substr(line.find(',') + 1)));
  ASSERT_EQ(counts.size(), 9u) << online;  // t = 0, 0.02, ..., 0.16
  EXPECT_EQ(counts[0], 0);                  // before the fill's insertion
  EXPECT_EQ(counts[3], 60);                 // t = 0.06, the end of the fill
  EXPECT_LT(counts.back(), 60);
}

}  // namespace
}  // namespace demix
