// The stage loop of a run, resumable: everything that decides what happens
// next (stage, step within it, pours, random numbers, output written) lives in
// the simulation or in StageRunner's members, and both go into checkpoints.
#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/progress.hpp"
#include "measure/probe.hpp"
#include "measure/snapshot_of.hpp"
#include "run/run.hpp"
#include "run/guards.hpp"
#include "sim/step_times.hpp"

namespace demix {
namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

constexpr char kMagic[8] = {'D', 'E', 'M', 'I', 'X', 'C', 'K', '1'};
constexpr std::uint32_t kFormat = 5;  // 2: the step of the last renumbering; 3: rigid bodies; 4: lane counts;
                                       // 5: bodies' radius_eq, the superquadric warm starts' drift

struct PourState {
  double next_time = 0;
  double poured = 0;
  std::vector<double> mass_due;
  bool done = false;
};


void run_pour(Simulation& sim, const PourSpec& pour, PourState& ps, double stage_time, Rng& rng,
              std::vector<std::string>& warnings) {
  if (ps.done || stage_time + 1e-12 < ps.next_time) return;
  ps.next_time += pour.interval;
  const InsertSpec& spec = pour.insert;
  // Mass fractions of each component (convert number fractions by mean mass).
  std::vector<double> share;
  double total = 0;
  for (const auto& c : spec.components) {
    const double m = spec.basis == FractionBasis::Mass
                         ? c.fraction
                         : c.fraction * c.size.mean_volume() * sim.materials().species(c.species).density;
    share.push_back(m);
    total += m;
  }
  double batch = pour.mass_rate * pour.interval;
  if (pour.total_mass > 0) batch = std::min(batch, pour.total_mass - ps.poured);
  for (std::size_t c = 0; c < share.size(); ++c) ps.mass_due[c] += batch * share[c] / total;
  std::vector<PlannedParticle> plan = plan_by_mass(spec, sim.materials(), ps.mass_due, rng);
  std::vector<PlannedParticle> left;
  const InsertResult res = place_particles(sim, spec, plan, rng, false, &left);
  ps.poured += res.mass;
  if (!left.empty()) {
    // The feed region is still full: carry the mass over to the next batch.
    for (const auto& q : left) {
      const auto& comp = spec.components[q.component];
      ps.mass_due[q.component] += sim.materials().species(comp.species).density * 3.14159265358979323846 / 6 *
                                  q.diameter * q.diameter * q.diameter;
    }
    if (warnings.empty() || warnings.back().find(spec.name) == std::string::npos) {
      warnings.push_back(fmt::format("pour '{}': the feed region could not take a whole batch at t = {:.4g} s; "
                                     "the rest is carried over (the achieved rate is below mass_rate)",
                                     spec.name, sim.time()));
      std::fprintf(stderr, "warning: %s\n", warnings.back().c_str());
    }
  }
  if (pour.total_mass > 0 && ps.poured >= pour.total_mass * (1 - 1e-9)) ps.done = true;
}


// Steps between frames of a stage (0: a frame at its end only).
long long frame_every(const Scenario& sc, const StageConfig& st) {
  const double dt = st.frame_interval ? *st.frame_interval : sc.output.frame_interval;
  return dt > 0 ? std::max(1LL, std::llround(dt / sc.time_step)) : 0;
}

// The steps of the stages after one, for the run's ETA: those that end on
// their kinetic energy have no known length.
struct StepsAhead {
  long long steps = 0;
  bool open_ended = false;
};

class StageRunner {
 public:
  StageRunner(const Scenario& sc, const RunOptions& opt)
      : sc_(sc), opt_(opt), out_(opt.out_dir, sc.output.vtk, opt.resume), rng_(sc.seed),
        guards_(sc.guards), progress_(opt.progress),
        probes_(sc.probes, (fs::path(opt.out_dir) / "probes").string(), sc.time_step) {
    out_.set_contacts(sc.output.contacts);
  }

  RunReport run();

