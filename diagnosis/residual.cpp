// The residual described by speed, displacement, phase, force and frequency (see residual.hpp).
#include "diagnosis/residual.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <numbers>

#include "analysis/phases.hpp"
#include "diagnosis/diagnose.hpp"
#include "support/format.hpp"

namespace plantdem::diagnosis {

using support::format_number;

namespace {

void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * std::numbers::pi / static_cast<double>(len);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v, a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

const AlignedChannel* pull_force(const AlignedCurve& c) {
  for (const auto& ch : c.channels)
    if (ch.quantity == "F_L") return &ch;
  return nullptr;
}

/// Least-squares slope and Pearson correlation of y on x.
std::pair<double, double> slope_corr(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return {0.0, 0.0};
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    sxx += (x[i] - mx) * (x[i] - mx), syy += (y[i] - my) * (y[i] - my), sxy += (x[i] - mx) * (y[i] - my);
  return {sxx > 0 ? sxy / sxx : 0.0, sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0};
}

}  // namespace

std::pair<std::vector<double>, std::vector<double>> power_spectrum(const std::vector<double>& y, double dt) {
  const std::size_t n = y.size();
  if (n < 8 || !(dt > 0)) return {};
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(n);
  std::size_t m = 1;
  while (m < n) m <<= 1;
  std::vector<std::complex<double>> a(m, 0.0);
  double wsum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n - 1));
    a[i] = (y[i] - mean) * w;
    wsum2 += w * w;
  }
  fft(a);
  std::vector<double> f, p;
  const double fs = 1.0 / dt;
  for (std::size_t k = 0; k <= m / 2; ++k) {
    f.push_back(static_cast<double>(k) * fs / static_cast<double>(m));
    // One-sided density: |X|^2 / (fs sum w^2), doubled except at DC and Nyquist.
    const double scale = (k == 0 || k == m / 2) ? 1.0 : 2.0;
    p.push_back(scale * std::norm(a[k]) / (fs * wsum2));
  }
  return {f, p};
}

