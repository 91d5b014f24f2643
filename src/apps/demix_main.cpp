// The demix command line: `demix check FILE` validates a scenario,
// `demix run FILE --out DIR` runs it, `demix analyze FILE RUN` applies the
// scenario's probes to a run's saved frames, `demix plot DIR` draws probe
// output as PNG figures, `demix compare` compares series and sets of runs.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "fmt/format.h"
#include "campaign_command.hpp"
#include "compare_command.hpp"
#include "export_command.hpp"
#include "design_command.hpp"
#include "continuum_command.hpp"
#include "run/analyze.hpp"
#include "run/run.hpp"
#include "scenario/scenario.hpp"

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

int run(const std::string& file, const std::string& out, int threads, bool quiet, bool resume, bool overwrite) {
  using namespace demix;
  const Scenario sc = load_scenario(file);
  RunOptions opt;
  opt.out_dir = out;
  opt.threads = threads;
  opt.progress = !quiet;
  opt.resume = resume;
  opt.overwrite = overwrite;
  try {
    run_scenario(sc, opt);
  } catch (const Interrupted& e) {
    fmt::print(stderr, "{}\nresume with: demix run {} --resume {}\n", e.what(), file, out);
    return 130;
  } catch (const AlreadyFinished& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 0;
  }
  fmt::print(stderr, "results in {}: particles.pvd and walls.pvd (ParaView), timeseries.csv, summary.json\n", out);
  return 0;
}

int analyze(const std::string& file, const std::string& run_dir, const std::string& out) {
  using namespace demix;
  const Scenario sc = load_scenario(file);
  const AnalyzeReport rep = analyze_run(sc, run_dir, out);
  for (const auto& w : rep.warnings) fmt::print(stderr, "warning: {}\n", w);
  fmt::print(stderr, "{} frames analysed; probe output in {}\n", rep.frames, rep.out_dir);
  return 0;
}

// Plots are drawn by scripts/demix_plot.py (Debian's python3-matplotlib).
int plot(const std::string& dir, const std::string& out) {
  const std::string script = std::string(DEMIX_SCRIPTS_DIR) + "/demix_plot.py";
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const std::string cmd = "/usr/bin/python3 " + quote(script) + " " + quote(dir) + (out.empty() ? "" : " " + quote(out));
  const int rc = std::system(cmd.c_str());
  return rc == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  // A file-size limit must fail a write (and so stop the run with a message),
  // not kill the process.
  std::signal(SIGXFSZ, SIG_IGN);
  // Freed memory stays with the process for the next neighbour-list rebuild,
  // whose temporaries are the same size every time: glibc would otherwise map
  // blocks of 128 KiB and more afresh and unmap them when freed, and every
  // 4 KiB page of fresh memory costs a fault (on the benchmark's virtual
  // machine, half of a rebuild's time). 32 MiB is glibc's largest threshold.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{"demix: discrete element simulation of granular segregation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("demix ") + DEMIX_VERSION);
  const std::string docs = (std::filesystem::path(DEMIX_SCRIPTS_DIR).parent_path() / "docs").string();
  app.footer("Every key of a scenario file, its unit and default: " + docs + "/scenario.md (docs/scenario.md in\n"
             "the demix sources); every measure of [[probe]]: " + docs + "/measures.md.");
  std::string file, out;
  int threads = 1;
  bool quiet = false;
  auto* check_cmd = app.add_subcommand("check", "validate a scenario file without running it");
  check_cmd->add_option("file", file, "scenario file (TOML)")->required();
  auto* run_cmd = app.add_subcommand("run", "run a scenario");
  run_cmd->add_option("file", file, "scenario file (TOML)")->required();
  std::string resume_dir;
  bool overwrite = false;
  auto* out_opt = run_cmd->add_option("--out", out, "output folder (one that holds an earlier run is refused)");
  auto* resume_opt = run_cmd->add_option("--resume", resume_dir, "continue the run in this folder from its last checkpoint");
  out_opt->excludes(resume_opt);
  auto* overwrite_opt =
      run_cmd->add_flag("--overwrite", overwrite, "replace the earlier run in the --out folder (only its files)");
  overwrite_opt->excludes(resume_opt);
  // CLI11's PositiveNumber would print its range, up to 1.8e308.
  const CLI::Validator positive_integer(
      [](std::string& v) {
        std::size_t used = 0;
        long n = 0;
        try {
          n = std::stol(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        return used == v.size() && n > 0 && n <= 4096
                   ? std::string()
                   : "takes a positive integer (the number of threads), not '" + v + "'";
      },
      "N > 0");
  run_cmd->add_option("--threads", threads, "threads to use (default 1); the results are the same for any number")
      ->check(positive_integer);
  run_cmd->add_flag("--quiet", quiet, "no progress line");
  std::string run_dir, plot_dir;
  auto* analyze_cmd = app.add_subcommand("analyze", "apply a scenario's [[probe]] tables to a finished run's frames");
  analyze_cmd->add_option("file", file, "scenario file with the probes (TOML)")->required();
  analyze_cmd->add_option("run", run_dir, "the run's output folder")->required();
  analyze_cmd->add_option("--out", out, "where the probe files go (default RUN/analysis)");
  auto* plot_cmd = app.add_subcommand("plot", "draw the probe output of a folder as PNG figures");
  plot_cmd->add_option("dir", plot_dir, "a run folder, its probes/ or analysis/ folder")->required();
  plot_cmd->add_option("--out", out, "where the figures go (default: beside the CSV files)");
  CompareOptions cmp;
  auto* compare_cmd = add_compare_command(app, cmp);
  ExportOptions exp;
  auto* export_cmd = add_export_command(app, exp);
  DesignOptions design_opt;
  auto* design_cmd = add_design_command(app, design_opt);
  CampaignOptions campaign_opt;
  auto* campaign_cmd = add_campaign_command(app, campaign_opt);
  ContinuumOptions continuum;
  add_continuum_commands(app, continuum);
  CLI11_PARSE(app, argc, argv);
  try {
    if (*check_cmd) return check(file);
    if (*analyze_cmd) return analyze(file, run_dir, out);
    if (*plot_cmd) return plot(plot_dir, out);
    if (*compare_cmd) return run_compare(cmp);
    if (*export_cmd) return run_export(exp);
    if (*design_cmd) return run_design(design_opt);
    if (*campaign_cmd) return run_campaign_command(campaign_opt);
    if (int status = 0; run_continuum_command(continuum, status)) return status;
    if (out.empty() && resume_dir.empty()) {
      std::fprintf(stderr, "error: give --out DIR for a new run or --resume DIR to continue one\n");
      return 2;
    }
    return run(file, resume_dir.empty() ? out : resume_dir, threads, quiet, !resume_dir.empty(), overwrite);
  } catch (const demix::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
