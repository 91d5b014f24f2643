#pragma once
#include <cstddef>

namespace demix {

// What the force parts counted in the last step.
struct StepStats {
  std::size_t particle_contacts = 0;
  std::size_t wall_contacts = 0;
  double max_overlap_ratio = 0;  // largest overlap / smaller radius this step
  // Wall time of the wall part's mesh and superquadric loops this step (step_times.hpp).
  double mesh_wall_seconds = 0, shape_wall_seconds = 0;
};

}  // namespace demix
