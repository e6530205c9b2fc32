#include "analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver/error.hpp"

namespace plantdem::analysis {

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0.0;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= static_cast<double>(n), mb /= static_cast<double>(n);
  double cab = 0, vaa = 0, vbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cab += (a[i] - ma) * (b[i] - mb);
    vaa += (a[i] - ma) * (a[i] - ma);
    vbb += (b[i] - mb) * (b[i] - mb);
  }
  return (vaa > 0 && vbb > 0) ? cab / std::sqrt(vaa * vbb) : 0.0;
}

std::vector<double> resample(const Series& s, const std::vector<double>& t) {
  std::vector<double> out(t.size());
  if (s.t.empty()) return out;
  std::size_t k = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double x = t[i];
    if (x <= s.t.front()) { out[i] = s.y.front(); continue; }
    if (x >= s.t.back()) { out[i] = s.y.back(); continue; }
    if (k > 0 && s.t[k] > x) k = 0;  // times not monotonic in the query: restart the scan
    while (s.t[k + 1] < x) ++k;
    const double w = (x - s.t[k]) / (s.t[k + 1] - s.t[k]);
    out[i] = s.y[k] + w * (s.y[k + 1] - s.y[k]);
  }
  return out;
}

double impulse(const Series& s) {
  double sum = 0.0;
  for (std::size_t i = 1; i < s.t.size(); ++i) sum += 0.5 * (s.y[i] + s.y[i - 1]) * (s.t[i] - s.t[i - 1]);
  return sum;
}

namespace {

/// Measured samples inside the simulated curve's (shifted) time range.
std::vector<std::size_t> overlap(const Series& m, const Series& s, double shift) {
  std::vector<std::size_t> idx;
  if (s.t.empty()) return idx;
  const double lo = s.t.front() + shift, hi = s.t.back() + shift;
  for (std::size_t i = 0; i < m.t.size(); ++i)
    if (m.t[i] >= lo && m.t[i] <= hi) idx.push_back(i);
  return idx;
}

double r_at_shift(const Series& m, const Series& s, double shift) {
  const auto idx = overlap(m, s, shift);
  if (idx.size() < 3) return -2.0;
  std::vector<double> t, a;
  for (auto i : idx) t.push_back(m.t[i] - shift), a.push_back(m.y[i]);
  return pearson(a, resample(s, t));
}

}  // namespace

double estimate_shift(const Series& measured, const Series& simulated, const AlignOptions& opt) {
  // Coarse scan, then a fine scan around the best coarse shift: the correlation of smooth force curves is unimodal near
  // its peak.
  const double coarse = std::max(opt.shift_resolution, opt.max_shift / 100.0);
  double best = 0.0, best_r = r_at_shift(measured, simulated, 0.0);
  for (double s = -opt.max_shift; s <= opt.max_shift + 1e-12; s += coarse) {
    const double r = r_at_shift(measured, simulated, s);
    if (r > best_r + 1e-12) best_r = r, best = s;
  }
  const double centre = best;
  for (double s = centre - coarse; s <= centre + coarse + 1e-12; s += opt.shift_resolution) {
    const double r = r_at_shift(measured, simulated, s);
    if (r > best_r + 1e-12) best_r = r, best = s;
  }
  return best;
}

CurveMetrics compare_curves(const Series& measured, const Series& simulated, const AlignOptions& opt) {
  CurveMetrics c;
  Series m = measured;
  if (opt.baseline_samples > 0 && !m.y.empty()) {
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(opt.baseline_samples), m.y.size());
    std::vector<double> b(m.y.begin(), m.y.begin() + static_cast<std::ptrdiff_t>(n));
    std::nth_element(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n / 2), b.end());
    c.offset = b[n / 2];
    for (auto& v : m.y) v -= c.offset;
  }
  c.shift = opt.max_shift > 0 ? estimate_shift(m, simulated, opt) : 0.0;
  const auto idx = overlap(m, simulated, c.shift);
  if (idx.size() < 3)
    throw InputError("compare", "measured and simulated curves overlap in fewer than 3 samples",
                     "simulate a time span covering the measurement");
  Series mm, ss;
  for (auto i : idx) mm.t.push_back(m.t[i]), mm.y.push_back(m.y[i]);
  std::vector<double> tq;
  for (double t : mm.t) tq.push_back(t - c.shift);
  ss.t = mm.t;
  ss.y = resample(simulated, tq);
  c.samples = idx.size();
  c.pearson_r = pearson(mm.y, ss.y);
  double se = 0.0;
  for (std::size_t i = 0; i < mm.y.size(); ++i) se += (mm.y[i] - ss.y[i]) * (mm.y[i] - ss.y[i]);
  c.rmse = std::sqrt(se / static_cast<double>(mm.y.size()));
  const auto [mn, mx] = std::minmax_element(mm.y.begin(), mm.y.end());
  c.nrmse = (*mx - *mn) > 0 ? c.rmse / (*mx - *mn) : 0.0;
  const auto pm = std::max_element(mm.y.begin(), mm.y.end());
  const auto ps = std::max_element(ss.y.begin(), ss.y.end());
  c.peak_measured = *pm, c.peak_simulated = *ps;
  c.t_peak_measured = mm.t[static_cast<std::size_t>(pm - mm.y.begin())];
  c.t_peak_simulated = ss.t[static_cast<std::size_t>(ps - ss.y.begin())];
  c.peak_error = c.peak_measured != 0 ? (c.peak_simulated - c.peak_measured) / c.peak_measured : 0.0;
  c.impulse_measured = impulse(mm), c.impulse_simulated = impulse(ss);
  c.impulse_error = c.impulse_measured != 0 ? (c.impulse_simulated - c.impulse_measured) / c.impulse_measured : 0.0;
  return c;
}

}  // namespace plantdem::analysis
