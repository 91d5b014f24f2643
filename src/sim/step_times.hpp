#pragma once
// Where a run's wall time goes, part by part of the step and of the run
// around it, as LAMMPS prints its breakdown at the end of a run: the parts
// that take a clock reading at their start and end add the time between to
// their slot. Two readings of the steady clock cost tens of nanoseconds, so
// a step of even a few hundred particles loses well under a percent to them.
// Nothing here feeds the physics: same bits with or without.
#include <array>
#include <chrono>
#include <cstddef>

namespace demix {

enum class StepPart : int {
  Integration,        // the spheres' half-steps (the second with the analytic walls when no mesh follows)
  Bodies,             // the rigid bodies' half-steps and their force sums
  Removal,            // particles that left the domain, taken out
  Lists,              // neighbour and wall-candidate lists rebuilt
  Pairs,              // sphere pairs (also a clump's spheres and superquadrics' bounding spheres)
  ShapePairs,         // superquadric pairs' narrow phase and forces
  Walls,              // analytic walls
  MeshWalls,          // triangle-mesh walls
  ShapeWalls,         // superquadrics against walls
  Insertion,          // pours and insertions during a stage
  Probes,             // the measuring probes
  Output,             // frames and time series
  Checkpoints,        // checkpoints written
  Count
};

inline constexpr const char* kStepPartNames[] = {"integration", "bodies", "removal", "neighbour_lists",
                                                  "pairs", "superquadric_pairs", "walls", "mesh_walls",
                                                  "superquadric_walls", "insertion", "probes", "output",
                                                  "checkpoints"};
static_assert(std::size(kStepPartNames) == static_cast<std::size_t>(StepPart::Count));

struct StepTimes {
  using Clock = std::chrono::steady_clock;
  std::array<double, static_cast<std::size_t>(StepPart::Count)> seconds{};

  void add(StepPart part, Clock::time_point since) {
    seconds[static_cast<std::size_t>(part)] += std::chrono::duration<double>(Clock::now() - since).count();
  }
  double total() const {
    double t = 0;
    for (double s : seconds) t += s;
    return t;
  }
};

// Adds the time from its construction to its end to one part.
class PartTimer {
 public:
  PartTimer(StepTimes& times, StepPart part) : times_(times), part_(part), start_(StepTimes::Clock::now()) {}
  ~PartTimer() { times_.add(part_, start_); }
  PartTimer(const PartTimer&) = delete;
  PartTimer& operator=(const PartTimer&) = delete;

 private:
  StepTimes& times_;
  StepPart part_;
  StepTimes::Clock::time_point start_;
};

}  // namespace demix
