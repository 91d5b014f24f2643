#pragma once
// A Snapshot of a running simulation (contacts by the contact census).
#include "measure/snapshot.hpp"
#include "sim/simulation.hpp"

namespace demix {

Snapshot snapshot_of(const Simulation& sim, bool with_contacts);

}  // namespace demix
