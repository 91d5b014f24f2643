#pragma once
// `demix analyze`: the scenario's probes applied afterwards to a run's saved
// frames, so a user can ask a new question of an old run (edit or add
// [[probe]] tables in a copy of the scenario). Every probe samples every
// frame of the stages it names; its `every` is the online schedule only.
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace demix {

struct AnalyzeReport {
  std::size_t frames = 0;
  std::string out_dir;
  std::vector<std::string> warnings;
};

// Reads `run_dir` (particles.pvd, frames/, summary.json), writes the probes'
// files into `out_dir` (default run_dir/analysis), replacing it only when
// every frame was analysed.
AnalyzeReport analyze_run(const Scenario& sc, const std::string& run_dir, std::string out_dir);

}  // namespace demix