 private:
  void start_fresh();
  void resume();
  void run_stage_actions(const StageConfig& st);
  bool stage_loop(const StageConfig& st);  // false when interrupted
  void finish_stage(const StageConfig& st);
  void warn_if_emptied(const StageConfig& st);  // half the stage's particles or more left the domain
  StepsAhead steps_after(std::uint64_t stage) const;
  void refresh_skin();
  void sample_probes(const std::string& stage);
  void checkpoint();
  void summary(const std::string& status, const std::string& error);
  std::string checkpoint_path() const { return (fs::path(opt_.out_dir) / "checkpoint.bin").string(); }

  const Scenario& sc_;
  const RunOptions& opt_;
  RunOutput out_;
  Simulation sim_;
  Rng rng_;
  Guards guards_;
  Progress progress_;
  RunReport report_;
  ProbeSet probes_;
  nlohmann::json extra_;
  // The run's state is complete (started fresh, or loaded from a checkpoint):
  // only then may a failure write the summary or a checkpoint. A resume that
  // fails before it leaves the folder as it was.
  bool ready_ = false;
  long long ts_every_ = 100;
  // Position in the run.
  std::uint64_t stage_ = 0;       // index of the current stage
  bool stage_started_ = false;    // its actions have run
  long long k_ = 0;               // steps done in it
  double stage_start_ = 0;        // simulated time at its start
  StageReport rep_;               // its report so far
  std::vector<PourState> pours_;
  double next_checkpoint_time_ = 0;
  std::chrono::steady_clock::time_point last_checkpoint_wall_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point stage_t0_ = std::chrono::steady_clock::now();
};

StepsAhead StageRunner::steps_after(std::uint64_t stage) const {
  StepsAhead a;
  for (std::uint64_t k = stage + 1; k < sc_.stages.size(); ++k) {
    const StageEnd& e = sc_.stages[k].end;
    if (e.kind == StageEnd::Kind::Time) a.steps += std::llround(e.time / sc_.time_step);
    else if (e.kind == StageEnd::Kind::Steps) a.steps += e.steps;
    else a.open_ended = true;
  }
  return a;
}

void StageRunner::refresh_skin() {
  if (sc_.skin > 0) {
    sim_.set_skin(sc_.skin);
    return;
  }
  double rmin = 0;
  for (double r : sim_.particles().radius) rmin = rmin == 0 ? r : std::min(rmin, r);
  if (rmin > 0 && (sim_.neighbors().skin() == 0 || 0.4 * rmin < sim_.neighbors().skin())) sim_.set_skin(0.4 * rmin);
}

void StageRunner::sample_probes(const std::string& stage) {
  bool contacts = false;
  if (probes_.empty() || !probes_.any_due(sim_.step_count(), stage, contacts)) return;
  probes_.sample_due(snapshot_of(sim_, contacts), sim_.step_count(), stage);
}

// The wall time of each part (step_times.hpp) and its share of the stages'
// wall time; what no part holds (the loop itself, progress lines, stage
// actions) is "other". After a resume, since the resume.
nlohmann::json time_by_part(const StepTimes& t, const std::vector<StageReport>& stages) {
  double wall = 0;
  for (const StageReport& s : stages) wall += s.wall_seconds;
  const double parts = t.total(), all = std::max(wall, parts);
  nlohmann::json seconds, share;
  for (std::size_t k = 0; k < t.seconds.size(); ++k) {
    seconds[kStepPartNames[k]] = t.seconds[k];
    share[kStepPartNames[k]] = all > 0 ? t.seconds[k] / all : 0.0;
  }
  seconds["other"] = all - parts;
  share["other"] = all > 0 ? (all - parts) / all : 0.0;
  return {{"seconds", seconds}, {"share", share}};
}

// "pairs 41.2 %, walls 12.0 %, ...": the parts of 0.1 % or more, largest first.
std::string time_by_part_line(const nlohmann::json& j) {
  std::vector<std::pair<double, std::string>> parts;
  for (auto it = j["share"].begin(); it != j["share"].end(); ++it)
    if (it.value().get<double>() >= 0.001) parts.emplace_back(it.value().get<double>(), it.key());
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string line;
  for (const auto& [f, name] : parts) line += fmt::format("{}{} {:.1f} %", line.empty() ? "" : ", ", name, 100 * f);
  return line;
}

// The narrow phase's work on the shapes' pairs or walls (the superquadric
// benchmark reports it): calls, contacts found, Newton iterations per call and
// the most in one call, calls that needed the fallback or hit the caps, calls
// solved on the SIMD lanes, wall time.
nlohmann::json narrow_phase(const NarrowPhaseTally& t) {
  const double calls = static_cast<double>(std::max<std::uint64_t>(t.calls, 1));
  return {{"calls", t.calls},
          {"contacts", t.contacts},
          {"iterations_per_call", static_cast<double>(t.iterations) / calls},
          {"max_iterations", t.max_iterations},
          {"fallbacks", t.fallbacks},
          {"unconverged", t.unconverged},
          {"on_lanes", t.on_lanes},
          {"seconds", t.seconds}};
}

void StageRunner::summary(const std::string& status, const std::string& error) {
  nlohmann::json extra = extra_;
  extra["time_by_part"] = time_by_part(sim_.times(), report_.stages);
  // How often the lists were rebuilt, as LAMMPS's "Neighbor list builds":
  // what the neighbour_lists part's time is made of.
  extra["time_by_part"]["list_builds"] = sim_.neighbors().builds();
  if (sim_.shape_pair_tally().calls + sim_.shape_wall_tally().calls > 0)
    extra["narrow_phase"] = {{"pairs", narrow_phase(sim_.shape_pair_tally())},
                             {"walls", narrow_phase(sim_.shape_wall_tally())}};
  if (status == "ok")
    std::fprintf(stderr, "time by part: %s; %llu list builds\n", time_by_part_line(extra["time_by_part"]).c_str(),
                 static_cast<unsigned long long>(sim_.neighbors().builds()));
  // The stage under way, so that `demix analyze` can tell which stage the
  // frames after the last finished one belong to (stages run in order, but a
  // summary that does not say so is not trusted).
  if (status != "ok" && stage_started_ && stage_ < sc_.stages.size())
    extra["current_stage"] = {{"name", sc_.stages[stage_].name}, {"start_time_s", stage_start_}};
  out_.write_summary(sc_.file, status, error, report_.stages, report_.warnings, extra);
}

void StageRunner::start_fresh() {
  sim_ = build_simulation(sc_, report_.warnings);
  sim_.set_threads(opt_.threads);
  for (const auto& w : sc_.warnings) {
    report_.warnings.push_back(w);
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  }
  const TimeStepAdvice adv = advise_time_step(sc_, sim_);
  extra_["rayleigh_time"] = adv.rayleigh_time;
  for (const auto& w : adv.warnings) {
    report_.warnings.push_back(w);
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  }
  refresh_skin();
  sim_.compute_forces();
  out_.open_timeseries(sim_);
  out_.write_timeseries_row(sim_, sc_.stages.front().name);
  out_.write_frame(sim_);
  sample_probes(sc_.stages.front().name);
  next_checkpoint_time_ = sc_.checkpoint.interval;
}

void StageRunner::checkpoint() {
  PartTimer timer(sim_.times(), StepPart::Checkpoints);
  BinaryWriter w;
  sim_.save_state(w);
  w.put_string(rng_.state());
  w.put(stage_);
  w.put(stage_started_);
  w.put(k_);
  w.put(stage_start_);
  w.put_string(rep_.name);
  w.put(rep_.particle_steps);
  const double wall_so_far =
      rep_.wall_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_t0_).count();
  w.put(wall_so_far);
  w.put<std::uint64_t>(pours_.size());
  for (const auto& p : pours_) {
    w.put(p.next_time);
    w.put(p.poured);
    w.put_vector(p.mass_due);
    w.put(p.done);
  }
  w.put<std::uint64_t>(report_.stages.size());
  for (const auto& s : report_.stages) {
    w.put_string(s.name);
    w.put(s.steps);
    w.put(s.sim_time);
    w.put(s.wall_seconds);
    w.put(s.particle_steps);
    w.put_string(s.end_reason);
  }
  w.put<std::uint64_t>(report_.warnings.size());
  for (const auto& s : report_.warnings) w.put_string(s);
  w.put_string(extra_.dump());
  w.put(next_checkpoint_time_);
  guards_.save(w);
  out_.save(w);
  probes_.save(w);
  const std::vector<char>& payload = w.bytes();
  const std::uint64_t sum = fnv1a(payload.data(), payload.size());
  const std::string version = DEMIX_VERSION;
  write_atomically(checkpoint_path(), [&](std::ostream& os) {
    os.write(kMagic, sizeof kMagic);
    os.write(reinterpret_cast<const char*>(&kFormat), sizeof kFormat);
    const std::uint64_t vlen = version.size();
    os.write(reinterpret_cast<const char*>(&vlen), sizeof vlen);
    os.write(version.data(), static_cast<std::streamsize>(vlen));
    os.write(reinterpret_cast<const char*>(&sc_.source_hash), sizeof sc_.source_hash);
    const std::uint64_t n = payload.size();
    os.write(reinterpret_cast<const char*>(&n), sizeof n);
    os.write(payload.data(), static_cast<std::streamsize>(n));
    os.write(reinterpret_cast<const char*>(&sum), sizeof sum);
  });
  last_checkpoint_wall_ = std::chrono::steady_clock::now();
}

