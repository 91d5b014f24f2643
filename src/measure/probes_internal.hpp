#pragma once
// The probe factories of each family of measures (probe.cpp dispatches).
#include <memory>

#include "measure/probe.hpp"

namespace demix {

std::unique_ptr<Probe> make_segregation_probe(const ProbeSpec& spec, const std::string& dir);
std::unique_ptr<Probe> make_contact_probe(const ProbeSpec& spec, const std::string& dir);
std::unique_ptr<Probe> make_flow_probe(const ProbeSpec& spec, const std::string& dir);
std::unique_ptr<Probe> make_count_probe(const ProbeSpec& spec, const std::string& dir);  // probes_count.cpp
std::unique_ptr<Probe> make_coarse_grain_probe(const ProbeSpec& spec, const std::string& dir);

}  // namespace demix
