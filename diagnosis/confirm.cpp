// The screening confirmed with real runs, and the verdict read off them (see confirm.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "diagnosis/diagnose.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::diagnosis {

using support::format_number;

namespace {

/// The band of the F_L residual (measured - run) that holds most power above the floor's there (the model's
/// spread and the white noise), as a ratio and the band's lower edge; bands at the nuisance's hum are left
/// out (the hum is projected out of every fit).
std::pair<double, double> band_excess(const std::vector<AlignedCurve>& curves, const ModelSpread& spread,
                                      const Nuisance& nu) {
  BandSpectrum res;
  double noise_psd = 0;
  std::size_t n = 0;
  for (const auto& c : curves)
    for (const auto& ch : c.channels) {
      if (ch.quantity != "F_L" || ch.t.size() < 16) continue;
      std::vector<double> r(ch.t.size());
      for (std::size_t i = 0; i < r.size(); ++i) r[i] = ch.measured[i] - ch.base[i];
      const double dt = (ch.t.back() - ch.t.front()) / static_cast<double>(r.size() - 1);
      res.add(r, dt);
      noise_psd += 2.0 * ch.noise * ch.noise * dt, ++n;  // white noise: one-sided density 2 sigma^2 dt
    }
  if (n == 0) return {0.0, 0.0};
  noise_psd /= static_cast<double>(n);
  double best = 0.0, at = 0.0;
  for (std::size_t b = 0; b < res.power.size(); ++b) {
    const double lo = res.lo(b), hi = lo + BandSpectrum::kWidth;
    bool hum = false;
    for (double f : nu.hum) hum = hum || (nu.enabled && f + 2.5 > lo && f - 2.5 < hi);
    if (hum) continue;
    const double floor = (b < spread.f_l_bands.power.size() ? spread.f_l_bands.power[b] : 0.0) + noise_psd;
    if (floor > 0 && res.power[b] / floor > best) best = res.power[b] / floor, at = lo;
  }
  return {best, at};
}

/// Measured curves against one run per condition: aligned, whitened by their floors, nuisance removed;
/// within the floor when its RMSE is within floor_ratio of the floor and no band of its spectrum holds more
/// than band_ratio times the floor's power there.
struct Fit {
  std::vector<AlignedCurve> curves;  ///< whitened by the base's floor
  Stacked st;
  double rss = 0.0, ratio = 0.0;
  double band_ratio = 0.0, band_hz = 0.0;
  double floor_N = 0.0;              ///< N, pooled floor of one pull of the model fitted: sqrt(mean floor^2)
  int realisations = 1;              ///< pulls behind the run (several: their mean, judged on their spread)
  bool within(const ConfirmOptions& o) const { return ratio <= o.floor_ratio && band_ratio <= o.band_ratio; }
};

double pooled_floor(const std::vector<AlignedCurve>& curves) {
  double ff = 0.0;
  std::size_t n = 0;
  for (const auto& c : curves)
    for (const auto& ch : c.channels)
      for (std::size_t i = 0; i < ch.t.size(); ++i, ++n) ff += ch.weight(i) * ch.weight(i);
  return n ? std::sqrt(ff / static_cast<double>(n)) : 0.0;
}

/// What one variant's pulls gave at every condition: one run, or for a variant with random draws of its
/// own the base plus its expected change over every bed of the model's spread (with_expected_change),
/// with the spread of its pulls there.
struct VariantRuns {
  std::vector<analysis::Recording> runs;  ///< per condition; empty: a pull failed
  ModelSpread own;                        ///< seeds empty: one pull, judged on the base's spread
};

/// Fits `v`'s runs. One pull is ranked and judged against the base's floor. A run read from N pulls is
/// judged against the base's spread plus what its own draws add, as a mean of N holds them
/// (judged_spread): its soil is one realisation like every other run's, but the bench's draws are not its
/// mean's. It is ranked by its deviance against those floors (chi^2 + 2 sum ln(floor / base floor)),
/// which compares with the others' RSS: against the base's floor alone 40 roots' draws (a hundred
/// newtons against 5 N) would rank the right candidate below any without draws, and against its own
/// floor alone a candidate would gain by being less predictable. `curves` stay whitened by the base's
/// floor: the secant steps on them.
Fit fit_runs(const std::vector<analysis::Recording>& measured, const VariantRuns& v, const Diagnosis& d,
             const DiagnoseOptions& opt) {
  Fit f;
  f.curves = align_all(measured, v.runs, d.conditions, d.spread, opt.compare);
  f.st = stack(f.curves, {}, opt.nuisance);
  f.rss = dot(f.st.residual, f.st.residual);
  f.ratio = std::sqrt(f.st.chi2_per_sample());
  std::tie(f.band_ratio, f.band_hz) = band_excess(f.curves, d.spread, opt.nuisance);
  f.floor_N = d.confirmation.floor_N;  // one pull: the base's floor (0 while the base itself is fitted)
  if (v.own.seeds.size() < 2) return f;
  // The alignment does not depend on the floors: the same curves, floored anew.
  auto floored = [&](const ModelSpread& spread) {
    std::vector<AlignedCurve> cs = f.curves;
    for (auto& c : cs) set_floors(c, spread);
    return cs;
  };
  const ModelSpread judged = judged_spread(d.spread, v.own, v.own.seeds.size());
  const auto own_curves = floored(judged);
  const Stacked own = stack(own_curves, {}, opt.nuisance);
  // The deviance of a Gaussian with these floors, against the base's floors: chi^2 + 2 sum ln(floor /
  // base floor) over the same samples. A larger floor lowers chi^2 and pays for it here, so a candidate
  // with draws of its own does not win merely by being less predictable.
  double log_ratio = 0.0;
  for (std::size_t c = 0; c < own_curves.size(); ++c)
    for (std::size_t k = 0; k < own_curves[c].channels.size(); ++k) {
      const auto& a = own_curves[c].channels[k];
      const auto& b = f.curves[c].channels[k];
      for (std::size_t i = 0; i < a.t.size(); ++i) log_ratio += std::log(a.weight(i) / b.weight(i));
    }
  f.rss = dot(own.residual, own.residual) + 2.0 * log_ratio;
  f.ratio = std::sqrt(own.chi2_per_sample());
  std::tie(f.band_ratio, f.band_hz) = band_excess(own_curves, judged, opt.nuisance);
  f.floor_N = pooled_floor(floored(v.own));
  f.realisations = static_cast<int>(v.own.seeds.size());
  return f;
}

Fit fit_runs(const std::vector<analysis::Recording>& measured, const std::vector<analysis::Recording>& runs,
             const Diagnosis& d, const DiagnoseOptions& opt) {
  return fit_runs(measured, VariantRuns{runs, {}}, d, opt);
}

ConfirmedRun confirmed_run(double amplitude, double value, const Fit& f, const ConfirmOptions& o) {
  return {amplitude, value, f.ratio, f.rss, f.band_ratio, f.band_hz, f.within(o), f.floor_N, f.realisations};
}

/// `run` plus what `probe` changes from `base`, on run's times: a second candidate's scaled signature
/// added to a first candidate's real run.
analysis::Recording plus_change(const analysis::Recording& run, const analysis::Recording& base,
                                const analysis::Recording& probe) {
  analysis::Recording r = run;
  for (auto& [q, y] : r.channels) {
    if (!base.has(q) || !probe.has(q)) continue;
    const auto b = analysis::resample(base.series(q), run.t), p = analysis::resample(probe.series(q), run.t);
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += p[i] - b[i];
  }
  return r;
}

/// Runs `variants` at every condition in one batch. A variant with random draws of its own is pulled on
/// every bed of the model's spread (d.spread.seeds, its own bed first); its runs are the base's plus its
/// expected change there, and its spread theirs; one failed pull among them fails the variant. A variant
/// whose pull fails (a plate that cannot grip the petiole at a candidate's
/// friction, say) is no explanation of the bench: its runs are left empty and the failure goes to
/// `failures`, and the others still run.
std::vector<VariantRuns> run_batch(const std::vector<pull::Variant>& variants, const Diagnosis& d,
                                   const std::vector<analysis::Recording>& base_runs,
                                   const analysis::CurveModel& sim, const DiagnoseOptions& opt, std::size_t& count,
                                   std::vector<std::string>& failures) {
  const std::size_t nc = d.conditions.size();
  // Every pull asked for: `members[k]` are variant k's (one, or one per bed of the spread).
  std::vector<pull::Variant> pulls;
  std::vector<std::vector<std::size_t>> members(variants.size());
  for (std::size_t k = 0; k < variants.size(); ++k) {
    if (d.spread.seeds.size() >= 2 && draws_at_random(variants[k])) {
      for (auto& v : on_beds(variants[k], d.spread.seeds)) {
        members[k].push_back(pulls.size());
        pulls.push_back(std::move(v));
      }
    } else {
      members[k].push_back(pulls.size());
      pulls.push_back(variants[k]);
    }
  }
  auto jobs_of = [&](const pull::Variant& v) {
    std::vector<analysis::CurveJob> req;
    for (const auto& c : d.conditions) req.push_back(curve_job(v, c));
    return req;
  };
  auto checked = [&](std::vector<analysis::Recording> runs, std::size_t want) {
    if (runs.size() != want)
      throw StageError("diagnose", "the simulator returned " + std::to_string(runs.size()) + " runs for " +
                                       std::to_string(want) + " requests");
    return runs;
  };
  std::vector<std::vector<analysis::Recording>> got(pulls.size());
  std::vector<std::string> why(pulls.size());
  std::vector<analysis::CurveJob> req;
  for (const auto& v : pulls)
    for (auto& j : jobs_of(v)) req.push_back(std::move(j));
  count += req.size();
  if (!req.empty()) {
    try {
      const auto runs = checked(sim.run(req), req.size());
      for (std::size_t k = 0; k < pulls.size(); ++k)
        got[k].assign(runs.begin() + static_cast<std::ptrdiff_t>(nc * k),
                      runs.begin() + static_cast<std::ptrdiff_t>(nc * (k + 1)));
    } catch (const StageError&) {
      // One pull at a time (the ones that finished are in the pull cache), so one failure costs only its own.
      for (std::size_t k = 0; k < pulls.size(); ++k) {
        try {
          got[k] = checked(sim.run(jobs_of(pulls[k])), nc);
        } catch (const StageError& e) {
          why[k] = e.what();
        }
      }
    }
  }
  std::vector<VariantRuns> out(variants.size());
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const auto failed = std::find_if(members[k].begin(), members[k].end(), [&](std::size_t m) { return got[m].empty(); });
    if (failed != members[k].end()) {
      failures.push_back(pull::variant_key(pulls[*failed]) + ": " + why[*failed]);
      continue;
    }
    if (members[k].size() == 1) {
      out[k].runs = std::move(got[members[k].front()]);
      continue;
    }
    std::vector<std::vector<analysis::Recording>> real;
    for (const auto m : members[k]) real.push_back(got[m]);
    out[k].own = model_spread(real, d.spread.seeds, d.conditions, opt.compare);
    out[k].runs = with_expected_change(base_runs, mean_of_realisations(real, opt.compare), d.base_mean);
  }
  return out;
}

