#pragma once
// A fit file (docs/continuum.md): which model, which of its parameters to
// fit, to what data, and which other cases to predict with the fitted
// values. `run_fit` fits by least squares (least_squares.hpp), each
// evaluation one solve of the model, and writes the fitted values with their
// standard errors, the goodness of fit, the solve count and time, and the
// predictions against their data.
#include <functional>
#include <string>
#include <vector>

#include "continuum/least_squares.hpp"
#include "continuum/model.hpp"
#include "continuum/observables.hpp"

namespace demix::continuum {

enum class ParameterKind { Velocity, ShearCoefficient, Diffusion, DiffusionShear, NeddermanTuzunB };

struct FitParameter {
  ParameterKind kind = ParameterKind::Diffusion;
  std::string name;                      // as written
  std::string rising, sinking;           // velocity, shear_coefficient: the pair
  double start = 0, lower = 0, upper = 1e300;
  SourcePlace place;                     // of its table, for errors
  std::string label() const;             // "shear_coefficient[large/small]"
  std::string unit() const;
};

struct Prediction {
  std::string name;
  ModelConfig model;
  DataSet data;
};

struct FitConfig {
  std::string file;
  ModelConfig model;
  std::vector<FitParameter> parameters;
  DataSet data;
  LeastSquaresOptions options;
  std::vector<Prediction> predictions;
};

FitConfig load_fit(const std::string& path);

// The model's current value of a parameter, and setting it; InputError (at
// the parameter's place) when the model has no such pair or flow.
double parameter_value(const ModelConfig& m, const FitParameter& p);
void set_parameter(ModelConfig& m, const FitParameter& p, double v);

// Goodness of a comparison of model values with data.
struct Agreement {
  int points = 0;
  double rss = 0, rms = 0, max_abs = 0, bias = 0, r_squared = 0;
};
Agreement agreement(const std::vector<double>& data, const std::vector<double>& model);

struct FitReport {
  LeastSquaresResult result;
  Agreement fit;
  std::vector<Agreement> predictions;
  int solves = 0;
  double wall_seconds = 0;
};

// Fits, writes into `out_dir` (fit.json, points.csv, fit/ and predict_NAME/
// with each run's files), and returns the report. `progress`, when given, is
// called after every accepted step (iteration, RMS residual, parameters).
FitReport run_fit(const FitConfig& f, const std::string& out_dir,
                  const std::function<void(int, double, const std::vector<double>&)>& progress = {});

}  // namespace demix::continuum
