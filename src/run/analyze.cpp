#include "run/analyze.hpp"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/frame_reader.hpp"
#include "measure/probe.hpp"

namespace demix {
namespace fs = std::filesystem;

namespace {

// Stage of each instant from summary.json: stage k covers (end_{k-1}, end_k],
// the first one also t = 0, as online probes see them.
struct StageSpan {
  std::string name;
  double end = 0;
};

std::vector<StageSpan> stage_spans(const std::string& run_dir, const Scenario& sc) {
  const fs::path p = fs::path(run_dir) / "summary.json";
  std::vector<StageSpan> spans;
  std::ifstream in(p);
  if (!in) throw InputError(SourcePlace{p.string(), 0, 0, ""}, "cannot open the run's summary.json");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InputError(SourcePlace{p.string(), 0, 0, ""}, fmt::format("not valid JSON: {}", e.what()));
  }
  double t = 0;
  for (const auto& st : j.value("stages", nlohmann::json::array())) {
    t += st.value("sim_time", 0.0);
    spans.push_back({st.value("name", std::string()), t});
  }
  // A run cut short: the stage it was in has no entry yet.
  if (spans.size() < sc.stages.size()) spans.push_back({sc.stages[spans.size()].name, 1e300});
  return spans;
}

std::string stage_at(const std::vector<StageSpan>& spans, double t, double dt) {
  for (const StageSpan& s : spans)
    if (t <= s.end + 0.5 * dt) return s.name;
  return spans.empty() ? std::string() : spans.back().name;
}

}  // namespace

AnalyzeReport analyze_run(const Scenario& sc, const std::string& run_dir, std::string out_dir) {
  AnalyzeReport rep;
  if (out_dir.empty()) out_dir = (fs::path(run_dir) / "analysis").string();
  if (sc.probes.empty())
    throw InputError(SourcePlace{sc.file, 0, 0, "probe"}, "the scenario has no [[probe]] tables: nothing to measure");
  const std::vector<FrameFiles> frames = list_frames(run_dir);
  if (frames.empty()) throw InputError(SourcePlace{run_dir, 0, 0, ""}, "the run has no frames");
  const std::vector<StageSpan> spans = stage_spans(run_dir, sc);
  // Written beside the target and moved in at the end, so a failed analysis
  // leaves the earlier one intact.
  const std::string tmp = out_dir + ".partial";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  ProbeSet probes(sc.probes, tmp, sc.time_step);
  bool warned = false;
  for (const FrameFiles& f : frames) {
    Snapshot s = read_frame(f);
    for (int k = 0; k < sc.materials.count(); ++k) s.species_names.push_back(sc.materials.species(k).name);
    for (const Wall& w : sc.walls) s.wall_names.push_back(w.name);
    bool missing = false;
    probes.sample_all(s, stage_at(spans, s.time, sc.time_step), missing);
    if (missing && !warned) {
      rep.warnings.push_back(
          "contact probes were skipped: the run wrote no contacts; run it with [output] contacts = true");
      warned = true;
    }
    ++rep.frames;
  }
  probes.finish();
  fs::remove_all(out_dir, ec);
  fs::rename(tmp, out_dir, ec);
  if (ec) throw OutputError(fmt::format("cannot move {} to {}: {}", tmp, out_dir, ec.message()));
  rep.out_dir = out_dir;
  return rep;
}

}  // namespace demix