/// A candidate being confirmed: the points of its response known from real runs (amplitude 0 is the
/// base, 1 the probe) and the fits of the runs pulled for it.
struct Track {
  std::size_t k = 0;                ///< into the candidates
  double next = 0.0;                ///< amplitude to pull next
  bool done = false;
  std::vector<std::pair<double, const std::vector<analysis::Recording>*>> known;
  std::vector<std::vector<analysis::Recording>> pulled;  ///< this candidate's own runs (stable storage)
  std::vector<Fit> fits;            ///< one per pulled run
  ConfirmedCandidate out;
};

/// The secant step from the candidate's best run: the chord to the nearest other known point, fitted to
/// what the best run leaves.
double secant_step(const Track& t, const Candidate& c, const DiagnoseOptions& opt) {
  const Fit& f = t.fits[t.out.best];
  const double u = t.out.runs[t.out.best].amplitude;
  const std::vector<analysis::Recording>* other = nullptr;
  double u_other = 0.0, best = std::numeric_limits<double>::infinity();
  for (const auto& [a, runs] : t.known)
    if (std::abs(a - u) > 1e-9 && std::abs(a - u) < best) best = std::abs(a - u), u_other = a, other = runs;
  if (!other) return u;
  const Stacked s = stack(f.curves, {*other}, opt.nuisance);
  const auto& g = s.signatures.front();  // run at u_other - run at u
  const double gg = dot(g, g);
  if (!(gg > 0)) return u;
  const double alpha = dot(g, s.residual) / gg;
  const auto [lo, hi] = c.amplitude_range();
  return std::clamp(u + alpha * (u_other - u), lo, hi);
}