void StageRunner::resume() {
  const std::string path = checkpoint_path();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunError(fmt::format("cannot resume: no checkpoint '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  BinaryReader head(data.data(), data.size());
  char magic[8];
  for (char& c : magic) c = head.get<char>();
  if (std::string(magic, 8) != std::string(kMagic, 8))
    throw RunError(fmt::format("'{}' is not a demix checkpoint", path));
  if (head.get<std::uint32_t>() != kFormat) throw RunError(fmt::format("'{}' has an unknown checkpoint format", path));
  const std::string version = head.get_string();
  if (version != DEMIX_VERSION)
    throw RunError(fmt::format("'{}' was written by demix {}, this is demix {}; resume with the same version", path,
                               version, DEMIX_VERSION));
  if (head.get<std::uint64_t>() != sc_.source_hash)
    throw RunError(fmt::format("'{}' belongs to another scenario (the file '{}' changed since the checkpoint); "
                               "resume with the scenario as it was",
                               path, sc_.file));
  const auto n = head.get<std::uint64_t>();
  std::string payload;
  try {
    payload.resize(n);
    for (char& c : payload) c = head.get<char>();
  } catch (const RunError&) {
    throw RunError(fmt::format("'{}' is truncated", path));
  }
  if (head.get<std::uint64_t>() != fnv1a(payload.data(), payload.size()))
    throw RunError(fmt::format("'{}' is corrupt (checksum mismatch)", path));

  sim_ = build_simulation(sc_, report_.warnings);
  sim_.set_threads(opt_.threads);
  report_.warnings.clear();
  BinaryReader r(payload.data(), payload.size());
  sim_.load_state(r);
  rng_.set_state(r.get_string());
  r.get(stage_);
  r.get(stage_started_);
  r.get(k_);
  r.get(stage_start_);
  rep_ = StageReport{};
  rep_.name = r.get_string();
  r.get(rep_.particle_steps);
  r.get(rep_.wall_seconds);
  pours_.resize(r.get<std::uint64_t>());
  for (auto& p : pours_) {
    r.get(p.next_time);
    r.get(p.poured);
    r.get_vector(p.mass_due);
    r.get(p.done);
  }
  report_.stages.resize(r.get<std::uint64_t>());
  for (auto& s : report_.stages) {
    s.name = r.get_string();
    r.get(s.steps);
    r.get(s.sim_time);
    r.get(s.wall_seconds);
    r.get(s.particle_steps);
    s.end_reason = r.get_string();
  }
  report_.warnings.resize(r.get<std::uint64_t>());
  for (auto& s : report_.warnings) s = r.get_string();
  extra_ = nlohmann::json::parse(r.get_string());
  r.get(next_checkpoint_time_);
  guards_.load(r);
  out_.load(r, sim_);
  probes_.load(r);
  if (!r.done()) throw RunError(fmt::format("'{}' has trailing data; it is corrupt", path));
  std::fprintf(stderr, "resumed from %s at t = %.6g s (stage '%s', step %lld)\n", path.c_str(), sim_.time(),
               stage_ < sc_.stages.size() ? sc_.stages[stage_].name.c_str() : "-", k_);
}

void StageRunner::run_stage_actions(const StageConfig& st) {
  for (const StageAction& a : st.actions) {
    if (a.kind == StageAction::Kind::Insert) {
      insert(sim_, a.insert, rng_);
      continue;
    }
    Wall& w = sim_.walls()[sim_.find_wall(a.wall)];
    if (a.kind == StageAction::Kind::RemoveWall) {
      w.active = false;
    } else if (a.kind == StageAction::Kind::AddWall) {
      w.active = true;
    } else {
      // The new motion starts from where the old one left the wall.
      w.bake_pose();
      const Vec3 pivot = w.motion.pivot;
      w.motion = a.motion;
      if (w.motion.type != MotionType::Rotation && w.motion.type != MotionType::Table) w.motion.pivot = pivot;
      w.motion.start_time = sim_.time() + a.motion.start_time;  // a vibration's phase, 0 otherwise
      w.set_pose(pose_at(w.motion, sim_.time(), sim_.motion_tables()));
    }
    sim_.walls_changed();
  }
  refresh_skin();
  sim_.compute_forces();
  pours_.assign(st.pours.size(), PourState{});
  for (std::size_t k = 0; k < st.pours.size(); ++k) pours_[k].mass_due.assign(st.pours[k].insert.components.size(), 0);
  guards_.reset_energy();
}

bool StageRunner::stage_loop(const StageConfig& st) {
  const long long every = frame_every(sc_, st);
  long long target_steps = -1;
  if (st.end.kind == StageEnd::Kind::Time) target_steps = std::llround(st.end.time / sc_.time_step);
  if (st.end.kind == StageEnd::Kind::Steps) target_steps = st.end.steps;
  const bool by_energy = st.end.kind == StageEnd::Kind::KineticEnergyBelow;
  const long long max_steps = by_energy ? std::llround(st.end.max_time / sc_.time_step) : target_steps;
  const long long min_steps = std::llround(st.end.min_time / sc_.time_step);
  const bool energy_input = !st.pours.empty();
  stage_t0_ = std::chrono::steady_clock::now();
  const long long k0 = k_;
  const StepsAhead later = steps_after(stage_);
  for (;;) {
    if (g_stop_signal) return false;
    if (sc_.checkpoint.interval > 0 && sim_.time() >= next_checkpoint_time_ - 1e-12) {
      while (next_checkpoint_time_ <= sim_.time() + 1e-12) next_checkpoint_time_ += sc_.checkpoint.interval;
      checkpoint();
    } else if (sc_.checkpoint.wall_interval > 0 &&
               std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_wall_).count() >
                   sc_.checkpoint.wall_interval) {
      checkpoint();
    }
    if (by_energy) {
      // Never at step 0: freshly inserted particles are at rest.
      if (k_ > 0 && k_ >= min_steps && k_ % 100 == 0 && sim_.kinetic_energy() < st.end.energy) {
        rep_.end_reason = fmt::format("kinetic energy {:.3g} J below {:.3g} J", sim_.kinetic_energy(), st.end.energy);
        return true;
      }
      if (k_ >= max_steps)
        throw RunError(fmt::format("stage '{}': kinetic energy still {:.3g} J after max_time = {:.4g} s "
                                   "(threshold {:.3g} J); raise max_time or the threshold",
                                   st.name, sim_.kinetic_energy(), st.end.max_time, st.end.energy));
    } else if (k_ >= target_steps) {
      rep_.end_reason = st.end.kind == StageEnd::Kind::Time ? "time reached" : "steps reached";
      return true;
    }
    for (std::size_t q = 0; q < st.pours.size(); ++q) {
      const std::size_t before = sim_.particles().size();
      {
        PartTimer timer(sim_.times(), StepPart::Insertion);
        run_pour(sim_, st.pours[q], pours_[q], sim_.time() - stage_start_, rng_, report_.warnings);
      }
      if (sim_.particles().size() != before) {
        refresh_skin();
        // The next half-kick needs the newcomers' forces: their weights
        // (Simulation::weigh_new_spheres), or all forces again for bodies.
        if (!sim_.weigh_new_spheres(before)) sim_.compute_forces();
      }
    }
    const std::size_t lost_before = sim_.lost_particles();
    sim_.step();
    ++k_;
    rep_.particle_steps += static_cast<double>(sim_.particles().size());
    guards_.after_step(sim_, st.name, lost_before, energy_input);
    if (k_ % ts_every_ == 0 || (every > 0 && k_ % every == 0)) {
      PartTimer timer(sim_.times(), StepPart::Output);
      if (k_ % ts_every_ == 0) out_.write_timeseries_row(sim_, st.name);
      if (every > 0 && k_ % every == 0) out_.write_frame(sim_);
    }
    {
      PartTimer timer(sim_.times(), StepPart::Probes);
      sample_probes(st.name);
    }
    if ((k_ & 63) == 0) {
      // The speed of this process in this stage: after a resume, from the resume.
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_t0_).count();
      ProgressState ps;
      ps.stage = st.name;
      ps.stage_index = static_cast<int>(stage_);
      ps.stage_count = static_cast<int>(sc_.stages.size());
      ps.step = sim_.step_count();
      ps.time = sim_.time();
      ps.stage_fraction = !by_energy && max_steps > 0 ? double(k_) / double(max_steps) : -1;
      ps.stage_steps_left = by_energy ? -1 : std::max(0LL, target_steps - k_);
      ps.run_steps_left = std::max(0LL, ps.stage_steps_left) + later.steps;
      ps.run_open_ended = by_energy || later.open_ended;
      ps.steps_per_second = el > 0 ? double(k_ - k0) / el : 0;
      ps.particle_steps_per_second = el + rep_.wall_seconds > 0 ? rep_.particle_steps / (el + rep_.wall_seconds) : 0;
      progress_.update(ps);
    }
  }
}

