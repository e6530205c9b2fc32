// The model's spread over bed realisations (see spread.hpp for the rationale).
#include "diagnosis/spread.hpp"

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

std::vector<analysis::Recording> mean_of_realisations(const std::vector<std::vector<analysis::Recording>>& runs) {
  if (runs.empty()) return {};
  std::vector<analysis::Recording> out = runs.front();
  for (std::size_t c = 0; c < out.size(); ++c)
    for (auto& [q, y] : out[c].channels) {
      std::vector<double> sum(y.size(), 0.0);
      for (const auto& r : runs) {
        const auto yr = c < r.size() && r[c].has(q) ? analysis::resample(r[c].series(q), out[c].t) : y;
        for (std::size_t i = 0; i < y.size(); ++i) sum[i] += yr[i];
      }
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = sum[i] / static_cast<double>(runs.size());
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
