// The demix command line, end to end: `demix check` accepts the shipped
// scenarios (the continuum model and fit files among the examples load
// without error) and rejects a bad one with exit code 2 and file:line; `demix run`
// is reproducible for a given seed, reports a failed run in summary.json with
// exit code 1 and leaves no temporary files, and describes each stage of a
// successful run in summary.json.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "continuum/fit.hpp"
#include "continuum/model.hpp"

namespace {

namespace fs = std::filesystem;

// A fresh scratch folder per test, kept when the test fails.
using ScenarioRun = ScratchFolderTest;

TEST_F(ScenarioRun, CheckAcceptsTheBenchmarkScenario) {
  const fs::path scenario = fs::path(kSource) / "bench" / "dense_bed.toml";
  const fs::path csv = (fs::path(kSource) / "bench" / "../../shared/bench/bed.csv").lexically_normal();
  if (!fs::exists(csv)) GTEST_SKIP() << "the benchmark's initial state " << csv << " is not there (it lives in "
                                     << "the shared benchmark folder next to the repository)";
  std::string out;
  EXPECT_EQ(demix("check " + quote(scenario.string()), dir_ / "log", &out), 0) << out;
  EXPECT_NE(out.find("valid"), std::string::npos) << out;
  EXPECT_NE(out.find("initial particles: 20000"), std::string::npos) << out;
}

TEST_F(ScenarioRun, CheckAcceptsTheVibratedBedExample) {
  const fs::path scenario = fs::path(kSource) / "examples" / "study004_vibrated_bed" / "quick.toml";
  ASSERT_TRUE(fs::exists(scenario)) << scenario;
  std::string out;
  EXPECT_EQ(demix("check " + quote(scenario.string()), dir_ / "log", &out), 0) << out;
  EXPECT_NE(out.find("valid"), std::string::npos) << out;
  EXPECT_NE(out.find("stages: fill settle vibrate"), std::string::npos) << out;
}

TEST_F(ScenarioRun, CheckAcceptsEveryExample) {
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(kSource) / "examples")) {
    if (e.path().extension() != ".toml") continue;
    // A campaign file (docs/campaign.md) is checked as one, with every scenario it writes.
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto has_table = [&](const std::string& t) { return text.rfind(t, 0) == 0 || text.find("\n" + t) != std::string::npos; };
    const bool campaign = has_table("[campaign]");
    // Continuum model and fit files (docs/continuum.md) are read as such: the fit with its models and data.
    if (has_table("[model]") || has_table("[fit]")) {
      try {
        if (has_table("[fit]"))
          demix::continuum::load_fit(e.path().string());
        else
          demix::continuum::load_model(e.path().string());
      } catch (const std::exception& err) {
        ADD_FAILURE() << e.path() << "\n" << err.what();
      }
      ++checked;
      continue;
    }
    std::string out;
    EXPECT_EQ(demix((campaign ? "campaign check " : "check ") + quote(e.path().string()), dir_ / "log", &out), 0)
        << e.path() << "\n" << out;
    ++checked;
  }
  EXPECT_GE(checked, 7);
}

TEST_F(ScenarioRun, BadFileExitsTwoAndSaysFileAndLine) {
  std::string text = tiny_scenario(1);
  const std::string typo = "restitutoin = 0.5\n";
  text.insert(text.find("friction = 0.5\n"), typo);
  int line = 1;
  for (std::size_t i = 0; i < text.find(typo); ++i) line += text[i] == '\n';
  const fs::path file = dir_ / "bad.toml";
  write_file(file, text);
  const std::string where = file.string() + ":" + std::to_string(line) + ":";

  std::string out;
  EXPECT_EQ(demix("check " + quote(file.string()), dir_ / "log", &out), 2) << out;
  EXPECT_NE(out.find(where), std::string::npos) << "expected '" << where << "' in:\n" << out;
  EXPECT_NE(out.find("contact.restitutoin"), std::string::npos) << out;

  // `run` rejects it the same way, before writing anything.
  EXPECT_EQ(demix("run " + quote(file.string()) + " --out " + quote((dir_ / "out").string()) + " --quiet",
                  dir_ / "log", &out),
            2)
      << out;
  EXPECT_NE(out.find(where), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "summary.json"));

  // A file that does not exist is an input error too.
  EXPECT_EQ(demix("check " + quote((dir_ / "none.toml").string()), dir_ / "log", &out), 2) << out;
}