void StageRunner::finish_stage(const StageConfig& st) {
  progress_.finish_line();
  rep_.name = st.name;
  rep_.steps = k_;
  rep_.sim_time = sim_.time() - stage_start_;
  rep_.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_t0_).count();
  if (k_ % ts_every_ != 0) out_.write_timeseries_row(sim_, st.name);
  const long long every = frame_every(sc_, st);
  if (every == 0 || k_ % every != 0) out_.write_frame(sim_);
  report_.stages.push_back(rep_);
  std::fprintf(stderr, "stage '%s': %lld steps, %.4g s simulated, %.3g s wall, %.3g particle-steps/s (%s)\n",
               rep_.name.c_str(), rep_.steps, rep_.sim_time, rep_.wall_seconds,
               rep_.wall_seconds > 0 ? rep_.particle_steps / rep_.wall_seconds : 0.0, rep_.end_reason.c_str());
  warn_if_emptied(st);
  extra_["particles"] = sim_.particles().size();
  extra_["lost_particles"] = sim_.lost_particles();
  extra_["frames"] = out_.frames();
}

void StageRunner::warn_if_emptied(const StageConfig& st) {
  // A container that encloses nothing (a box with every face open, a
  // one-sided wall facing away) loses its particles without any error. A
  // stage whose actions open or move a wall (a gate, a discharge) may well
  // empty the device, so it is not questioned.
  for (const StageAction& a : st.actions)
    if (a.kind == StageAction::Kind::RemoveWall || a.kind == StageAction::Kind::SetMotion) return;
  const std::size_t before = extra_.value("lost_particles", std::size_t{0});  // at the stage's start
  const std::size_t lost = sim_.lost_particles() - before, had = sim_.particles().size() + lost;
  if (had == 0 || 2 * lost < had) return;
  report_.warnings.push_back(
      fmt::format("stage '{}': {} of {} particles ({:.0f}%) left the domain, and no action of the stage opened or "
                  "moved a wall: if the walls should hold them, check that they enclose the particles (a face left "
                  "open, a one-sided wall facing the wrong way, a wall in the wrong place)",
                  st.name, lost, had, 100.0 * static_cast<double>(lost) / static_cast<double>(had)));
  std::fprintf(stderr, "warning: %s\n", report_.warnings.back().c_str());
}

