#pragma once
// What a fit compares: measured values (DEM output, or any CSV) and the same
// quantity from a model run.
//   annuli     the share of a species' volume in annuli about a drum's axis
//              (an `annuli` probe's CSV, averaged over a window of its times)
//              against the model's annuli about the same axis (study 002);
//   profile    a species' concentration against height (a CSV with z_m and
//              one column per species) against the model's rows;
//   discharge  a species' share of the discharged mass in bins of the
//              discharged mass (a `discharge` probe's CSV) against the
//              model's discharged stream (study 001).
#include <string>
#include <vector>

#include "continuum/model.hpp"
#include "scenario/toml_reader.hpp"

namespace demix::continuum {

enum class ObservableKind { Annuli, Profile, Discharge };

struct DataSet {
  ObservableKind kind = ObservableKind::Profile;
  std::string file;
  std::vector<std::string> species;    // compared species (model names; data columns carry the same)
  double time_lo = 0, time_hi = 1e300; // annuli: data rows averaged over these times (s)
  double model_time = -1;              // annuli, profile: the model's instant (< 0: its end)
  double r_lo = 0, r_hi = 1e300;       // annuli: inner radii compared
  int bins = 10;                       // discharge: bins of the discharged mass
  // Loaded points: x (annulus mid radius, height, or bin's mid mass), the
  // species index into `species`, the value and, where the data give it, a spread.
  std::vector<double> x, value, spread;
  std::vector<int> which;
  std::vector<double> edges;           // discharge: bin edges (kg)
  std::string x_name;                  // "r_m", "z_m", "discharged_mass_kg"
  std::string kind_name() const;
};

// Reads [fit.data] or a prediction's `data` table; relative paths beside `base_file`.
DataSet read_data(const TomlReader& t, const std::string& base_file);
// The model's values at the data's points, in the data's order.
std::vector<double> model_values(const DataSet& d, const ModelConfig& m, const ModelRun& r);
// Instants a run must record for this data set.
std::vector<double> times_needed(const DataSet& d, const ModelConfig& m);

}  // namespace demix::continuum
