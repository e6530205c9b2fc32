// The model's spread over bed realisations (see spread.hpp for the rationale).
#include "diagnosis/spread.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "analysis/metrics.hpp"
#include "diagnosis/residual.hpp"

namespace plantdem::diagnosis {

void BandSpectrum::add(const std::vector<double>& y, double dt) {
  const auto [f, p] = power_spectrum(y, dt);
  if (f.size() < 2) return;
  const double top = std::min(kHigh, f.back());
  std::vector<double> sum, n;
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (f[k] < kLow || f[k] >= top) continue;
    const auto b = static_cast<std::size_t>((f[k] - kLow) / kWidth);
    if (lo(b) + kWidth > top) continue;  // a band cut by the Nyquist frequency is left out
    if (b >= sum.size()) sum.resize(b + 1, 0.0), n.resize(b + 1, 0.0);
    sum[b] += p[k], n[b] += 1.0;
  }
  if (count == 0) power.assign(sum.size(), 0.0);
  power.resize(std::min(power.size(), sum.size()));  // bands every spectrum has
  for (std::size_t b = 0; b < power.size(); ++b)
    power[b] = (power[b] * static_cast<double>(count) + (n[b] > 0 ? sum[b] / n[b] : 0.0)) / static_cast<double>(count + 1);
  ++count;
}

double ChannelSpread::at(double t) const {
  const PhaseSpread* nearest = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : phases) {
    if (!p.found || p.samples == 0) continue;
    if (t >= p.t_begin && t < p.t_end) return p.spread;
    const double d = t < p.t_begin ? p.t_begin - t : t - p.t_end;
    if (d < best) best = d, nearest = &p;
  }
  return nearest ? nearest->spread : overall;
}

const ChannelSpread* ConditionSpread::channel(const std::string& q) const {
  for (const auto& c : channels)
    if (c.quantity == q) return &c;
  return nullptr;
}

double ModelSpread::at(std::size_t ci, const std::string& quantity, double t) const {
  if (ci >= conditions.size()) return 0.0;
  const ChannelSpread* c = conditions[ci].channel(quantity);
  return c ? c->at(t) : 0.0;
}

namespace {

/// The phases of a simulated run (the first realisation's), from its own F_L, F_C and eta.
analysis::PhaseSegmentation run_phases(const analysis::Recording& r) {
  const analysis::Series fl = r.series("F_L");
  const analysis::Series fc = r.has("F_C") ? r.series("F_C") : analysis::Series{};
  const analysis::Series eta = r.has("eta") ? r.series("eta") : analysis::Series{};
  return analysis::find_phases(fl, r.has("F_C") ? &fc : nullptr, r.has("eta") ? &eta : nullptr,
                               analysis::PhaseOptions{}, r.source);
}

/// Sums of squared aligned differences per phase (and overall) of one channel, over every pair.
struct Accumulator {
  std::array<double, analysis::kPhases.size()> ss{};
  std::array<std::size_t, analysis::kPhases.size()> n{};
  double ss_all = 0.0;
  std::size_t n_all = 0;
};

}  // namespace

std::vector<analysis::Recording> mean_of_realisations(const std::vector<std::vector<analysis::Recording>>& runs,
                                                      const analysis::CompareOptions& opt) {
  if (runs.empty()) return {};
  std::vector<analysis::Recording> out = runs.front();
  for (std::size_t c = 0; c < out.size(); ++c) {
    std::map<std::string, std::vector<double>> sum;
    for (const auto& [q, y] : out[c].channels) sum[q] = y;
    for (std::size_t k = 1; k < runs.size(); ++k) {
      const analysis::Recording& r = runs[k].at(c);
      // Realisation k read as a bench against the first: its time = first's time + shift.
      const double shift = analysis::compare_curve(r, out[c], opt).shift;
      std::vector<double> tk = out[c].t;
      for (auto& t : tk) t += shift;
      for (auto& [q, y] : sum) {
        const auto yk = r.has(q) ? analysis::resample(r.series(q), tk) : out[c].channels.at(q);
        for (std::size_t i = 0; i < y.size(); ++i) y[i] += yk[i];
      }
    }
    for (auto& [q, y] : out[c].channels)
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = sum.at(q)[i] / static_cast<double>(runs.size());
  }
  return out;
}

