#pragma once
// Internal to the scenario parser: one function per part of a scenario file.
#include "scenario/scenario.hpp"
#include "scenario/toml_reader.hpp"

namespace demix::parse {

int species_ref(const TomlReader& t, const std::string& key, const MaterialTable& m);
Motion motion(const TomlReader& t, Vec3 default_pivot);
Wall wall(const TomlReader& t, const MaterialTable& m, std::vector<std::string>& warnings);
Region region(const TomlReader& t);
SizeDistribution size(const TomlReader& t);
InsertSpec insert(const TomlReader& t, const MaterialTable& m, const std::string& default_name);
StageConfig stage(const TomlReader& t, const Scenario& s);

}  // namespace demix::parse
