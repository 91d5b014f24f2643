#pragma once
// Bounded nonlinear least squares by Levenberg-Marquardt (Marquardt 1963,
// with Fletcher's diagonal scaling), the Jacobian by forward differences:
// for fits whose every evaluation is a solve of the continuum model.
// Standard errors from the covariance s^2 (J^T J)^-1 at the solution,
// s^2 = RSS / (n - p) (the usual asymptotic estimate; it assumes
// independent residuals of equal spread).
#include <functional>
#include <string>
#include <vector>

namespace demix::continuum {

struct LeastSquaresOptions {
  int max_iterations = 40;
  double tolerance = 1e-8;      // stop when RSS falls by less than this fraction and no parameter moves by 1e-4 of itself
  double relative_step = 1e-4;  // forward-difference step, relative to max(|p|, scale)
  // Called after every accepted step: iteration, RSS, parameters.
  std::function<void(int, double, const std::vector<double>&)> on_step;
};

struct LeastSquaresResult {
  std::vector<double> parameters, standard_errors;
  std::vector<std::vector<double>> correlation;
  std::vector<double> residuals;
  double rss = 0;
  int iterations = 0, evaluations = 0;
  bool converged = false;
  std::vector<bool> at_bound;
  std::string message;
};

// `residuals(p)` returns model - data at every point (the same count each
// call). `scale`: a typical size of each parameter (steps are relative to it
// near zero). Parameters stay within [lower, upper].
LeastSquaresResult levenberg_marquardt(const std::function<std::vector<double>(const std::vector<double>&)>& residuals,
                                       std::vector<double> start, const std::vector<double>& lower,
                                       const std::vector<double>& upper, const std::vector<double>& scale,
                                       const LeastSquaresOptions& options = {});

}  // namespace demix::continuum