namespace {

/// The overall and per-speed residual of the pull force, the slopes against speed and model force; the
/// highest plate rise of any curve in `max_rise`. False when no curve has a pull force.
bool describe_by_speed(const std::vector<AlignedCurve>& curves, ResidualDescription& d, double& max_rise) {
  std::vector<double> all_res, all_force;
  std::map<double, SpeedRow> speeds;
  double se = 0, nn = 0, noise2 = 0;
  std::size_t ncurves = 0;
  for (const auto& c : curves) {
    const auto* ch = pull_force(c);
    if (!ch) continue;
    ++ncurves;
    auto& row = speeds[c.condition.pull_speed];
    row.speed = c.condition.pull_speed;
    ++row.curves;
    double cse = 0, cb = 0;
    for (std::size_t i = 0; i < ch->t.size(); ++i) {
      const double r = ch->measured[i] - ch->base[i];
      cse += r * r, cb += r;
      all_res.push_back(r), all_force.push_back(ch->base[i]);
      max_rise = std::max(max_rise, c.condition.pull_speed * (ch->t[i] - c.t_pull));
    }
    const double n = static_cast<double>(ch->t.size());
    row.bias += cb / n;
    row.rms += cse / n;  // mean square, rooted below
    row.relative_rms = std::max(row.relative_rms, ch->scale);
    row.noise += ch->noise * ch->noise;
    se += cse, nn += n, noise2 += ch->noise * ch->noise;
  }
  if (ncurves == 0) return false;
  d.rms = std::sqrt(se / nn);
  d.noise = std::sqrt(noise2 / static_cast<double>(ncurves));
  std::vector<double> sp, bias, rms;
  for (auto& [s, row] : speeds) {
    const double k = static_cast<double>(row.curves);
    row.bias /= k;
    row.rms = std::sqrt(row.rms / k);
    row.relative_rms = row.relative_rms > 0 ? row.rms / row.relative_rms : 0.0;
    row.noise = std::sqrt(row.noise / k);
    d.by_speed.push_back(row);
    sp.push_back(s), bias.push_back(row.bias), rms.push_back(row.rms);
  }
  if (sp.size() >= 2) d.speed_slope = slope_corr(sp, bias).first;
  if (sp.size() >= 3) d.speed_correlation = slope_corr(sp, rms).second;
  std::tie(d.force_slope, d.force_correlation) = slope_corr(all_force, all_res);
  return true;
}

/// The residual by phase (windows from each curve's own segmentation) and by plate rise (five bins up to
/// `max_rise`).
void describe_by_phase_and_rise(const std::vector<AlignedCurve>& curves, double max_rise,
                                ResidualDescription& d) {
  std::map<int, BinRow> ph;
  const int nbins = 5;
  std::vector<BinRow> disp(static_cast<std::size_t>(nbins));
  std::vector<double> dse(nbins, 0.0), pse(analysis::kPhases.size(), 0.0);
  for (int b = 0; b < nbins; ++b) {
    auto& row = disp[static_cast<std::size_t>(b)];
    row.lo = max_rise * b / nbins, row.hi = max_rise * (b + 1) / nbins;
    row.label = format_number("%.0f", 1e3 * row.lo) + "-" + format_number("%.0f", 1e3 * row.hi) + " mm";
  }
  for (const auto& c : curves) {
    const auto* ch = pull_force(c);
    if (!ch) continue;
    for (std::size_t i = 0; i < ch->t.size(); ++i) {
      const double r = ch->measured[i] - ch->base[i];
      if (const auto p = analysis::phase_at(c.phases, ch->t[i])) {
        auto& row = ph[static_cast<int>(*p)];
        row.label = analysis::phase_name(*p);
        ++row.samples, row.bias += r, pse[static_cast<std::size_t>(*p)] += r * r;
      }
      const double rise = c.condition.pull_speed * (ch->t[i] - c.t_pull);
      if (rise >= 0 && max_rise > 0) {
        const int b = std::min(nbins - 1, static_cast<int>(rise / max_rise * nbins));
        auto& row = disp[static_cast<std::size_t>(b)];
        ++row.samples, row.bias += r, dse[static_cast<std::size_t>(b)] += r * r;
      }
    }
  }
  for (auto& [p, row] : ph) {
    const double n = static_cast<double>(row.samples);
    row.bias /= n, row.rms = std::sqrt(pse[static_cast<std::size_t>(p)] / n);
    d.by_phase.push_back(row);
  }
  for (int b = 0; b < nbins; ++b) {
    auto& row = disp[static_cast<std::size_t>(b)];
    if (row.samples == 0) continue;
    const double n = static_cast<double>(row.samples);
    row.bias /= n, row.rms = std::sqrt(dse[static_cast<std::size_t>(b)] / n);
    d.by_displacement.push_back(row);
  }
}

/// The spectral peaks: local maxima ten times above the median power, each with its band's share of
/// `total`, the three strongest.
std::vector<SpectrumPeak> spectrum_peaks(const std::vector<double>& F, const std::vector<double>& P,
                                         double total) {
  std::vector<double> sorted(P.begin() + 1, P.end());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double med = sorted[sorted.size() / 2];
  std::vector<SpectrumPeak> peaks;
  for (std::size_t i = 3; i + 1 < P.size(); ++i)
    if (P[i] > P[i - 1] && P[i] >= P[i + 1] && P[i] > 10.0 * med) {
      double band = 0;
      for (std::size_t j = i - 2; j <= std::min(P.size() - 1, i + 2); ++j) band += P[j];
      peaks.push_back({F[i], band / total});
    }
  std::sort(peaks.begin(), peaks.end(),
            [](const SpectrumPeak& a, const SpectrumPeak& b) { return a.power_fraction > b.power_fraction; });
  if (peaks.size() > 3) peaks.resize(3);
  return peaks;
}

/// The spectrum, averaged over curves on the grid of the lowest Nyquist frequency, and its power by band.
void describe_spectrum(const std::vector<AlignedCurve>& curves, ResidualDescription& d) {
  std::vector<std::pair<std::vector<double>, std::vector<double>>> specs;
  double f_max = HUGE_VAL, df = 0;
  for (const auto& c : curves) {
    const auto* ch = pull_force(c);
    if (!ch || ch->t.size() < 16) continue;
    std::vector<double> dts;
    for (std::size_t i = 1; i < ch->t.size(); ++i) dts.push_back(ch->t[i] - ch->t[i - 1]);
    std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2), dts.end());
    const double dt = dts[dts.size() / 2];
    std::vector<double> tu;
    for (double t = ch->t.front(); t <= ch->t.back(); t += dt) tu.push_back(t);
    std::vector<double> r(ch->t.size());
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = ch->measured[i] - ch->base[i];
    const auto ru = analysis::resample(analysis::Series{ch->t, r}, tu);
    auto s = power_spectrum(ru, dt);
    if (s.first.size() < 4) continue;
    f_max = std::min(f_max, s.first.back());
    df = std::max(df, s.first[1]);
    specs.push_back(std::move(s));
  }
  if (!specs.empty() && df > 0) {
    for (double f = 0; f <= f_max + 1e-9; f += df) d.spectrum_frequency.push_back(f);
    d.spectrum_power.assign(d.spectrum_frequency.size(), 0.0);
    for (const auto& [f, p] : specs) {
      const auto pr = analysis::resample(analysis::Series{f, p}, d.spectrum_frequency);
      for (std::size_t i = 0; i < pr.size(); ++i)
        d.spectrum_power[i] += pr[i] / static_cast<double>(specs.size());
    }
    const auto& F = d.spectrum_frequency;
    const auto& P = d.spectrum_power;
    double total = 0, lo = 0, mid = 0;
    for (std::size_t i = 1; i < P.size(); ++i) {
      total += P[i];
      if (F[i] < 5.0)
        lo += P[i];
      else if (F[i] < 50.0)
        mid += P[i];
    }
    if (total > 0) {
      d.low_fraction = lo / total, d.mid_fraction = mid / total,
      d.high_fraction = 1.0 - d.low_fraction - d.mid_fraction;
      d.peaks = spectrum_peaks(F, P, total);
    }
  }
}

