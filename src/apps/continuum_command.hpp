#pragma once
// `demix solve MODEL.toml --out DIR [--threads N]`: run a continuum segregation model
// (fields.csv, discharge.csv, annuli.csv, summary.json).
// `demix fit FIT.toml --out DIR [--threads N]`: fit a model's parameters to data and
// predict other cases with them (fit.json, points.csv, fit/, predict_NAME/).
// docs/continuum.md describes both files.
#include <string>

#include <CLI/CLI.hpp>

struct ContinuumOptions {
  CLI::App* solve = nullptr;
  CLI::App* fit = nullptr;
  std::string file, out;
  int threads = 1;
};

void add_continuum_commands(CLI::App& app, ContinuumOptions& o);
// True when one of the commands was given; its exit status in `status`.
bool run_continuum_command(const ContinuumOptions& o, int& status);
