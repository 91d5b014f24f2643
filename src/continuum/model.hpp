#pragma once
// A continuum model file (docs/continuum.md): species, grid, bulk flow,
// segregation and diffusion, initial state, inflow and what to write. Parsed
// with the scenario reader, so every error names file:line:column and key.
// `run_model` builds the grid, the flow and the solver and advances it,
// recording the fields, the discharged stream and the annuli asked for.
#include <optional>
#include <string>
#include <vector>

#include "continuum/field_file.hpp"
#include "continuum/flow.hpp"
#include "continuum/solver.hpp"
#include "core/error.hpp"

namespace demix::continuum {

enum class FlowType { None, Uniform, Chute, NeddermanTuzun, Field };

struct FlowConfig {
  FlowType type = FlowType::None;
  double ux = 0, uz = 0;                   // uniform (m/s)
  ChuteProfile profile = ChuteProfile::Uniform;
  double surface_velocity = 0, base_velocity = 0;  // chute (m/s)
  SiloShape silo;                          // nedderman_tuzun
  double B = 0;                            // nedderman_tuzun kinematic length (m)
  double rate = 0;                         // nedderman_tuzun volume rate of space (m^3/s)
  std::string field_file;                  // field
  int window = -1;
  double min_solid_fraction = 0.1;         // field: cells with less are outside the bed
  double shear_rate = 0;                   // none, uniform: a uniform shear rate (1/s)
  std::vector<double> scale_time, scale_value;
  std::vector<double> discharge_time, discharge_rate;  // kg/s held at the outlet
  bool across_flow = false;                // segregate across the local flow instead of along `up`
};

struct Layer {
  double top = 0;                  // m: the layer reaches up to here
  std::vector<double> fractions;   // concentrations
  double solid_fraction = -1;      // < 0: the [initial] table's
};

struct InitialConfig {
  std::vector<double> fractions;   // uniform concentrations
  double solid_fraction = 1;       // uniform (ignored with a field flow: the field's)
  std::vector<Layer> layers;       // from the bottom up
  std::string field_file;          // a coarse_grain file: its solid fraction and fractions
  int window = -1;
};

struct AnnuliConfig {
  double cx = 0, cz = 0, thickness = 0.002, r_max = 0;
};

struct ModelConfig {
  std::string file;
  std::vector<std::string> species;
  std::vector<double> densities;   // kg/m^3 (discharged masses); empty: 1
  Grid grid;
  bool grid_given = false;
  FlowConfig flow;
  Transport transport;
  SolverOptions options;
  InitialConfig initial;
  std::vector<double> inflow;      // partial volume fractions; empty: nothing enters
  double end_time = 0;
  std::vector<double> output_times;
  std::optional<AnnuliConfig> annuli;
  double discharge_interval = 0;   // s between rows of discharge.csv (0: end_time / 200)
  // Places for errors found when the model is built (a field that does not fit).
  SourcePlace place_of_flow, place_of_initial;
  int species_index(const std::string& name) const;
};

ModelConfig load_model(const std::string& path);
ModelConfig parse_model(const std::string& text, const std::string& file);

// What a run records.
struct FieldSnapshot {
  double time = 0;
  std::vector<double> solid_fraction;
  std::vector<std::vector<double>> fraction;  // per species
};
struct DischargeRow {
  double time = 0;
  std::vector<double> volume;  // discharged solid volume per species, cumulative (m^3)
};
struct AnnulusRow {
  double time = 0, r_inner = 0, r_outer = 0;
  std::vector<double> share;   // per species: share of the solid volume in the annulus
};
struct ModelRun {
  Grid grid;
  std::vector<FieldSnapshot> fields;
  std::vector<DischargeRow> discharge;
  std::vector<AnnulusRow> annuli;
  std::vector<double> initial_volume, final_volume, outflow, inflowed;
  double min_fraction = 1, max_fraction = 0, max_sum_error = 0;
  double flow_residual = 0;    // projected field flows: divergence left
  std::int64_t steps = 0;
  double wall_seconds = 0;
};

// `extra_times`: instants (s) at which annuli and fields are also recorded.
ModelRun run_model(const ModelConfig& m, const std::vector<double>& extra_times = {});

// The share of the solid volume of each species in annuli about (cx, cz),
// from cell contents split over the annuli by 8 x 8 sub-points per cell.
std::vector<AnnulusRow> model_annuli(const Grid& g, const std::vector<std::vector<double>>& phi, const AnnuliConfig& a,
                                     double time);

// Output files of a run into `dir` (fields.csv, discharge.csv, annuli.csv, summary.json).
void write_model_run(const ModelConfig& m, const ModelRun& r, const std::string& dir);

}  // namespace demix::continuum