TEST_F(ScenarioRun, SameSeedGivesByteIdenticalTimeseries) {
  write_file(dir_ / "tiny.toml", tiny_scenario(7));
  write_file(dir_ / "other_seed.toml", tiny_scenario(8));
  std::string out;
  for (const char* o : {"a", "b"})
    ASSERT_EQ(demix("run " + quote((dir_ / "tiny.toml").string()) + " --out " + quote((dir_ / o).string()) +
                        " --quiet",
                    dir_ / "log", &out),
              0)
        << out;
  ASSERT_EQ(demix("run " + quote((dir_ / "other_seed.toml").string()) + " --out " + quote((dir_ / "c").string()) +
                      " --quiet",
                  dir_ / "log", &out),
            0)
      << out;
  const std::string a = read_file(dir_ / "a" / "timeseries.csv");
  const std::string b = read_file(dir_ / "b" / "timeseries.csv");
  const std::string c = read_file(dir_ / "c" / "timeseries.csv");
  // The run did something: a header, the first row, one row per ms of 8 ms,
  // 40 particles that move.
  std::vector<std::string> rows;
  std::istringstream in(a);
  for (std::string l; std::getline(in, l);) rows.push_back(l);
  ASSERT_GE(rows.size(), 9u) << a;
  EXPECT_NE(rows.back().find(",settle,40,"), std::string::npos) << rows.back();
  EXPECT_EQ(a, b) << "two runs with the same seed differ";
  // And the comparison can tell runs apart: another seed places the particles elsewhere.
  EXPECT_NE(a, c) << "runs with seeds 7 and 8 gave the same time series";
  // The frames agree too.
  const std::string last = "frames/particles_000004.vtu";
  ASSERT_TRUE(fs::exists(dir_ / "a" / last));
  EXPECT_EQ(read_file(dir_ / "a" / last), read_file(dir_ / "b" / last));
}

TEST_F(ScenarioRun, FailedRunExitsOneAndSaysWhyInTheSummary) {
  // 100,000 spheres of 3 mm do not fit into 16 cm^3.
  write_file(dir_ / "overfull.toml", tiny_scenario(1, 100000, 50));
  std::string out;
  EXPECT_EQ(demix("run " + quote((dir_ / "overfull.toml").string()) + " --out " + quote((dir_ / "out").string()) +
                      " --quiet",
                  dir_ / "log", &out),
            1)
      << out;
  EXPECT_NE(out.find("error:"), std::string::npos) << out;
  const fs::path summary = dir_ / "out" / "summary.json";
  ASSERT_TRUE(fs::exists(summary)) << "no summary.json after a failed run; output:\n" << out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(read_file(summary))) << read_file(summary);
  EXPECT_EQ(j.value("status", ""), "failed") << j.dump(2);
  ASSERT_TRUE(j.contains("error") && j["error"].is_string()) << j.dump(2);
  const std::string error = j["error"];
  EXPECT_NE(error.find("fill.insert[0]"), std::string::npos) << error;
  EXPECT_NE(error.find("100000"), std::string::npos) << error;
  EXPECT_TRUE(j.contains("stages") && j["stages"].is_array()) << j.dump(2);
  const std::vector<fs::path> tmps = tmp_files(dir_ / "out");
  EXPECT_TRUE(tmps.empty()) << "left behind: " << (tmps.empty() ? "" : tmps.front().string());
}

TEST_F(ScenarioRun, CsvErrorExitsTwoAndSaysCsvLine) {
  // The CSV's third data row (line 4) has a type that [initial] does not map.
  write_file(dir_ / "bed.csv",
             "id,type,radius,density,x,y,z\n"
             "1,1,0.0015,2500.0,0.005,0.005,0.005\n"
             "2,1,0.0015,2500.0,0.010,0.005,0.005\n"
             "3,3,0.0015,2500.0,0.015,0.005,0.005\n");
  std::string text = tiny_scenario(1);
  text.insert(text.find("[output]"), "[initial]\ncsv = \"bed.csv\"\nspecies = { 1 = \"glass\" }\n\n");
  write_file(dir_ / "from_csv.toml", text);
  std::string out;
  EXPECT_EQ(demix("check " + quote((dir_ / "from_csv.toml").string()), dir_ / "log", &out), 2) << out;
  EXPECT_NE(out.find("bed.csv:4:"), std::string::npos) << out;
  // With the type mapped, the same file is valid.
  text.replace(text.find("{ 1 = \"glass\" }"), 15, "{ 1 = \"glass\", 3 = \"glass\" }");
  write_file(dir_ / "from_csv.toml", text);
  EXPECT_EQ(demix("check " + quote((dir_ / "from_csv.toml").string()), dir_ / "log", &out), 0) << out;
  EXPECT_NE(out.find("initial particles: 3"), std::string::npos) << out;
}

