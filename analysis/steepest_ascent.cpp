#include "analysis/steepest_ascent.hpp"

#include <Eigen/QR>
#include <cmath>

#include "solver/error.hpp"

namespace plantdem::analysis {

double PolyFit::eval(double x) const {
  double y = 0.0;
  for (Eigen::Index i = coeffs.size() - 1; i >= 0; --i) y = y * x + coeffs[i];
  return y;
}

double PolyFit::argmax(double lo, double hi) const {
  // Candidates: the ends and the real roots of the derivative inside [lo, hi] (degree <= 3 here, so
  // the derivative is at most quadratic and its roots are closed-form).
  std::vector<double> cand = {lo, hi};
  const double c1 = coeffs.size() > 1 ? coeffs[1] : 0.0, c2 = coeffs.size() > 2 ? coeffs[2] : 0.0,
               c3 = coeffs.size() > 3 ? coeffs[3] : 0.0;
  const double a = 3 * c3, b = 2 * c2, c = c1;  // derivative a x^2 + b x + c
  if (std::abs(a) > 1e-300) {
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      cand.push_back((-b + std::sqrt(disc)) / (2 * a));
      cand.push_back((-b - std::sqrt(disc)) / (2 * a));
    }
  } else if (std::abs(b) > 1e-300) {
    cand.push_back(-c / b);
  }
  double best = lo, best_y = -INFINITY;
  for (double x : cand)
    if (x >= lo && x <= hi && eval(x) > best_y) best_y = eval(x), best = x;
  return best;
}

PolyFit polyfit(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int degree) {
  Eigen::MatrixXd V(x.size(), degree + 1);
  for (Eigen::Index i = 0; i < x.size(); ++i)
    for (int k = 0; k <= degree; ++k) V(i, k) = std::pow(x[i], k);
  PolyFit f;
  f.coeffs = V.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd res = y - V * f.coeffs;
  const double ss_tot = (y.array() - y.mean()).square().sum();
  f.r_squared = ss_tot > 0 ? 1.0 - res.squaredNorm() / ss_tot : 1.0;
  return f;
}

std::vector<double> params_at_step(const std::vector<ClimbRow>& rows, double x) {
  const auto& a1 = rows.front().params;
  const auto& am = rows.back().params;
  const double m = static_cast<double>(rows.size());
  std::vector<double> p(a1.size());
  for (std::size_t k = 0; k < a1.size(); ++k) p[k] = a1[k] + (x - 1.0) * (am[k] - a1[k]) / (m - 1.0);
  return p;
}

ClimbAnalysis analyse_climb(const std::vector<ClimbRow>& rows, const std::vector<std::string>& index_names,
                            FitDegree degree, const std::string& source) {
  if (rows.size() < 5)
    throw InputError(source, "a climb needs at least 5 steps to fit a cubic, got " + std::to_string(rows.size()),
                     "add evaluations");
  const std::size_t m = rows.size();
  for (std::size_t i = 0; i < m; ++i) {
    if (rows[i].step != static_cast<double>(i + 1))
      throw InputError(source, "row " + std::to_string(i + 1) + ": step is " + std::to_string(rows[i].step) +
                                   ", expected " + std::to_string(i + 1),
                       "list the steps 1..m in order");
    // eq 20: every row lies on the straight path from A_1 to A_m (1 % of the step, for printed rounding).
    const auto expect = params_at_step(rows, static_cast<double>(i + 1));
    for (std::size_t k = 0; k < expect.size(); ++k) {
      const double inc = std::abs(rows.back().params[k] - rows.front().params[k]) / static_cast<double>(m - 1);
      if (std::abs(rows[i].params[k] - expect[k]) > 0.01 * inc + 1e-12 * std::abs(expect[k]))
        throw InputError(source, "row " + std::to_string(i + 1) + ": parameter " + std::to_string(k + 1) +
                                     " is off the straight climb from the first row to the last (eq 20)",
                         "give equally spaced parameter sets");
    }
  }
  ClimbAnalysis out;
  out.used = degree;
  Eigen::VectorXd x(static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) x[static_cast<Eigen::Index>(i)] = rows[i].step;
  double sum = 0.0;
  for (std::size_t j = 0; j < index_names.size(); ++j) {
    Eigen::VectorXd y(static_cast<Eigen::Index>(m));
    for (std::size_t i = 0; i < m; ++i) y[static_cast<Eigen::Index>(i)] = rows[i].indices.at(j);
    IndexFit f{index_names[j], polyfit(x, y, 2), polyfit(x, y, 3), 0, 0};
    f.quadratic_optimum = f.quadratic.argmax(1.0, static_cast<double>(m));
    f.cubic_optimum = f.cubic.argmax(1.0, static_cast<double>(m));
    sum += degree == FitDegree::quadratic ? f.quadratic_optimum : f.cubic_optimum;
    out.fits.push_back(std::move(f));
  }
  out.optimum_step = sum / static_cast<double>(index_names.size());
  out.optimum_params = params_at_step(rows, out.optimum_step);
  for (const auto& f : out.fits)
    out.optimum_indices.push_back((degree == FitDegree::quadratic ? f.quadratic : f.cubic).eval(out.optimum_step));
  return out;
}

}  // namespace plantdem::analysis