/// The description in words, most telling first.
void describe_in_words(ResidualDescription& d) {
  auto n1 = [](double v) { return format_number("%.3g", v); };
  d.text.push_back("residual (measured - model) of the pull force: RMS " + n1(d.rms) + " N against a noise of " +
                   n1(d.noise) + " N" + (d.rms < 1.5 * d.noise ? " (within the noise)" : ""));
  if (d.by_speed.size() >= 2) {
    const auto& a = d.by_speed.front();
    const auto& b = d.by_speed.back();
    std::string s = "with speed: mean residual " + format_number("%+.3g", a.bias) + " N at " + n1(a.speed) +
                    " m/s, " + format_number("%+.3g", b.bias) + " N at " + n1(b.speed) + " m/s (slope " +
                    format_number("%+.3g", d.speed_slope) + " N per m/s)";
    if (std::abs(b.bias - a.bias) > 2 * d.noise)
      s += d.speed_slope > 0 ? "; the bench resists more at higher speed than the model: a rate-dependent term is missing"
                             : "; the bench resists less at higher speed than the model";
    d.text.push_back(s);
  }
  if (!d.by_phase.empty()) {
    const auto worst = std::max_element(d.by_phase.begin(), d.by_phase.end(),
                                        [](const BinRow& a, const BinRow& b) { return a.rms < b.rms; });
    d.text.push_back("in time: largest in the " + worst->label + " phase (RMS " + n1(worst->rms) +
                     " N, mean " + format_number("%+.3g", worst->bias) + " N)");
  }
  if (!d.by_displacement.empty()) {
    const auto worst = std::max_element(d.by_displacement.begin(), d.by_displacement.end(),
                                        [](const BinRow& a, const BinRow& b) { return a.rms < b.rms; });
    d.text.push_back("with plate rise: largest at " + worst->label + " (RMS " + n1(worst->rms) + " N, mean " +
                     format_number("%+.3g", worst->bias) + " N)");
  }
  {
    std::string s = "with force: residual = " + format_number("%+.3g", d.force_slope) +
                    " x model force (correlation " + format_number("%+.2f", d.force_correlation) + ")";
    if (std::abs(d.force_correlation) > 0.7)
      s += "; it follows the force: a stiffness or strength of the model is off by about " +
           format_number("%.0f", 100 * std::abs(d.force_slope)) + " %";
    else
      s += "; it does not follow the force: an added term rather than a scaled one";
    d.text.push_back(s);
  }
  if (!d.spectrum_power.empty()) {
    std::string s = "frequency content: " + format_number("%.0f", 100 * d.low_fraction) +
                    " % of the power below 5 Hz, " + format_number("%.0f", 100 * d.mid_fraction) +
                    " % at 5-50 Hz, " + format_number("%.0f", 100 * d.high_fraction) + " % above 50 Hz";
    if (!d.peaks.empty()) {
      s += "; peaks at";
      for (const auto& p : d.peaks)
        s += " " + format_number("%.3g", p.frequency) + " Hz (" +
             format_number("%.0f", 100 * p.power_fraction) + " %)";
      if (d.peaks.front().frequency > 5.0 && d.peaks.front().power_fraction > 0.2)
        s += ": a resonance or periodic disturbance the model lacks";
    }
    d.text.push_back(s);
  }
}

}  // namespace

ResidualDescription describe_residual(const std::vector<AlignedCurve>& curves) {
  ResidualDescription d;
  double max_rise = 0;
  if (!describe_by_speed(curves, d, max_rise)) {
    d.text.push_back("no pull force (F_L) to describe");
    return d;
  }
  describe_by_phase_and_rise(curves, max_rise, d);
  describe_spectrum(curves, d);
  describe_in_words(d);
  return d;
}

}  // namespace plantdem::diagnosis