TEST_F(ScenarioRun, MaxTimeReachedFailsTheRunAfterTheStagesBefore) {
  std::string text = tiny_scenario(1);
  text.replace(text.find("end = { steps = 200 }\n", text.find("name = \"settle\"")), 22,
               "end = { kinetic_energy_below = 1e-30, max_time = 0.002 }\n");
  write_file(dir_ / "never_still.toml", text);
  std::string out;
  EXPECT_EQ(demix("run " + quote((dir_ / "never_still.toml").string()) + " --out " +
                      quote((dir_ / "out").string()) + " --quiet",
                  dir_ / "log", &out),
            1)
      << out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(read_file(dir_ / "out" / "summary.json")));
  EXPECT_EQ(j.value("status", ""), "failed") << j.dump(2);
  EXPECT_NE(j.value("error", "").find("max_time"), std::string::npos) << j.dump(2);
  // The stage that finished is still reported.
  ASSERT_TRUE(j["stages"].is_array()) << j.dump(2);
  ASSERT_EQ(j["stages"].size(), 1u) << j.dump(2);
  EXPECT_EQ(j["stages"][0].value("name", ""), "fill");
  EXPECT_TRUE(tmp_files(dir_ / "out").empty());
}

TEST_F(ScenarioRun, UnwritableOutputFolderExitsOne) {
  write_file(dir_ / "tiny.toml", tiny_scenario(1));
  write_file(dir_ / "a_file", "not a folder\n");
  std::string out;
  EXPECT_EQ(demix("run " + quote((dir_ / "tiny.toml").string()) + " --out " +
                      quote((dir_ / "a_file" / "out").string()) + " --quiet",
                  dir_ / "log", &out),
            1)
      << out;
  EXPECT_NE(out.find("error:"), std::string::npos) << out;
}

