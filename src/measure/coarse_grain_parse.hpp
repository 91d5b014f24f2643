#pragma once
// Reading a `coarse_grain` probe's keys (docs/measures.md).
#include "measure/coarse_grain.hpp"
#include "scenario/toml_reader.hpp"

namespace demix {

// `species`: how many species the scenario has (all count in the solid fraction).
CoarseGrainSpec parse_coarse_grain(const TomlReader& t, int species);

}  // namespace demix