/// The leading candidates of the screening, pulled at their amplitudes and refined by secant steps.
std::vector<Track> confirm_candidates(Diagnosis& d, const std::vector<analysis::Recording>& measured,
                                      const std::vector<analysis::Recording>& base_runs,
                                      const std::vector<std::vector<analysis::Recording>>& probe_runs,
                                      const analysis::CurveModel& sim, const DiagnoseOptions& opt) {
  std::vector<Track> tracks;
  for (const auto& e : d.explanation.ranking) {
    if (tracks.size() >= opt.confirm.candidates) break;
    if (e.amplitude == 0.0 || !(e.delta_chi2 > 0)) continue;  // explains nothing: nothing to confirm
    const auto k = static_cast<std::size_t>(
        std::find_if(d.candidates.begin(), d.candidates.end(), [&](const Candidate& c) { return c.name == e.name; }) -
        d.candidates.begin());
    if (k >= d.candidates.size()) continue;
    Track t;
    t.k = k;
    t.next = d.candidates[k].estimate_param.empty() ? 1.0 : e.amplitude;
    t.known = {{0.0, &base_runs}, {1.0, &probe_runs[k]}};
    t.pulled.reserve(static_cast<std::size_t>(std::max(opt.confirm.rounds, 1)));
    t.out.name = e.name, t.out.kind = e.kind, t.out.estimate_param = e.estimate_param, t.out.unit = e.unit;
    tracks.push_back(std::move(t));
  }
  for (int round = 0; round < opt.confirm.rounds; ++round) {
    std::vector<pull::Variant> vs;
    std::vector<Track*> who;
    for (auto& t : tracks) {
      if (t.done) continue;
      if (round > 0) {
        const Candidate& c = d.candidates[t.k];
        if (c.estimate_param.empty()) { t.done = true; continue; }
        t.next = secant_step(t, c, opt);
        // A point already pulled (or the base, or the probe) is not pulled again; for a count, the same
        // whole number is the same point whatever the amplitude.
        bool seen = false;
        for (const auto& [a, _] : t.known)
          seen = seen || std::abs(a - t.next) <= 0.02 * std::max(std::abs(a), 0.05) ||
                 (c.whole && a != 0.0 && c.value_at(a) == c.value_at(t.next));
        if (seen) { t.done = true; continue; }
      }
      vs.push_back(d.candidates[t.k].at(t.next));
      who.push_back(&t);
    }
    if (vs.empty()) break;
    auto runs = run_batch(vs, d, base_runs, sim, opt, d.confirmation.simulations, d.confirmation.failures);
    for (std::size_t i = 0; i < who.size(); ++i) {
      Track& t = *who[i];
      if (runs[i].runs.empty()) {  // its pull failed: the track ends with the runs it has
        t.done = true;
        continue;
      }
      Fit f = fit_runs(measured, runs[i], d, opt);
      t.pulled.push_back(std::move(runs[i].runs));
      t.known.emplace_back(t.next, &t.pulled.back());
      const ConfirmedRun r = confirmed_run(t.next, d.candidates[t.k].value_at(t.next), f, opt.confirm);
      t.out.runs.push_back(r);
      t.fits.push_back(std::move(f));
      if (r.rss < t.out.runs[t.out.best].rss) t.out.best = t.out.runs.size() - 1;
    }
  }
  for (auto& t : tracks) {
    if (t.out.runs.empty()) continue;
    t.out.within_floor = t.out.best_run().within_floor;
    double sd = 0.0;
    for (const auto& e : d.explanation.ranking)
      if (e.name == t.out.name) sd = e.amplitude_sd;
    const Candidate& c = d.candidates[t.k];
    const double a = t.out.best_run().amplitude, lo = c.value_at(a - sd), hi = c.value_at(a + sd);
    t.out.estimate_low = std::min(lo, hi), t.out.estimate_high = std::max(lo, hi);
  }
  tracks.erase(std::remove_if(tracks.begin(), tracks.end(), [](const Track& t) { return t.out.runs.empty(); }),
               tracks.end());
  std::stable_sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) {
    return a.out.best_run().rss < b.out.best_run().rss;
  });
  return tracks;
}

