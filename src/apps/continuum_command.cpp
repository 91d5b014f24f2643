#include "continuum_command.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "continuum/fit.hpp"
#include "continuum/model.hpp"
#include "core/error.hpp"

namespace fs = std::filesystem;

void add_continuum_commands(CLI::App& app, ContinuumOptions& o) {
  o.solve = app.add_subcommand("solve", "run a continuum segregation model file (docs/continuum.md)");
  o.solve->add_option("model", o.file, "model file (TOML)")->required();
  o.solve->add_option("--out", o.out, "output folder")->required();
  o.solve->add_option("--threads", o.threads, "threads for the solver (the same results for any count)")
      ->check(CLI::PositiveNumber);
  o.fit = app.add_subcommand("fit", "fit a continuum model's parameters to data, then predict other cases (docs/continuum.md)");
  o.fit->add_option("file", o.file, "fit file (TOML)")->required();
  o.fit->add_option("--out", o.out, "output folder")->required();
  o.fit->add_option("--threads", o.threads, "threads for each solve (the same results for any count)")
      ->check(CLI::PositiveNumber);
}

bool run_continuum_command(const ContinuumOptions& o, int& status) {
  using namespace demix::continuum;
  if (o.solve && *o.solve) {
    ModelConfig m = load_model(o.file);
    m.options.threads = o.threads;
    const ModelRun r = run_model(m);
    const std::string tmp = o.out + ".partial";
    std::error_code ec;
    fs::remove_all(tmp, ec);
    write_model_run(m, r, tmp);
    fs::remove_all(o.out, ec);
    fs::rename(tmp, o.out, ec);
    if (ec) throw demix::OutputError(fmt::format("cannot move {} to {}: {}", tmp, o.out, ec.message()));
    fmt::print(stderr, "{} steps, {:.3g} s of wall time; results in {}: fields.csv, summary.json{}{}\n", r.steps,
               r.wall_seconds, o.out, r.annuli.empty() ? "" : ", annuli.csv",
               r.discharge.size() > 1 && r.outflow.size() && r.outflow[0] + r.outflow.back() > 0 ? ", discharge.csv" : "");
    status = 0;
    return true;
  }
  if (o.fit && *o.fit) {
    FitConfig f = load_fit(o.file);
    f.model.options.threads = o.threads;
    for (Prediction& p : f.predictions) p.model.options.threads = o.threads;
    const FitReport rep = run_fit(f, o.out, [&](int it, double rms, const std::vector<double>& p) {
      std::string line = fmt::format("iteration {}: RMS residual {:.4g}", it + 1, rms);
      for (std::size_t k = 0; k < p.size(); ++k) line += fmt::format(", {} {:.4g}", f.parameters[k].label(), p[k]);
      fmt::print(stderr, "{}\n", line);
    });
    for (std::size_t k = 0; k < f.parameters.size(); ++k)
      fmt::print(stderr, "  {} = {:.4g} +- {:.2g} {}\n", f.parameters[k].label(), rep.result.parameters[k],
                 rep.result.standard_errors[k], f.parameters[k].unit());
    fmt::print(stderr, "fit: RMS residual {:.3g} over {} points (R^2 {:.3f}), {} solves in {:.3g} s{}\n", rep.fit.rms,
               rep.fit.points, rep.fit.r_squared, rep.solves, rep.wall_seconds,
               rep.result.converged ? "" : "; " + rep.result.message);
    for (std::size_t k = 0; k < f.predictions.size(); ++k)
      fmt::print(stderr, "predict {}: RMS difference {:.3g} over {} points\n", f.predictions[k].name,
                 rep.predictions[k].rms, rep.predictions[k].points);
    fmt::print(stderr, "results in {}: fit.json, points.csv, fit/, predict_*/\n", o.out);
    status = 0;
    return true;
  }
  return false;
}
