#include "analysis/root_data.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/csv_table.hpp"
#include "solver/error.hpp"

namespace plantdem::analysis {

double Weibull::median() const { return scale * std::pow(std::log(2.0), 1.0 / shape); }

Weibull fit_weibull(const std::vector<double>& x) {
  if (x.size() < 3) throw InputError("weibull fit", "needs at least 3 values", "");
  std::vector<double> lx;
  for (double v : x) {
    if (!(v > 0)) throw InputError("weibull fit", "values must be positive", "");
    lx.push_back(std::log(v));
  }
  const double n = static_cast<double>(x.size());
  double mean_lx = 0;
  for (double l : lx) mean_lx += l;
  mean_lx /= n;
  // MLE: the shape k solves  sum(x^k ln x)/sum(x^k) - 1/k - mean(ln x) = 0  (monotone in k).
  auto g = [&](double k, double& dg) {
    double s0 = 0, s1 = 0, s2 = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double w = std::pow(x[i], k);
      s0 += w, s1 += w * lx[i], s2 += w * lx[i] * lx[i];
    }
    dg = (s2 * s0 - s1 * s1) / (s0 * s0) + 1.0 / (k * k);
    return s1 / s0 - 1.0 / k - mean_lx;
  };
  double k = 1.0;
  for (int it = 0; it < 100; ++it) {
    double dg = 0;
    const double f = g(k, dg);
    const double step = f / dg;
    k = std::max(k - step, 0.5 * k);  // damped: keep k positive
    if (std::abs(step) < 1e-12 * k) break;
  }
  double s0 = 0;
  for (double v : x) s0 += std::pow(v, k);
  return {k, std::pow(s0 / n, 1.0 / k)};
}

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

RootProperties read_root_properties(const std::filesystem::path& csv) {
  const CsvTable t = read_csv_table(csv);
  const auto d = t.values("diameter [mm]"), ey = t.values("eps_ry [mm/mm]"), eu = t.values("eps_ru [mm/mm]"),
             ty = t.values("t_ry [MPa]"), tu = t.values("t_ru [MPa]");
  RootProperties p;
  p.samples = t.rows.size();
  std::vector<double> modulus, strength;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    modulus.push_back(ty[i] * 1e6 / ey[i]);
    strength.push_back(tu[i] * 1e6);
  }
  p.modulus_median = median(modulus);
  p.ultimate_strain = fit_weibull(eu);
  p.ultimate_strength = fit_weibull(strength);
  p.diameter_median = median(d) * 1e-3;
  return p;
}

RootProperties default_root_properties() {
  // read_root_properties("data_rootproperties.csv") of Meijer et al. 2024, 45 maize roots.
  RootProperties p;
  p.modulus_median = 1.51e8;
  p.ultimate_strain = {3.61, 0.154};
  p.ultimate_strength = {3.00, 1.02e7};
  p.diameter_median = 1.53e-3;
  p.samples = 45;
  return p;
}

}  // namespace plantdem::analysis