std::string ratio_text(double ratio) { return format_number("%.2f", ratio) + " x the floor"; }

/// The RMSE against the floor, and the band that breaks the floor where one does.
std::string fit_text(const ConfirmedRun& r, const ConfirmOptions& o) {
  std::string s = ratio_text(r.rms_ratio);
  if (r.realisations > 1)
    s += " (the mean of " + std::to_string(r.realisations) + " pulls on as many beds, against their own spread: " +
         format_number("%.2f", r.floor_N) + " N for one pull)";
  if (r.band_ratio > o.band_ratio)
    s += " with " + format_number("%.0f", r.band_ratio) + " x the floor's power at " + format_number("%.0f", r.band_hz) +
         "-" + format_number("%.0f", r.band_hz + BandSpectrum::kWidth) + " Hz";
  return s;
}

/// Pairs: the best confirmed candidate with each of the others that its scaled signature fits best on what
/// the first leaves, pulled together. The pairs in d.confirmation.pairs; their fits in `fits` (same order).
void confirm_pairs(Diagnosis& d, const Track& first, const std::vector<analysis::Recording>& measured,
                   const std::vector<analysis::Recording>& base_runs,
                   const std::vector<std::vector<analysis::Recording>>& probe_runs,
                   const analysis::CurveModel& sim, const DiagnoseOptions& opt, std::vector<Fit>& fits) {
  const Fit& fa = first.fits[first.out.best];
  const auto& runs_a = first.pulled[first.out.best];
  struct Second {
    std::size_t k;
    double amplitude, gain;
  };
  std::vector<Second> seconds;
  for (std::size_t k = 0; k < d.candidates.size(); ++k) {
    if (k == first.k || d.candidates[k].target == d.candidates[first.k].target) continue;
    std::vector<analysis::Recording> with;
    for (std::size_t c = 0; c < runs_a.size(); ++c) with.push_back(plus_change(runs_a[c], base_runs[c], probe_runs[k][c]));
    const Stacked s = stack(fa.curves, {with}, opt.nuisance);
    const auto& g = s.signatures.front();
    const double gg = dot(g, g);
    if (!(gg > 0)) continue;
    const auto [lo, hi] = d.candidates[k].amplitude_range();
    const double a = std::clamp(dot(g, s.residual) / gg, lo, hi);
    const double gain = 2 * a * dot(g, s.residual) - a * a * gg;
    if (a != 0.0 && gain > 0) seconds.push_back({k, a, gain});
  }
  std::stable_sort(seconds.begin(), seconds.end(), [](const Second& x, const Second& y) { return x.gain > y.gain; });
  if (seconds.size() > opt.confirm.pair_candidates) seconds.resize(opt.confirm.pair_candidates);
  const Candidate& ca = d.candidates[first.k];
  struct Pair {
    std::size_t k;
    double ua, ub;
    Fit fit;
    bool pulled = false;
  };
  std::vector<Pair> pairs;
  for (const auto& s : seconds) pairs.push_back({s.k, first.out.best_run().amplitude, s.amplitude, {}});
  // Rounds: each pair pulled at its amplitudes, then both amplitudes refitted together on real runs and
  // pulled again; the best run kept. Two effects that interact (roots that hold the plant while drag
  // grows with speed) are not untangled by refitting the second alone: with the first held at what it
  // confirmed alone, where it had to stand in for both, the second runs to its range's end. The step is
  // a secant in each amplitude: the first's chord from the base to its own run (scaled to the amplitude
  // it is pulled at), the second's from the first alone to the pair, both fitted to what the pair's run
  // leaves by least squares. A first candidate without a strength (its probe only) stays as it is.
  const double ua0 = first.out.best_run().amplitude;
  const bool first_moves = !ca.estimate_param.empty() && ua0 != 0.0;
  std::vector<Pair> best = pairs;
  for (int round = 0; round < std::max(opt.confirm.rounds, 1) && !pairs.empty(); ++round) {
    std::vector<pull::Variant> vs;
    for (const auto& p : pairs) vs.push_back(combine(ca.at(p.ua), d.candidates[p.k].at(p.ub)));
    const auto runs = run_batch(vs, d, base_runs, sim, opt, d.confirmation.simulations, d.confirmation.failures);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      Pair& p = pairs[i];
      if (runs[i].runs.empty()) continue;  // its pull failed: the pair keeps its best run so far
      p.fit = fit_runs(measured, runs[i], d, opt);
      p.pulled = true;
      if (!best[i].pulled || p.fit.rss < best[i].fit.rss) best[i] = p;
      const Stacked st = stack(p.fit.curves, {runs_a, base_runs}, opt.nuisance);
      const auto& s_a = st.signatures[0];  // the first alone (at ua0) - the pair
      const auto& s_0 = st.signatures[1];  // the base - the pair
      const double lambda = first_moves ? p.ua / ua0 : 1.0;
      std::vector<double> g_a(s_a.size()), g_b(s_a.size());
      for (std::size_t j = 0; j < s_a.size(); ++j) {
        g_a[j] = lambda * (s_a[j] - s_0[j]);            // what the first adds at p.ua
        g_b[j] = -(s_0[j] + lambda * (s_a[j] - s_0[j]));  // the pair - the first alone at p.ua
      }
      const double aa = dot(g_a, g_a), bb = dot(g_b, g_b), ab = dot(g_a, g_b);
      const double ar = dot(g_a, st.residual), br = dot(g_b, st.residual);
      double alpha = 0.0, beta = bb > 0 ? br / bb : 0.0;
      const double det = aa * bb - ab * ab;
      if (first_moves && det > 1e-9 * aa * bb) alpha = (ar * bb - br * ab) / det, beta = (br * aa - ar * ab) / det;
      const auto [alo, ahi] = ca.amplitude_range();
      const auto [blo, bhi] = d.candidates[p.k].amplitude_range();
      p.ua = std::clamp(p.ua * (1.0 + alpha), alo, ahi);
      p.ub = std::clamp(p.ub * (1.0 + beta), blo, bhi);
    }
  }
  for (auto& p : best) {
    if (!p.pulled) continue;
    const Candidate& cb = d.candidates[p.k];
    ConfirmedPair cp;
    cp.first = ca.name, cp.second = cb.name;
    cp.first_run = confirmed_run(p.ua, ca.value_at(p.ua), p.fit, opt.confirm);
    cp.second_run = confirmed_run(p.ub, cb.value_at(p.ub), p.fit, opt.confirm);
    cp.within_floor = p.fit.within(opt.confirm);
    d.confirmation.pairs.push_back(cp);
    fits.push_back(std::move(p.fit));
  }
}