TEST_F(ScenarioRun, SummaryListsEachStage) {
  write_file(dir_ / "tiny.toml", tiny_scenario(3));
  std::string out;
  ASSERT_EQ(demix("run " + quote((dir_ / "tiny.toml").string()) + " --out " + quote((dir_ / "out").string()) +
                      " --quiet",
                  dir_ / "log", &out),
            0)
      << out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(read_file(dir_ / "out" / "summary.json")));
  EXPECT_EQ(j.value("status", ""), "ok") << j.dump(2);
  EXPECT_FALSE(j.contains("error")) << j.dump(2);
  ASSERT_TRUE(j.contains("stages") && j["stages"].is_array()) << j.dump(2);
  ASSERT_EQ(j["stages"].size(), 2u) << j.dump(2);
  const char* names[] = {"fill", "settle"};
  for (int k = 0; k < 2; ++k) {
    const nlohmann::json& s = j["stages"][k];
    SCOPED_TRACE(s.dump());
    for (const char* key : {"name", "steps", "sim_time", "wall_seconds", "particle_steps_per_second"})
      ASSERT_TRUE(s.contains(key)) << "stage entry without '" << key << "'";
    EXPECT_EQ(s["name"], names[k]);
    ASSERT_TRUE(s["steps"].is_number_integer());
    EXPECT_EQ(s["steps"].get<long long>(), 200);
    ASSERT_TRUE(s["sim_time"].is_number());
    EXPECT_NEAR(s["sim_time"].get<double>(), 200 * 2e-5, 1e-12);
    ASSERT_TRUE(s["wall_seconds"].is_number());
    EXPECT_GE(s["wall_seconds"].get<double>(), 0.0);
    ASSERT_TRUE(s["particle_steps_per_second"].is_number());
    EXPECT_GT(s["particle_steps_per_second"].get<double>(), 0.0);  // 40 particles were stepped
  }
  EXPECT_EQ(j.value("particles", -1), 40) << j.dump(2);
  for (const char* f : {"particles.pvd", "walls.pvd", "timeseries.csv", "frames/particles_000000.vtu",
                        "frames/walls_000000.vtp"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  EXPECT_TRUE(tmp_files(dir_ / "out").empty());
}

// Where the time went (sim/step_times.hpp): every part of the step and of the
// run with its seconds and share; the shares with "other" make the whole,
// and the parts this run has (pairs, walls, integration, output) took time.
TEST_F(ScenarioRun, SummaryGivesTheTimeOfEachPartOfTheStep) {
  write_file(dir_ / "tiny.toml", tiny_scenario(3));
  std::string out;
  ASSERT_EQ(demix("run " + quote((dir_ / "tiny.toml").string()) + " --out " + quote((dir_ / "out").string()), dir_ / "log",
                  &out),
            0)
      << out;
  EXPECT_NE(out.find("time by part: "), std::string::npos) << out;
  const nlohmann::json j = nlohmann::json::parse(read_file(dir_ / "out" / "summary.json"));
  ASSERT_TRUE(j.contains("time_by_part")) << j.dump(2);
  const nlohmann::json& t = j["time_by_part"];
  double share = 0;
  for (const char* part : {"integration", "bodies", "removal", "neighbour_lists", "pairs", "superquadric_pairs", "walls",
                           "mesh_walls", "superquadric_walls", "insertion", "probes", "output", "checkpoints", "other"}) {
    ASSERT_TRUE(t["seconds"].contains(part) && t["share"].contains(part)) << part << "\n" << t.dump(2);
    EXPECT_GE(t["seconds"][part].get<double>(), 0.0) << part;
    share += t["share"][part].get<double>();
  }
  EXPECT_NEAR(share, 1.0, 1e-9);
  for (const char* part : {"integration", "pairs", "walls", "output"}) EXPECT_GT(t["seconds"][part].get<double>(), 0.0) << part;
  EXPECT_EQ(t["seconds"]["bodies"].get<double>(), 0.0) << "no bodies, no time for them";
  // The list was built at least once, and the line says how often.
  ASSERT_TRUE(t.contains("list_builds")) << t.dump(2);
  EXPECT_GE(t["list_builds"].get<int>(), 1);
  EXPECT_NE(out.find("; " + std::to_string(t["list_builds"].get<int>()) + " list builds"), std::string::npos) << out;
}

// Pouring at a mass rate: batches every `interval` of mass_rate * interval,
// until `mass`; and a gate that a stage removes lets the heap fall through.
TEST_F(ScenarioRun, PourDeliversItsMassAndRemovingTheGateEmptiesTheBox) {
  const std::string scenario =
      "[simulation]\ntime_step = 2e-5\nseed = 5\ndomain = { min = [-0.1, -0.1, -0.2], max = [0.1, 0.1, 0.3] }\n"
      "[[species]]\nname = \"glass\"\ndensity = 2500.0\nyoungs_modulus = 5e6\npoisson_ratio = 0.25\n"
      "[contact]\nrestitution = 0.3\nfriction = 0.5\n"
      "[[wall]]\nname = \"box\"\nspecies = \"glass\"\ntype = \"box\"\nmin = [0.0, 0.0, 0.0]\n"
      "max = [0.04, 0.04, 0.2]\nopen = [\"+z\", \"-z\"]\n"
      "[[wall]]\nname = \"gate\"\nspecies = \"glass\"\ntype = \"rectangle\"\ncenter = [0.02, 0.02, 0.0]\n"
      "normal = [0.0, 0.0, 1.0]\nsize = [0.04, 0.04]\n"
      "[output]\ntimeseries_interval = 0.01\n"
      "[[stage]]\nname = \"pour\"\nend = { time = 0.3 }\n"
      "[[stage.pour]]\nregion = { box = { min = [0.0, 0.0, 0.12], max = [0.04, 0.04, 0.16] } }\n"
      "mass_rate = 0.1\nmass = 0.02\ninterval = 0.02\n"
      "[[stage.pour.component]]\nspecies = \"glass\"\ndiameter = 0.004\n"
      "[[stage]]\nname = \"open\"\nend = { time = 0.4 }\n[[stage.action]]\nremove_wall = \"gate\"\n";
  write_file(dir_ / "pour.toml", scenario);
  std::string out;
  ASSERT_EQ(demix("run " + quote((dir_ / "pour.toml").string()) + " --out " + quote((dir_ / "out").string()) +
                      " --quiet",
                  dir_ / "log", &out),
            0)
      << out;
  // Read the particle count over time from the time series.
  std::istringstream ts(read_file(dir_ / "out" / "timeseries.csv"));
  std::string line;
  std::getline(ts, line);
  const double m1 = 2500 * 3.14159265358979323846 / 6 * 0.004 * 0.004 * 0.004;
  double max_mass = 0, last_mass = 0, mass_at_011 = -1;
  while (std::getline(ts, line)) {
    std::vector<std::string> c;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) c.push_back(f);
    const double t = std::stod(c[1]);
    const double mass = std::stod(c[3]) * m1;
    if (mass_at_011 < 0 && t >= 0.11 - 1e-9) mass_at_011 = mass;
    max_mass = std::max(max_mass, mass);
    last_mass = mass;
  }
  // At 0.1 kg/s in batches of 2 g every 0.02 s, t = 0.11 s (between two
  // batches) has seen the six at 0, 0.02, ..., 0.1: 12 g, each batch within
  // half a particle.
  EXPECT_NEAR(mass_at_011, 0.012, 6 * 0.5 * m1);
  // The total is 20 g (within half a particle per batch), all in the box.
  EXPECT_NEAR(max_mass, 0.02, 10 * 0.5 * m1);
  // With the gate gone the particles fall out of the domain and are removed.
  EXPECT_EQ(last_mass, 0.0);
  nlohmann::json j = nlohmann::json::parse(read_file(dir_ / "out" / "summary.json"));
  EXPECT_NEAR(j.value("lost_particles", 0) * m1, max_mass, 1e-12);
}

}  // namespace
