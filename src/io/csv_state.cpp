#include "io/csv_state.hpp"

#include <charconv>
#include <cmath>
#include <set>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "fmt/format.h"

namespace demix {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  return out;
}

}  // namespace

std::size_t read_particles_csv(const std::string& path, const std::map<std::int64_t, int>& species_of_type,
                               Simulation& sim) {
  std::ifstream in(path);
  if (!in) throw InputError({path, 0, 0, ""}, "cannot open the particle CSV file");
  std::string line;
  int lineno = 0;
  if (!std::getline(in, line)) throw InputError({path, 1, 1, ""}, "empty file; expected a header line");
  ++lineno;
  const std::vector<std::string> header = split(line);
  std::map<std::string, int> col;
  for (int k = 0; k < static_cast<int>(header.size()); ++k) col[header[k]] = k;
  for (const char* need : {"id", "type", "radius", "density", "x", "y", "z"})
    if (!col.count(need))
      throw InputError({path, 1, 1, need},
                       fmt::format("header lacks column '{}'; required: id,type,radius,density,x,y,z", need));
  const int nv = int(col.count("vx")) + int(col.count("vy")) + int(col.count("vz"));
  if (nv != 0 && nv != 3)
    throw InputError({path, 1, 1, "vx"}, "give all three velocity columns vx,vy,vz or none");
  const bool has_v = nv == 3;
  std::size_t n = 0;
  std::set<std::int64_t> ids;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      throw InputError({path, lineno, 1, ""},
                       fmt::format("has {} fields, the header has {}", cells.size(), header.size()));
    auto num = [&](const char* name) {
      const std::string& s = cells[col[name]];
      double v = 0;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        throw InputError({path, lineno, col[name] + 1, name}, fmt::format("\"{}\" is not a number", s));
      if (!std::isfinite(v))
        throw InputError({path, lineno, col[name] + 1, name}, fmt::format("\"{}\" is not a finite number", s));
      return v;
    };
    // Integer columns: whole numbers within the 64-bit range, checked before any cast.
    auto integer = [&](const char* name) {
      const double v = num(name);
      if (!(v >= -0x1p63 && v < 0x1p63) || std::trunc(v) != v)
        throw InputError({path, lineno, col[name] + 1, name},
                         fmt::format("\"{}\" is not an integer", cells[col[name]]));
      return static_cast<std::int64_t>(v);
    };
    const std::int64_t t = integer("type");
    auto it = species_of_type.find(t);
    if (it == species_of_type.end())
      throw InputError({path, lineno, col["type"] + 1, "type"},
                       fmt::format("type {} has no species; map it in [initial] species = {{ {} = \"...\" }}",
                                   cells[col["type"]], cells[col["type"]]));
    const double r = num("radius"), rho = num("density");
    if (!(r > 0)) throw InputError({path, lineno, col["radius"] + 1, "radius"}, fmt::format("must be positive, found {}", r));
    if (!(rho > 0)) throw InputError({path, lineno, col["density"] + 1, "density"}, fmt::format("must be positive, found {}", rho));
    const Vec3 x{num("x"), num("y"), num("z")};
    const Vec3 v = has_v ? Vec3{num("vx"), num("vy"), num("vz")} : Vec3{};
    const std::int64_t pid = integer("id");
    if (pid < 0) throw InputError({path, lineno, col["id"] + 1, "id"}, fmt::format("must be zero or positive, found {}", pid));
    if (!ids.insert(pid).second)
      throw InputError({path, lineno, col["id"] + 1, "id"}, fmt::format("id {} appears twice; ids must be unique", pid));
    sim.add_particle(it->second, r, x, v, rho, pid);
    ++n;
  }
  return n;
}

}  // namespace demix