/// The one candidate the verdict names among those within the floor: the least RSS, except that an
/// effect gives way to a parameter change within the evidence margin of it (the smaller change to the
/// model). nullptr when none is within the floor.
const Track* single_verdict(const std::vector<Track>& tracks, double margin) {
  const Track* best = nullptr;
  for (const auto& t : tracks)
    if (t.out.within_floor && (!best || t.out.best_run().rss < best->out.best_run().rss)) best = &t;
  if (!best || best->out.kind == CandidateKind::param) return best;
  for (const auto& t : tracks)
    if (t.out.within_floor && t.out.kind == CandidateKind::param &&
        t.out.best_run().rss < best->out.best_run().rss + margin)
      return &t;
  return best;
}

std::string estimate_text(const ConfirmedCandidate& c) {
  if (c.estimate_param.empty()) return "";
  return " at " + c.estimate_param + " = " + format_number("%.4g", c.best_run().estimate) +
         (c.unit.empty() || c.unit == "-" ? "" : " " + c.unit) + " (another bed alone: " +
         format_number("%.4g", c.estimate_low) + " to " + format_number("%.4g", c.estimate_high) + ")";
}

}  // namespace

std::vector<AlignedCurve> confirm(Diagnosis& d, const std::vector<analysis::Recording>& measured,
                                  const std::vector<analysis::Recording>& base_runs,
                                  const std::vector<std::vector<analysis::Recording>>& probe_runs,
                                  const analysis::CurveModel& sim, const DiagnoseOptions& opt) {
  Confirmation& cf = d.confirmation;
  cf = Confirmation{};
  const Fit base_fit = fit_runs(measured, base_runs, d, opt);
  double ff = 0, nn = 0, rr = 0;
  std::size_t n = 0;
  for (const auto& c : base_fit.curves)
    for (const auto& ch : c.channels)
      for (std::size_t i = 0; i < ch.t.size(); ++i, ++n) {
        ff += ch.weight(i) * ch.weight(i), nn += ch.noise * ch.noise;
        rr += (ch.measured[i] - ch.base[i]) * (ch.measured[i] - ch.base[i]);
      }
  const double dn = static_cast<double>(std::max<std::size_t>(n, 1));
  cf.floor_N = std::sqrt(ff / dn), cf.noise_N = std::sqrt(nn / dn), cf.base_rms_N = std::sqrt(rr / dn);
  cf.base_rms_ratio = base_fit.ratio;
  cf.base_band_ratio = base_fit.band_ratio, cf.base_band_hz = base_fit.band_hz;
  cf.verdict_floor_N = cf.floor_N;
  const ConfirmedRun base_run = confirmed_run(0.0, 0.0, base_fit, opt.confirm);
  auto& ex = d.explanation;
  const std::string floor_words = "a floor of " + format_number("%.2f", cf.floor_N) + " N (noise " +
                                  format_number("%.2f", cf.noise_N) + " N and the model's spread over " +
                                  std::to_string(d.spread.seeds.size()) + " beds)";
  if (base_fit.within(opt.confirm)) {
    ex.verdict = "none";
    ex.reason = "the model as it is leaves " + fit_text(base_run, opt.confirm) + ", " + floor_words +
                ": nothing to explain";
    cf.verdict_stands_on = "the model as it is";
    return base_fit.curves;
  }
  const std::vector<Track> tracks = confirm_candidates(d, measured, base_runs, probe_runs, sim, opt);
  for (const auto& t : tracks) cf.candidates.push_back(t.out);
  if (const Track* v = single_verdict(tracks, opt.explain.evidence_margin)) {
    ex.verdict = v->out.name;
    if (v->out.kind == CandidateKind::effect) cf.verdict_effects = {v->out.name};
    ex.reason = v->out.name + estimate_text(v->out) + ", pulled, leaves " + fit_text(v->out.best_run(), opt.confirm) +
                " (the model as it is: " + fit_text(base_run, opt.confirm) + "; " + floor_words + ")";
    cf.verdict_stands_on = v->out.name + estimate_text(v->out);
    cf.verdict_floor_N = v->out.best_run().floor_N;
    return v->fits[v->out.best].curves;
  }
  if (tracks.empty()) {
    ex.verdict = "unexplained";
    ex.reason = "the model leaves " + fit_text(base_run, opt.confirm) + " (" + floor_words +
                ") and no candidate's signature fits the residual";
    cf.verdict_stands_on = "the model as it is";
    return base_fit.curves;
  }
  const Track& first = tracks.front();
  std::vector<Fit> pair_fits;
  confirm_pairs(d, first, measured, base_runs, probe_runs, sim, opt, pair_fits);
  std::size_t best_pair = cf.pairs.size();
  for (std::size_t i = 0; i < cf.pairs.size(); ++i)
    if (best_pair == cf.pairs.size() || cf.pairs[i].first_run.rss < cf.pairs[best_pair].first_run.rss) best_pair = i;
  const double first_rss = first.out.best_run().rss;
  if (best_pair < cf.pairs.size() && cf.pairs[best_pair].within_floor &&
      cf.pairs[best_pair].first_run.rss + opt.explain.evidence_margin < first_rss) {
    const ConfirmedPair& p = cf.pairs[best_pair];
    ex.verdict = p.first + "+" + p.second;
    for (const auto& nm : {p.first, p.second})
      if (nm.rfind("param:", 0) != 0) cf.verdict_effects.push_back(nm);
    ex.reason = p.first + " and " + p.second + ", pulled together, leave " + fit_text(p.first_run, opt.confirm) +
                " (" + p.first + " alone: " + fit_text(first.out.best_run(), opt.confirm) + "; " + floor_words + ")";
    cf.verdict_stands_on = ex.verdict;
    cf.verdict_floor_N = p.first_run.floor_N;
    std::vector<AlignedCurve> out = pair_fits[best_pair].curves;
    std::stable_sort(cf.pairs.begin(), cf.pairs.end(),
                     [](const ConfirmedPair& a, const ConfirmedPair& b) { return a.first_run.rss < b.first_run.rss; });
    return out;
  }
  // Not explained: the best partial explanation beside the verdict, and the residual after it.
  const bool pair_better = best_pair < cf.pairs.size() && cf.pairs[best_pair].first_run.rss < first_rss;
  ex.verdict = "unexplained";
  std::vector<AlignedCurve> out;
  if (pair_better) {
    const ConfirmedPair& p = cf.pairs[best_pair];
    cf.best_partial = p.first + "+" + p.second;
    ex.reason = "no candidate, alone or in pairs, brings the model within the floor: the best, " + cf.best_partial +
                ", leaves " + fit_text(p.first_run, opt.confirm);
    out = pair_fits[best_pair].curves;
    cf.verdict_floor_N = p.first_run.floor_N;
  } else {
    cf.best_partial = first.out.name;
    ex.reason = "no candidate, alone or in pairs, brings the model within the floor: the best, " + first.out.name +
                estimate_text(first.out) + ", leaves " + fit_text(first.out.best_run(), opt.confirm);
    out = first.fits[first.out.best].curves;
    cf.verdict_floor_N = first.out.best_run().floor_N;
  }
  ex.reason += " (the model as it is: " + fit_text(base_run, opt.confirm) + "; " + floor_words + ")";
  cf.verdict_stands_on = cf.best_partial;
  std::stable_sort(cf.pairs.begin(), cf.pairs.end(),
                   [](const ConfirmedPair& a, const ConfirmedPair& b) { return a.first_run.rss < b.first_run.rss; });
  return out;
}

}  // namespace plantdem::diagnosis
