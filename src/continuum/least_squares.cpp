#include "continuum/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace demix::continuum {
namespace {

double sum_of_squares(const std::vector<double>& r) {
  double s = 0;
  for (double v : r) s += v * v;
  return s;
}

}  // namespace

LeastSquaresResult levenberg_marquardt(const std::function<std::vector<double>(const std::vector<double>&)>& residuals,
                                       std::vector<double> p, const std::vector<double>& lower,
                                       const std::vector<double>& upper, const std::vector<double>& scale,
                                       const LeastSquaresOptions& o) {
  const int np = static_cast<int>(p.size());
  LeastSquaresResult res;
  auto clamp = [&](std::vector<double>& x) {
    for (int k = 0; k < np; ++k) x[k] = std::clamp(x[k], lower[k], upper[k]);
  };
  clamp(p);
  std::vector<double> r = residuals(p);
  ++res.evaluations;
  const int n = static_cast<int>(r.size());
  if (n < np) {
    res.parameters = p;
    res.message = "fewer data points than parameters";
    return res;
  }
  double rss = sum_of_squares(r);
  auto jacobian = [&](const std::vector<double>& x, const std::vector<double>& rx) {
    Eigen::MatrixXd J(n, np);
    for (int k = 0; k < np; ++k) {
      double h = o.relative_step * std::max(std::fabs(x[k]), scale[k]);
      std::vector<double> y = x;
      if (y[k] + h > upper[k]) h = -h;  // step back from an upper bound
      y[k] += h;
      const std::vector<double> ry = residuals(y);
      ++res.evaluations;
      for (int i = 0; i < n; ++i) J(i, k) = (ry[i] - rx[i]) / h;
    }
    return J;
  };
  double lambda = 1e-3;
  Eigen::MatrixXd J = jacobian(p, r);
  for (res.iterations = 0; res.iterations < o.max_iterations; ++res.iterations) {
    Eigen::Map<const Eigen::VectorXd> rv(r.data(), n);
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * rv;
    bool improved = false;
    double step = 0;
    // Parameters on a bound that the gradient pushes outward stay there this
    // iteration (an active set): the step solves for the others only, which a
    // clamped full step would not.
    std::vector<int> free;
    for (int k = 0; k < np; ++k) {
      const bool held = (p[k] <= lower[k] && g[k] > 0) || (p[k] >= upper[k] && g[k] < 0);
      if (!held) free.push_back(k);
    }
    if (free.empty()) {
      res.converged = true;  // every parameter is held by its bound
      break;
    }
    const int nf = static_cast<int>(free.size());
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::MatrixXd M(nf, nf);
      Eigen::VectorXd gf(nf);
      for (int a = 0; a < nf; ++a) {
        gf[a] = g[free[a]];
        for (int b = 0; b < nf; ++b) M(a, b) = A(free[a], free[b]);
        M(a, a) += lambda * std::max(A(free[a], free[a]), 1e-300);
      }
      const Eigen::VectorXd df = M.ldlt().solve(-gf);
      Eigen::VectorXd d = Eigen::VectorXd::Zero(np);
      for (int a = 0; a < nf; ++a) d[free[a]] = df[a];
      std::vector<double> q = p;
      for (int k = 0; k < np; ++k) q[k] += d[k];
      clamp(q);
      const std::vector<double> rq = residuals(q);
      ++res.evaluations;
      const double rss_q = sum_of_squares(rq);
      if (rss_q < rss) {
        step = 0;
        for (int k = 0; k < np; ++k) step = std::max(step, std::fabs(q[k] - p[k]) / std::max(std::fabs(p[k]), scale[k]));
        const double gain = (rss - rss_q) / std::max(rss, 1e-300);
        p = q;
        r = rq;
        rss = rss_q;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (o.on_step) o.on_step(res.iterations, rss, p);
        if ((gain < o.tolerance && step < 1e-4) || step < 1e-8) res.converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) {
      // No step lowers the sum: p is a minimum to the resolution of the differences.
      res.converged = true;
      break;
    }
    if (res.converged || rss == 0) {
      res.converged = true;
      break;
    }
    J = jacobian(p, r);
  }
  if (!res.converged) res.message = "the iteration limit was reached before the fit converged";
  // Covariance at the solution.
  J = jacobian(p, r);
  const Eigen::MatrixXd A = J.transpose() * J;
  const double s2 = n > np ? rss / (n - np) : 0.0;
  Eigen::MatrixXd cov = A.completeOrthogonalDecomposition().pseudoInverse() * s2;
  res.parameters = p;
  res.residuals = r;
  res.rss = rss;
  res.standard_errors.resize(np);
  res.correlation.assign(np, std::vector<double>(np, 0.0));
  res.at_bound.resize(np);
  for (int k = 0; k < np; ++k) {
    res.standard_errors[k] = std::sqrt(std::max(cov(k, k), 0.0));
    res.at_bound[k] = p[k] <= lower[k] || p[k] >= upper[k];
  }
  for (int a = 0; a < np; ++a)
    for (int b = 0; b < np; ++b) {
      const double d = std::sqrt(std::max(cov(a, a), 0.0) * std::max(cov(b, b), 0.0));
      res.correlation[a][b] = d > 0 ? cov(a, b) / d : (a == b ? 1.0 : 0.0);
    }
  return res;
}

}  // namespace demix::continuum
