#pragma once
// Steepest-ascent (path of steepest ascent) analysis of a calibration climb (paper section 3.1.2,
// eqs 20-22 and 25-26): the index is fitted against the step order x, the optimum step is the fit's
// maximum on [1, m], and the parameter set at that step follows from eq 22, A_x = (x - 1) A + A_1,
// with the step A = (A_m - A_1) / (m - 1) (eq 21).
//
// The paper says it takes the optimum from "the quadratic fitting parabola" but prints cubic fits;
// both are computed here (a refit of Table 5: quadratics peak at 6.47 (R_C) and 6.22 (R_L), cubics at
// 6.26 and 6.52; the mean step is about 6.35-6.39 either way). The reported optimum uses the quadratic, as
// the paper's text does, unless told otherwise.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace plantdem::analysis {

/// Least-squares polynomial fit; coefficients from the constant term up (c0 + c1 x + ...).
struct PolyFit {
  Eigen::VectorXd coeffs;
  double r_squared = 0.0;  ///< coefficient of determination
  double eval(double x) const;
  /// Position of the maximum on [lo, hi] (interior stationary point or an end).
  double argmax(double lo, double hi) const;
};
PolyFit polyfit(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int degree);

/// One row of a climb: the step order, the parameter values and the measured indices.
struct ClimbRow {
  double step = 0.0;
  std::vector<double> params;  ///< one value per parameter, SI
  std::vector<double> indices; ///< one value per index (e.g. R_C, R_L)
};

struct IndexFit {
  std::string name;
  PolyFit quadratic, cubic;
  double quadratic_optimum = 0.0;  ///< step order of the quadratic's maximum on [1, m]
  double cubic_optimum = 0.0;
};

enum class FitDegree { quadratic = 2, cubic = 3 };

struct ClimbAnalysis {
  std::vector<IndexFit> fits;
  FitDegree used = FitDegree::quadratic;
  double optimum_step = 0.0;           ///< mean of the chosen fits' optima (the paper's x = (x1+x2)/2)
  std::vector<double> optimum_params;  ///< eq 22 at optimum_step
  std::vector<double> optimum_indices; ///< each chosen fit evaluated at optimum_step
};

/// Rows must have steps 1..m in order with a constant parameter increment (eq 20); throws InputError
/// naming `source` and the row otherwise.
ClimbAnalysis analyse_climb(const std::vector<ClimbRow>& rows, const std::vector<std::string>& index_names,
                            FitDegree degree, const std::string& source);

/// eq 22: parameters at a (fractional) step x of a climb from A_1 (first row) to A_m (last row).
std::vector<double> params_at_step(const std::vector<ClimbRow>& rows, double x);

}  // namespace plantdem::analysis
