#pragma once
// Screening designs for calibration (paper section 2.3.4): the 12-run Plackett-Burman design for up
// to 11 two-level factors, and the analysis of its responses. Columns the factors do not use are
// "dummy" factors whose effects estimate the experimental error (the standard way of judging
// significance in a saturated screening design, as Design-Expert does).
#include <string>
#include <vector>

namespace plantdem::analysis {

/// 12 x 11 matrix of +1/-1: rows are runs, columns factors. Generator row of Plackett and Burman
/// (1946) for N = 12, cyclically shifted for runs 1-11, run 12 all low.
std::vector<std::vector<int>> plackett_burman_12();

struct FactorEffect {
  std::string name;
  double effect = 0.0;        ///< mean response at high minus mean at low
  double t = 0.0;             ///< effect / standard error from the dummy columns
  double p = 1.0;             ///< two-sided p-value, Student t with (dummy count) degrees of freedom
  bool significant = false;   ///< p < alpha
};

/// `names` are the real factors (the first names.size() columns); the remaining columns are dummies.
/// Throws InputError if there are more than 10 factors (at least one dummy is needed for an error
/// estimate) or the response count is not 12.
std::vector<FactorEffect> plackett_burman_effects(const std::vector<std::string>& names,
                                                  const std::vector<double>& response, double alpha = 0.05);

}  // namespace plantdem::analysis
