// The demix command line: `demix check FILE` validates a scenario,
// `demix run FILE --out DIR` runs it.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "fmt/format.h"
#include "run/run.hpp"
#include "scenario/scenario.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

int check(const std::string& file) {
  using namespace demix;
  const Scenario sc = load_scenario(file);
  std::vector<std::string> warnings;
  Simulation sim = build_simulation(sc, warnings);
  const TimeStepAdvice adv = advise_time_step(sc, sim);
  fmt::print("{}: valid\n", file);
  fmt::print("  species: {}\n", sc.materials.count());
  for (int i = 0; i < sc.materials.count(); ++i) {
    const Species& s = sc.materials.species(i);
    fmt::print("    {:<12} density {:g} kg/m3, E {:g} Pa, nu {:g}\n", s.name, s.density, s.youngs_modulus, s.poisson_ratio);
  }
  fmt::print("  walls: {}\n", sc.walls.size());
  fmt::print("  initial particles: {}\n", sim.particles().size());
  fmt::print("  stages:");
  for (const auto& st : sc.stages) fmt::print(" {}", st.name);
  fmt::print("\n  time step: {:g} s", sc.time_step);
  if (adv.rayleigh_time > 0)
    fmt::print(" = {:.1f}% of the Rayleigh time {:.4g} s (suggested: {:.3g} s or less)", 100 * adv.fraction,
               adv.rayleigh_time, kSafeRayleighFraction * adv.rayleigh_time);
  fmt::print("\n");
  for (const auto& w : sc.warnings) fmt::print("warning: {}\n", w);
  for (const auto& w : warnings) fmt::print("warning: {}\n", w);
  for (const auto& w : adv.warnings) fmt::print("warning: {}\n", w);
  return 0;
}

int run(const std::string& file, const std::string& out, int threads, bool quiet, bool resume) {
  using namespace demix;
  const Scenario sc = load_scenario(file);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  RunOptions opt;
  opt.out_dir = out;
  opt.threads = threads;
  opt.progress = !quiet;
  opt.resume = resume;
  try {
    run_scenario(sc, opt);
  } catch (const Interrupted& e) {
    fmt::print(stderr, "{}\nresume with: demix run {} --resume {}\n", e.what(), file, out);
    return 130;
  }
  fmt::print(stderr, "results in {}: particles.pvd and walls.pvd (ParaView), timeseries.csv, summary.json\n", out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A file-size limit must fail a write (and so stop the run with a message),
  // not kill the process.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"demix: discrete element simulation of granular segregation"};
  app.require_subcommand(1);
  std::string file, out;
  int threads = 1;
  bool quiet = false;
  auto* check_cmd = app.add_subcommand("check", "validate a scenario file without running it");
  check_cmd->add_option("file", file, "scenario file (TOML)")->required();
  auto* run_cmd = app.add_subcommand("run", "run a scenario");
  run_cmd->add_option("file", file, "scenario file (TOML)")->required();
  std::string resume_dir;
  auto* out_opt = run_cmd->add_option("--out", out, "output folder");
  auto* resume_opt = run_cmd->add_option("--resume", resume_dir, "continue the run in this folder from its last checkpoint");
  out_opt->excludes(resume_opt);
  run_cmd->add_option("--threads", threads, "threads to use")->check(CLI::PositiveNumber);
  run_cmd->add_flag("--quiet", quiet, "no progress line");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*check_cmd) return check(file);
    if (out.empty() && resume_dir.empty()) {
      std::fprintf(stderr, "error: give --out DIR for a new run or --resume DIR to continue one\n");
      return 2;
    }
    return run(file, resume_dir.empty() ? out : resume_dir, threads, quiet, !resume_dir.empty());
  } catch (const demix::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