RunReport StageRunner::run() {
  extra_["threads"] = opt_.threads;
  extra_["time_step"] = sc_.time_step;
  ts_every_ = sc_.output.timeseries_interval > 0
                  ? std::max(1LL, std::llround(sc_.output.timeseries_interval / sc_.time_step))
                  : 100;
  g_stop_signal = 0;
  auto old_int = std::signal(SIGINT, on_stop_signal);
  auto old_term = std::signal(SIGTERM, on_stop_signal);
  struct Restore {
    decltype(old_int) a, b;
    ~Restore() {
      std::signal(SIGINT, a);
      std::signal(SIGTERM, b);
    }
  } restore{old_int, old_term};
  try {
    if (opt_.resume) {
      resume();
    } else {
      ready_ = true;  // a fresh run's summary says why it failed, even while it builds
      start_fresh();
    }
    ready_ = true;
    for (; stage_ < sc_.stages.size(); ++stage_) {
      const StageConfig& st = sc_.stages[stage_];
      if (!stage_started_) {
        k_ = 0;
        stage_start_ = sim_.time();
        rep_ = StageReport{};
        rep_.name = st.name;
        run_stage_actions(st);
        stage_started_ = true;
        summary("running", "");
      }
      if (!stage_loop(st)) {
        progress_.finish_line();
        checkpoint();
        summary("interrupted", fmt::format("stopped by signal {} at t = {:.6g} s; resume with --resume {}",
                                           int(g_stop_signal), sim_.time(), opt_.out_dir));
        throw Interrupted(fmt::format("interrupted by signal {}; checkpoint written to {}", int(g_stop_signal),
                                      checkpoint_path()));
      }
      finish_stage(st);
      stage_started_ = false;
      summary("running", "");
    }
    probes_.finish();
    out_.write_final_state(sim_);
    summary("ok", "");
  } catch (const Interrupted&) {
    throw;
  } catch (const OutputError& e) {
    if (!ready_) throw;
    // The state is sound, only the disk is not: leave a checkpoint if it fits.
    try {
      if (stage_started_) checkpoint();
    } catch (const std::exception&) {
    }
    try {
      summary("failed", e.what());
    } catch (const std::exception&) {
    }
    throw;
  } catch (const std::exception& e) {
    if (!ready_) throw;
    summary("failed", e.what());
    throw;
  }
  return report_;
}

}  // namespace

RunReport run_scenario(const Scenario& sc, const RunOptions& opt) {
  // Before anything is written: the runner's members create folders.
  if (opt.resume) {
    if (check_resumable(opt.out_dir) == ResumeCheck::Finished)
      throw AlreadyFinished(fmt::format("the run in '{}' is finished (its summary.json says \"ok\"); nothing to "
                                        "resume. To run it again: demix run {} --out {} --overwrite",
                                        opt.out_dir, sc.file, opt.out_dir));
  } else {
    prepare_new_run_folder(opt.out_dir, opt.overwrite);
  }
  StageRunner runner(sc, opt);
  return runner.run();
}

}  // namespace demix