std::vector<analysis::Recording> with_expected_change(const std::vector<analysis::Recording>& own,
                                                      const std::vector<analysis::Recording>& mean,
                                                      const std::vector<analysis::Recording>& base_mean) {
  std::vector<analysis::Recording> out = own;
  for (std::size_t c = 0; c < out.size() && c < mean.size() && c < base_mean.size(); ++c)
    for (auto& [q, y] : out[c].channels) {
      if (!mean[c].has(q) || !base_mean[c].has(q)) continue;
      const auto m = analysis::resample(mean[c].series(q), out[c].t);
      const auto b = analysis::resample(base_mean[c].series(q), out[c].t);
      for (std::size_t i = 0; i < y.size(); ++i) y[i] += m[i] - b[i];
    }
  return out;
}

ModelSpread judged_spread(const ModelSpread& base, const ModelSpread& variant, std::size_t n) {
  const double f2 = (1.0 + 1.0 / static_cast<double>(std::max<std::size_t>(n, 1))) / 2.0;
  auto combine = [&](double b, double v) { return std::sqrt(b * b + std::max(0.0, v * v - b * b) * f2); };
  ModelSpread out = variant;
  for (std::size_t ci = 0; ci < out.conditions.size(); ++ci)
    for (auto& ch : out.conditions[ci].channels) {
      const ChannelSpread* b = ci < base.conditions.size() ? base.conditions[ci].channel(ch.quantity) : nullptr;
      if (!b) continue;
      ch.overall = combine(b->overall, ch.overall);
      for (std::size_t pi = 0; pi < ch.phases.size() && pi < b->phases.size(); ++pi)
        ch.phases[pi].spread = combine(b->phases[pi].spread, ch.phases[pi].spread);
    }
  auto& bands = out.f_l_bands.power;
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const double pb = i < base.f_l_bands.power.size() ? base.f_l_bands.power[i] : 0.0;
    bands[i] = pb + std::max(0.0, bands[i] - pb) * f2;
  }
  return out;
}

ModelSpread model_spread(const std::vector<std::vector<analysis::Recording>>& runs,
                         const std::vector<std::uint64_t>& seeds,
                         const std::vector<analysis::PullCondition>& conditions,
                         const analysis::CompareOptions& opt) {
  ModelSpread ms;
  ms.seeds = seeds;
  for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
    ConditionSpread cs;
    cs.condition = conditions[ci];
    if (runs.empty() || ci >= runs.front().size()) {
      ms.conditions.push_back(cs);
      continue;
    }
    const analysis::PhaseSegmentation seg = run_phases(runs.front()[ci]);
    std::map<std::string, Accumulator> acc;
    for (std::size_t j = 0; j < runs.size(); ++j)
      for (std::size_t k = j + 1; k < runs.size(); ++k) {
        if (ci >= runs[j].size() || ci >= runs[k].size()) continue;
        // Realisation k read as a bench curve against realisation j as the model.
        const analysis::CurveComparison cc = analysis::compare_curve(runs[k][ci], runs[j][ci], opt);
        for (const auto& ch : cc.channels) {
          Accumulator& a = acc[ch.quantity];
          if (ch.quantity == "F_L" && ch.measured.t.size() > 8) {
            std::vector<double> d(ch.measured.t.size());
            for (std::size_t i = 0; i < d.size(); ++i) d[i] = ch.measured.y[i] - ch.simulated.y[i];
            ms.f_l_bands.add(d, (ch.measured.t.back() - ch.measured.t.front()) / static_cast<double>(d.size() - 1));
          }
          for (std::size_t i = 0; i < ch.measured.t.size(); ++i) {
            const double d = ch.measured.y[i] - ch.simulated.y[i];
            a.ss_all += d * d, ++a.n_all;
            if (const auto p = analysis::phase_at(seg, ch.measured.t[i])) {
              const auto pi = static_cast<std::size_t>(*p);
              a.ss[pi] += d * d, ++a.n[pi];
            }
          }
        }
      }
    for (const auto& [q, a] : acc) {
      ChannelSpread chs;
      chs.quantity = q;
      chs.overall = a.n_all ? std::sqrt(a.ss_all / static_cast<double>(a.n_all)) : 0.0;
      for (std::size_t pi = 0; pi < analysis::kPhases.size(); ++pi) {
        PhaseSpread p;
        p.phase = analysis::kPhases[pi];
        p.t_begin = seg.windows[pi].t_begin, p.t_end = seg.windows[pi].t_end;
        p.found = seg.windows[pi].found;
        p.samples = a.n[pi];
        p.spread = a.n[pi] ? std::sqrt(a.ss[pi] / static_cast<double>(a.n[pi])) : chs.overall;
        chs.phases.push_back(p);
      }
      cs.channels.push_back(std::move(chs));
    }
    ms.conditions.push_back(std::move(cs));
  }
  return ms;
}

}  // namespace plantdem::diagnosis
