#include "analysis/designs.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>

#include "solver/error.hpp"

namespace plantdem::analysis {

std::vector<std::vector<int>> plackett_burman_12() {
  const int gen[11] = {+1, +1, -1, +1, +1, +1, -1, -1, -1, +1, -1};
  std::vector<std::vector<int>> d(12, std::vector<int>(11, -1));
  for (int r = 0; r < 11; ++r)
    for (int c = 0; c < 11; ++c) d[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] = gen[(c - r + 11) % 11];
  return d;
}

std::vector<FactorEffect> plackett_burman_effects(const std::vector<std::string>& names,
                                                  const std::vector<double>& response, double alpha) {
  if (names.empty() || names.size() > 10)
    throw InputError("plan", "a 12-run Plackett-Burman design screens 1 to 10 factors here (" +
                                 std::to_string(names.size()) + " given); one column must stay a dummy to estimate the error",
                     "drop factors or split the screening");
  if (response.size() != 12)
    throw InputError("plan", "a 12-run design needs 12 responses, got " + std::to_string(response.size()), "");
  const auto d = plackett_burman_12();
  std::vector<double> effects(11);
  for (std::size_t c = 0; c < 11; ++c) {
    double hi = 0, lo = 0;
    for (std::size_t r = 0; r < 12; ++r) (d[r][c] > 0 ? hi : lo) += response[r];
    effects[c] = hi / 6.0 - lo / 6.0;
  }
  // Standard error of an effect from the dummy columns: sqrt(mean of dummy effects squared).
  const std::size_t dummies = 11 - names.size();
  double ss = 0;
  for (std::size_t c = names.size(); c < 11; ++c) ss += effects[c] * effects[c];
  const double se = std::sqrt(ss / static_cast<double>(dummies));
  boost::math::students_t dist(static_cast<double>(dummies));
  std::vector<FactorEffect> out;
  for (std::size_t c = 0; c < names.size(); ++c) {
    FactorEffect e{names[c], effects[c], 0.0, 1.0, false};
    if (se > 0) {
      e.t = effects[c] / se;
      e.p = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(e.t)));
    } else {
      e.t = effects[c] != 0 ? INFINITY : 0.0;
      e.p = effects[c] != 0 ? 0.0 : 1.0;
    }
    e.significant = e.p < alpha;
    out.push_back(e);
  }
  return out;
}

}  // namespace plantdem::analysis
