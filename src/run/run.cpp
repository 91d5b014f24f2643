#include "run/run.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "fmt/format.h"
#include "io/csv_state.hpp"
#include "io/progress.hpp"

namespace demix {
namespace {

// The particle with the shortest Rayleigh time, among those present (with
// their own densities, which a CSV may set) and those the stages will insert.
struct Critical {
  double time = 0, radius = 0;
  int species = -1;
};
Critical shortest_rayleigh(const Scenario& sc, const Simulation& sim) {
  Critical c;
  auto take = [&](double radius, double density, int s) {
    if (!(radius > 0) || !(density > 0)) return;
    Species sp = sc.materials.species(s);
    sp.density = density;
    const double t = rayleigh_time(radius, sp);
    if (c.species < 0 || t < c.time) c = {t, radius, s};
  };
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    take(p.radius[i], p.mass[i] / (4.0 / 3.0 * 3.14159265358979323846 * std::pow(p.radius[i], 3)), p.species[i]);
  for (const auto& st : sc.stages) {
    for (const auto& a : st.actions)
      if (a.kind == StageAction::Kind::Insert)
        for (const auto& m : a.insert.components)
          take(m.size.smallest() / 2, sc.materials.species(m.species).density, m.species);
    for (const auto& po : st.pours)
      for (const auto& m : po.insert.components)
        take(m.size.smallest() / 2, sc.materials.species(m.species).density, m.species);
  }
  return c;
}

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

}  // namespace

Simulation build_simulation(const Scenario& sc, std::vector<std::string>& warnings) {
  Simulation sim;
  sim.materials() = sc.materials;
  sim.materials().finalize();
  sim.set_time_step(sc.time_step);
  sim.set_gravity(sc.gravity);
  sim.set_domain(sc.domain);
  for (const Wall& w : sc.walls) sim.add_wall(w);
  if (sc.initial) {
    const std::size_t n = read_particles_csv(sc.initial->csv_path, sc.initial->species_of_type, sim);
    if (n == 0) warnings.push_back(fmt::format("initial state '{}' holds no particles", sc.initial->csv_path));
  }
  (void)warnings;
  return sim;
}

TimeStepAdvice advise_time_step(const Scenario& sc, const Simulation& sim) {
  TimeStepAdvice a;
  const Critical c = shortest_rayleigh(sc, sim);
  if (c.species < 0) return a;
  a.rayleigh_time = c.time;
  a.fraction = sc.time_step / a.rayleigh_time;
  if (a.fraction > kSafeRayleighFraction)
    a.warnings.push_back(fmt::format(
        "time_step {:.3g} s is {:.0f}% of the Rayleigh time {:.3g} s of the smallest particle (radius {:.3g} m, "
        "species \"{}\"); above {:.0f}% contacts may be unresolved: a step of {:.3g} s or less is suggested",
        sc.time_step, 100 * a.fraction, a.rayleigh_time, c.radius, sc.materials.species(c.species).name,
        100 * kSafeRayleighFraction, kSafeRayleighFraction * a.rayleigh_time));
  return a;
}

RunReport run_scenario(const Scenario& sc, const RunOptions& opt) {
  RunReport report;
  RunOutput out(opt.out_dir, sc.output.vtk);
  nlohmann::json extra;
  extra["threads"] = opt.threads;
  auto summary = [&](const std::string& status, const std::string& error) {
    out.write_summary(sc.file, status, error, report.stages, report.warnings, extra);
  };
  try {
    Simulation sim = build_simulation(sc, report.warnings);
    sim.set_threads(opt.threads);
    const TimeStepAdvice adv = advise_time_step(sc, sim);
    extra["time_step"] = sc.time_step;
    extra["rayleigh_time"] = adv.rayleigh_time;
    for (const auto& w : adv.warnings) {
      report.warnings.push_back(w);
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
    Rng rng(sc.seed);
    const bool user_skin = sc.skin > 0;
    auto refresh_skin = [&] {
      if (user_skin) {
        sim.set_skin(sc.skin);
        return;
      }
      double rmin = 0;
      for (double r : sim.particles().radius) rmin = rmin == 0 ? r : std::min(rmin, r);
      if (rmin > 0 && (sim.neighbors().skin() == 0 || 0.4 * rmin < sim.neighbors().skin())) sim.set_skin(0.4 * rmin);
    };
    refresh_skin();
    sim.compute_forces();
    out.open_timeseries(sim);
    Progress progress(opt.progress);
    const long long ts_every =
        sc.output.timeseries_interval > 0 ? std::max(1LL, std::llround(sc.output.timeseries_interval / sc.time_step))
                                          : 100;
    out.write_timeseries_row(sim, sc.stages.front().name);
    out.write_frame(sim);

    for (std::size_t si = 0; si < sc.stages.size(); ++si) {
      const StageConfig& st = sc.stages[si];
      StageReport rep;
      rep.name = st.name;
      const auto t0 = std::chrono::steady_clock::now();
      const double stage_start = sim.time();
      for (const StageAction& a : st.actions) {
        if (a.kind == StageAction::Kind::Insert) {
          insert(sim, a.insert, rng);
        } else {
          Wall& w = sim.walls()[sim.find_wall(a.wall)];
          if (a.kind == StageAction::Kind::RemoveWall) {
            w.active = false;
          } else if (a.kind == StageAction::Kind::AddWall) {
            w.active = true;
          } else {
            // The new motion starts from where the old one left the wall.
            w.bake_pose();
            const Vec3 pivot = w.motion.pivot;
            w.motion = a.motion;
            if (w.motion.type != MotionType::Rotation) w.motion.pivot = pivot;
            w.motion.start_time = sim.time();
            w.pose = pose_at(w.motion, sim.time());
          }
          sim.walls_changed();
        }
      }
      refresh_skin();
      sim.compute_forces();
      std::vector<PourState> pours(st.pours.size());
      for (std::size_t k = 0; k < st.pours.size(); ++k) pours[k].mass_due.assign(st.pours[k].insert.components.size(), 0);

      const double frame_dt = st.frame_interval ? *st.frame_interval : sc.output.frame_interval;
      const long long frame_every = frame_dt > 0 ? std::max(1LL, std::llround(frame_dt / sc.time_step)) : 0;
      long long target_steps = -1;
      if (st.end.kind == StageEnd::Kind::Time) target_steps = std::llround(st.end.time / sc.time_step);
      if (st.end.kind == StageEnd::Kind::Steps) target_steps = st.end.steps;
      const long long max_steps =
          st.end.kind == StageEnd::Kind::KineticEnergyBelow ? std::llround(st.end.max_time / sc.time_step) : target_steps;
      const long long min_steps = std::llround(st.end.min_time / sc.time_step);
      long long k = 0;
      for (;;) {
        if (st.end.kind == StageEnd::Kind::KineticEnergyBelow) {
          // Never at step 0: freshly inserted particles are at rest.
          if (k > 0 && k >= min_steps && k % 100 == 0 && sim.kinetic_energy() < st.end.energy) {
            rep.end_reason = fmt::format("kinetic energy {:.3g} J below {:.3g} J", sim.kinetic_energy(), st.end.energy);
            break;
          }
          if (k >= max_steps)
            throw RunError(fmt::format("stage '{}': kinetic energy still {:.3g} J after max_time = {:.4g} s "
                                       "(threshold {:.3g} J); raise max_time or the threshold",
                                       st.name, sim.kinetic_energy(), st.end.max_time, st.end.energy));
        } else if (k >= target_steps) {
          rep.end_reason = st.end.kind == StageEnd::Kind::Time ? "time reached" : "steps reached";
          break;
        }
        for (std::size_t q = 0; q < st.pours.size(); ++q) {
          const std::size_t before = sim.particles().size();
          run_pour(sim, st.pours[q], pours[q], sim.time() - stage_start, rng, report.warnings);
          if (sim.particles().size() != before) {
            refresh_skin();
            sim.compute_forces();
          }
        }
        sim.step();
        ++k;
        rep.particle_steps += static_cast<double>(sim.particles().size());
        if (k % ts_every == 0) out.write_timeseries_row(sim, st.name);
        if (frame_every > 0 && k % frame_every == 0) out.write_frame(sim);
        if ((k & 63) == 0) {
          if (!std::isfinite(sim.kinetic_energy()))
            throw RunError(fmt::format("stage '{}': non-finite particle state at step {} (t = {:.6g} s); the time "
                                       "step is probably too large for the stiffness",
                                       st.name, sim.step_count(), sim.time()));
          const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const double frac = max_steps > 0 ? double(k) / double(max_steps) : -1;
          progress.update(st.name, static_cast<int>(si), static_cast<int>(sc.stages.size()), sim.step_count(),
                          sim.time(), st.end.kind == StageEnd::Kind::KineticEnergyBelow ? -1 : frac,
                          el > 0 ? double(k) / el : 0, el > 0 ? rep.particle_steps / el : 0);
        }
      }
      progress.finish_line();
      rep.steps = k;
      rep.sim_time = sim.time() - stage_start;
      rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (k % ts_every != 0) out.write_timeseries_row(sim, st.name);
      if (frame_every == 0 || k % frame_every != 0) out.write_frame(sim);
      report.stages.push_back(rep);
      std::fprintf(stderr, "stage '%s': %lld steps, %.4g s simulated, %.3g s wall, %.3g particle-steps/s (%s)\n",
                   rep.name.c_str(), rep.steps, rep.sim_time, rep.wall_seconds,
                   rep.wall_seconds > 0 ? rep.particle_steps / rep.wall_seconds : 0.0, rep.end_reason.c_str());
      extra["particles"] = sim.particles().size();
      extra["lost_particles"] = sim.lost_particles();
      extra["frames"] = out.frames();
      summary("running", "");
    }
    out.write_final_state(sim);
    summary("ok", "");
  } catch (const std::exception& e) {
    summary("failed", e.what());
    throw;
  }
  return report;
}

}  // namespace demix
