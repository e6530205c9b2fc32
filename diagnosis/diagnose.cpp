// Signatures, the explained residual and the verdict (see diagnose.hpp for the rationale).
#include "diagnosis/diagnose.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>

#include "analysis/phases.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::diagnosis {

using support::format_number;

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

namespace {

/// Removes from `v` (within [begin, begin+size)) its projection on the orthonormal columns `q`.
void project_out(std::vector<double>& v, const std::vector<std::vector<double>>& q, std::size_t begin) {
  for (const auto& c : q) {
    double p = 0;
    for (std::size_t i = 0; i < c.size(); ++i) p += c[i] * v[begin + i];
    for (std::size_t i = 0; i < c.size(); ++i) v[begin + i] -= p * c[i];
  }
}

/// Orthonormal basis (Gram-Schmidt) of the block's nuisance, whitened like the block (each sample divided by
/// its floor): a constant (the zero offset), the base curve's slope (the time shift), a linear drift of
/// the zero, and mains hum (a sine and a cosine per frequency the sampling resolves over at least five
/// periods).
std::vector<std::vector<double>> nuisance_basis(const AlignedChannel& ch, const Nuisance& nu) {
  const std::size_t n = ch.t.size();
  std::vector<std::vector<double>> raw;
  if (n < 2) return {};
  raw.emplace_back(n, 1.0);
  std::vector<double> slope(n, 0.0);
  const auto sm = analysis::smooth(analysis::Series{ch.t, ch.base}, 0.01);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 >= n ? n - 1 : i + 1;
    slope[i] = b > a ? (sm[b] - sm[a]) / (ch.t[b] - ch.t[a]) : 0.0;
  }
  raw.push_back(std::move(slope));
  const double t0 = ch.t.front(), span = ch.t.back() - ch.t.front();
  if (nu.drift && span > 0) {
    std::vector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = (ch.t[i] - t0) / span;
    raw.push_back(std::move(d));
  }
  const double dt = span / static_cast<double>(n - 1);
  for (double f : nu.hum) {
    if (!(f > 0) || !(dt * f < 0.4) || span * f < 5.0) continue;  // unresolved, or too few periods
    std::vector<double> sn(n), cs(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double ph = 2.0 * std::numbers::pi * f * (ch.t[i] - t0);
      sn[i] = std::sin(ph), cs[i] = std::cos(ph);
    }
    raw.push_back(std::move(sn));
    raw.push_back(std::move(cs));
  }
  for (auto& c : raw)
    for (std::size_t i = 0; i < n; ++i) c[i] /= std::max(ch.weight(i), 1e-300);
  std::vector<std::vector<double>> q;
  for (auto& c : raw) {
    const double norm0 = std::sqrt(dot(c, c));
    for (const auto& e : q) {
      const double p = dot(c, e);
      for (std::size_t i = 0; i < n; ++i) c[i] -= p * e[i];
    }
    const double norm = std::sqrt(dot(c, c));
    if (!(norm > 1e-9 * norm0) || norm0 == 0.0) continue;  // flat base, or a column the others span
    for (auto& v : c) v /= norm;
    q.push_back(std::move(c));
  }
  return q;
}

/// Lawson-Hanson on the normal equations G x = c, x >= 0.
Eigen::VectorXd nnls_gram(const Eigen::MatrixXd& g, const Eigen::VectorXd& c) {
  const auto m = static_cast<int>(c.size());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  std::vector<bool> passive(static_cast<std::size_t>(m), false);
  const double tol = 1e-12 * std::max(1.0, c.cwiseAbs().maxCoeff());
  for (int outer = 0; outer < 3 * m + 10; ++outer) {
    const Eigen::VectorXd w = c - g * x;
    int j = -1;
    double best = tol;
    for (int i = 0; i < m; ++i)
      if (!passive[static_cast<std::size_t>(i)] && w[i] > best) best = w[i], j = i;
    if (j < 0) break;
    passive[static_cast<std::size_t>(j)] = true;
    for (int inner = 0; inner < 3 * m + 10; ++inner) {
      std::vector<int> p;
      for (int i = 0; i < m; ++i)
        if (passive[static_cast<std::size_t>(i)]) p.push_back(i);
      const auto np = static_cast<int>(p.size());
      Eigen::MatrixXd gp(np, np);
      Eigen::VectorXd cp(np);
      for (int a = 0; a < np; ++a) {
        cp[a] = c[p[static_cast<std::size_t>(a)]];
        for (int b = 0; b < np; ++b) gp(a, b) = g(p[static_cast<std::size_t>(a)], p[static_cast<std::size_t>(b)]);
      }
      const Eigen::VectorXd zp = gp.completeOrthogonalDecomposition().solve(cp);
      Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
      for (int a = 0; a < np; ++a) z[p[static_cast<std::size_t>(a)]] = zp[a];
      bool feasible = true;
      for (int i : p) feasible = feasible && z[i] > 0;
      if (feasible) {
        x = z;
        break;
      }
      double alpha = 1.0;
      for (int i : p)
        if (z[i] <= 0) alpha = std::min(alpha, x[i] / (x[i] - z[i]));
      x += alpha * (z - x);
      for (int i : p)
        if (x[i] <= 1e-15) passive[static_cast<std::size_t>(i)] = false, x[i] = 0.0;
    }
  }
  return x;
}

/// The base run plus `a` times the candidate's change, on the base run's times: the model the candidate
/// proposes, for aligning the measured curve against it.
analysis::Recording combined(const analysis::Recording& base, const analysis::Recording& cand, double a) {
  analysis::Recording r = base;
  for (auto& [q, y] : r.channels) {
    if (!cand.has(q)) continue;
    const auto c = analysis::resample(cand.series(q), base.t);
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += a * (c[i] - y[i]);
  }
  return r;
}

}  // namespace

AlignedCurve align_curve(const analysis::Recording& measured, const analysis::Recording& base,
                         const analysis::CompareOptions& opt) {
  const analysis::CurveComparison cc = analysis::compare_curve(measured, base, opt);
  AlignedCurve a;
  a.source = measured.source;
  a.condition = measured.condition;
  a.shift = cc.shift;
  a.phases = cc.phases;
  a.t_pull = cc.phases.t_pull;
  for (const auto& ch : cc.channels) {
    AlignedChannel c;
    c.quantity = ch.quantity;
    c.t = ch.measured.t;
    c.measured = ch.measured.y;
    c.base = ch.simulated.y;
    c.scale = ch.scale;
    c.noise = std::max(ch.noise, 1e-4 * ch.scale);
    if (!(c.noise > 0)) c.noise = 1e-12;
    a.channels.push_back(std::move(c));
  }
  if (a.channels.empty())
    throw InputError(measured.source, "shares no force channel with the simulation (" + base.source + ")",
                     "give F_L_N (or F_L1_N and F_L2_N) in the measured file");
  return a;
}

std::vector<double> signature_on(const AlignedChannel& ch, const analysis::Recording& candidate) {
  if (!candidate.has(ch.quantity))
    throw InputError(candidate.source, "simulated run has no " + ch.quantity + " channel",
                     "simulate with the standard sensors (F_L, F_C)");
  std::vector<double> s = analysis::resample(candidate.series(ch.quantity), ch.t);
  for (std::size_t i = 0; i < s.size(); ++i) s[i] -= ch.base[i];
  return s;
}

double Stacked::chi2_per_sample() const {
  const std::size_t dof = residual.size() > nuisance ? residual.size() - nuisance : 1;
  return dot(residual, residual) / static_cast<double>(dof);
}

Stacked stack(const std::vector<AlignedCurve>& curves, const std::vector<std::vector<analysis::Recording>>& sims,
              const Nuisance& nuisance) {
  Stacked st;
  st.signatures.resize(sims.size());
  for (std::size_t ci = 0; ci < curves.size(); ++ci) {
    const auto& cv = curves[ci];
    for (std::size_t hi = 0; hi < cv.channels.size(); ++hi) {
      const auto& ch = cv.channels[hi];
      Stacked::Block b{ci, hi, st.residual.size(), ch.t.size(), ch.noise};
      for (std::size_t i = 0; i < ch.t.size(); ++i) st.residual.push_back((ch.measured[i] - ch.base[i]) / ch.weight(i));
      for (std::size_t k = 0; k < sims.size(); ++k) {
        if (cv.condition_index >= sims[k].size())
          throw InputError(cv.source, "no simulated run for its condition " + cv.condition.label(true),
                           "simulate every measured condition");
        const auto s = signature_on(ch, sims[k][cv.condition_index]);
        for (std::size_t i = 0; i < s.size(); ++i) st.signatures[k].push_back(s[i] / ch.weight(i));
      }
      if (nuisance.enabled) {
        const auto q = nuisance_basis(ch, nuisance);
        project_out(st.residual, q, b.begin);
        for (auto& s : st.signatures) project_out(s, q, b.begin);
        st.nuisance += q.size();
      }
      st.blocks.push_back(b);
    }
  }
  return st;
}

std::vector<double> nnls(const std::vector<std::vector<double>>& columns, const std::vector<double>& b) {
  const auto m = static_cast<int>(columns.size());
  Eigen::MatrixXd g(m, m);
  Eigen::VectorXd c(m);
  for (int i = 0; i < m; ++i) {
    c[i] = dot(columns[static_cast<std::size_t>(i)], b);
    for (int j = 0; j < m; ++j) g(i, j) = dot(columns[static_cast<std::size_t>(i)], columns[static_cast<std::size_t>(j)]);
  }
  const Eigen::VectorXd x = nnls_gram(g, c);
  return std::vector<double>(x.data(), x.data() + x.size());
}

namespace {

/// Candidate `k` fitted alone by one amplitude within its physical range: the fit's gain, its score and
/// its share of each curve's residual.
RankEntry rank_candidate(const Stacked& data, const std::vector<Candidate>& candidates, std::size_t k,
                         const ExplainOptions& opt, const std::vector<Stacked>* own, double rss0,
                         double ln_n) {
  const auto& r = data.residual;
  const auto& cand = candidates[k];
  // The candidate's own alignment counts only where it keeps most of the base's samples: a shift that
  // leaves a short overlap would compare the RSS of a few samples with the RSS0 of all of them.
  const bool has_own = own && k < own->size() && !(*own)[k].signatures.empty() &&
                       10 * (*own)[k].residual.size() >= 9 * r.size();
  const Stacked& src = has_own ? (*own)[k] : data;
  const auto& s = has_own ? src.signatures.front() : data.signatures[k];
  const auto& rk = src.residual;
  // Sums over the own alignment's samples, scaled to the base's count so they compare with RSS0.
  const double scale = rk.empty() ? 1.0 : static_cast<double>(r.size()) / static_cast<double>(rk.size());
  RankEntry e;
  e.name = cand.name;
  e.kind = cand.kind;
  const double ss = scale * dot(s, s), sr = scale * dot(s, rk);
  // Least squares within the candidate's physical range (a parameter cannot explain a residual by a
  // change far outside it).
  const auto [a_lo, a_hi] = cand.amplitude_range();
  const double a = std::clamp(ss > 0 ? sr / ss : 0.0, a_lo, a_hi);
  e.amplitude = a;
  // RSS0 of the base alignment minus the candidate's RSS in its own alignment: the amplitude's gain
  // there plus what the realignment gained. The base alignment maximises r, not the fit, so a
  // realignment can fit the base itself better; that gain is the candidate's only where its own
  // amplitude is significant in that alignment (the shift it makes right), never by itself.
  const double gain = 2 * a * sr - a * a * ss, shift_gain = rss0 - scale * dot(rk, rk);
  e.delta_chi2 = gain + (gain > ln_n ? shift_gain : std::min(0.0, shift_gain));
  e.explained_fraction = rss0 > 0 ? e.delta_chi2 / rss0 : 0.0;
  e.score = e.delta_chi2 - e.fitted_parameters * ln_n;
  e.delta_aic = e.delta_chi2 - 2.0 * e.fitted_parameters;
  e.beats_noise = e.score > 0 && e.explained_fraction >= opt.min_explained;
  e.estimate_param = cand.estimate_param;
  e.unit = cand.unit;
  e.estimate = cand.estimate(a);
  e.probe_value = cand.probe_value;
  e.null_value = cand.null_value;
  // Per measured curve: the same amplitude, the curve's own blocks.
  std::map<std::size_t, std::pair<double, double>> per;  // curve -> (rr, rss)
  for (const auto& b : src.blocks) {
    auto& [rr, rs] = per[b.curve];
    for (std::size_t i = b.begin; i < b.begin + b.size; ++i) {
      const double d = rk[i] - a * s[i];
      rr += rk[i] * rk[i], rs += d * d;
    }
  }
  for (const auto& [_, v] : per) e.explained_by_curve.push_back(v.first > 0 ? 1.0 - v.second / v.first : 0.0);
  return e;
}

/// The verdict: the best effect where it beats every parameter change by the evidence margin, else the
/// best parameter change, else none, each with its reason in words.
void give_verdict(Explanation& ex, const ExplainOptions& opt) {
  const RankEntry* best_effect = nullptr;
  const RankEntry* best_param = nullptr;
  double max_param_score = -std::numeric_limits<double>::infinity();
  for (const auto& e : ex.ranking) {
    if (e.kind == CandidateKind::param) {
      max_param_score = std::max(max_param_score, e.score);
      if (!best_param && e.beats_noise) best_param = &e;
    } else if (!best_effect && e.beats_noise) {
      best_effect = &e;
    }
  }
  auto pct = [](double f) { return format_number("%.0f %%", 100.0 * f); };
  if (best_effect && best_effect->score > max_param_score + opt.evidence_margin) {
    ex.verdict = best_effect->name;
    ex.reason = best_effect->name + " explains " + pct(best_effect->explained_fraction) +
                " of the residual (delta BIC " + format_number("%.1f", best_effect->score) +
                "), more than any parameter change";
  } else if (best_param) {
    ex.verdict = best_param->name;
    ex.reason = "a change of " + best_param->estimate_param + " explains " +
                pct(best_param->explained_fraction) + " of the residual (delta BIC " +
                format_number("%.1f", best_param->score) + ")" +
                (best_effect ? "; the best effect, " + best_effect->name + ", does not beat it by " +
                                   format_number("%.0f", opt.evidence_margin)
                             : std::string());
  } else {
    ex.verdict = "none";
    if (best_effect)
      ex.reason = "no candidate explains the residual unambiguously: " + best_effect->name + " explains " +
                  pct(best_effect->explained_fraction) + " but a parameter change scores within " +
                  format_number("%.0f", opt.evidence_margin) + " of it";
    else if (!ex.ranking.empty())
      ex.reason = "no candidate explains the residual beyond the noise (best: " + ex.ranking.front().name +
                  ", " + pct(std::max(0.0, ex.ranking.front().explained_fraction)) + ", delta BIC " +
                  format_number("%.1f", ex.ranking.front().score) + ")";
    else
      ex.reason = "no candidates";
  }
}

/// The best candidate to add to `chosen` in the joint non-negative fit (a parameter enters as +s and
/// -s): its index (candidates.size() when none lowers the RSS below `rss_prev`), the RSS and the
/// coefficients of the chosen set with it.
std::size_t best_addition(const Stacked& joint, const std::vector<Candidate>& candidates,
                          const std::vector<std::size_t>& chosen, double rss_prev, double& best_rss,
                          std::vector<double>& best_coef) {
  const auto& jr = joint.residual;
  std::size_t best_k = candidates.size();
  best_rss = rss_prev;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (std::find(chosen.begin(), chosen.end(), k) != chosen.end()) continue;
    std::vector<std::size_t> set = chosen;
    set.push_back(k);
    std::vector<std::vector<double>> cols;
    std::vector<std::pair<std::size_t, double>> owner;  // column -> (candidate, sign)
    for (auto j : set) {
      cols.push_back(joint.signatures[j]);
      owner.emplace_back(j, 1.0);
      if (candidates[j].kind == CandidateKind::param) {
        auto neg = joint.signatures[j];
        for (auto& v : neg) v = -v;
        cols.push_back(std::move(neg));
        owner.emplace_back(j, -1.0);
      }
    }
    const auto x = nnls(cols, jr);
    std::vector<double> res = jr;
    for (std::size_t c = 0; c < cols.size(); ++c)
      for (std::size_t i = 0; i < res.size(); ++i) res[i] -= x[c] * cols[c][i];
    const double rss = dot(res, res);
    if (rss < best_rss) {
      best_rss = rss, best_k = k;
      best_coef.assign(set.size(), 0.0);
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const auto pos = std::find(set.begin(), set.end(), owner[c].first) - set.begin();
        best_coef[static_cast<std::size_t>(pos)] += owner[c].second * x[c];
      }
    }
  }
  return best_k;
}

/// Forward selection: candidates added one at a time to a joint fit while the BIC-like score improves.
std::vector<SelectionStep> forward_selection(const Stacked& joint, const std::vector<Candidate>& candidates,
                                             const ExplainOptions& opt, double rss0, double ln_n) {
  std::vector<SelectionStep> selection;
  const auto& jr = joint.residual;
  const double rss_start = dot(jr, jr);
  std::vector<std::size_t> chosen;
  double rss_prev = rss_start, score_prev = rss0 - rss_start;  // the alignment alone, no term yet
  while (chosen.size() < std::min(opt.max_terms, candidates.size())) {
    double best_rss = 0;
    std::vector<double> best_coef;
    const std::size_t best_k = best_addition(joint, candidates, chosen, rss_prev, best_rss, best_coef);
    if (best_k == candidates.size()) break;
    const double score = (rss0 - best_rss) - static_cast<double>(chosen.size() + 1) * ln_n;
    if (score <= score_prev) break;
    chosen.push_back(best_k);
    SelectionStep step;
    step.name = candidates[best_k].name;
    step.coefficient = best_coef.back();
    step.explained_fraction = rss0 > 0 ? 1.0 - best_rss / rss0 : 0.0;
    step.score = score;
    selection.push_back(step);
    rss_prev = best_rss, score_prev = score;
  }
  return selection;
}

}  // namespace

Explanation explain(const Stacked& data, const std::vector<Candidate>& candidates, const ExplainOptions& opt,
                    const std::vector<Stacked>* own, const Stacked* joint) {
  if (data.signatures.size() != candidates.size())
    throw StageError("diagnose", "signatures and candidates differ in number");
  Explanation ex;
  const auto& r = data.residual;
  const std::size_t n_eff = r.size() > data.nuisance ? r.size() - data.nuisance : 1;
  ex.samples = r.size();
  const double rss0 = dot(r, r);
  ex.residual_chi2_per_sample = rss0 / static_cast<double>(n_eff);
  const double ln_n = std::log(static_cast<double>(std::max<std::size_t>(n_eff, 2)));

  for (std::size_t k = 0; k < candidates.size(); ++k)
    ex.ranking.push_back(rank_candidate(data, candidates, k, opt, own, rss0, ln_n));
  std::stable_sort(ex.ranking.begin(), ex.ranking.end(),
                   [](const RankEntry& x, const RankEntry& y) { return x.score > y.score; });
  give_verdict(ex, opt);
  // Forward selection, joint non-negative fit (a parameter enters as +s and -s).
  if (!joint || joint->signatures.size() != candidates.size()) joint = &data;
  ex.selection = forward_selection(*joint, candidates, opt, rss0, ln_n);
  return ex;
}

void set_floors(AlignedCurve& c, const ModelSpread& spread) {
  for (auto& ch : c.channels) {
    ch.floor.resize(ch.t.size());
    for (std::size_t i = 0; i < ch.t.size(); ++i) {
      const double m = spread.at(c.condition_index, ch.quantity, ch.t[i]);
      ch.floor[i] = std::sqrt(ch.noise * ch.noise + m * m);
    }
  }
}

std::vector<AlignedCurve> align_all(const std::vector<analysis::Recording>& measured,
                                    const std::vector<analysis::Recording>& runs,
                                    const std::vector<analysis::PullCondition>& conditions,
                                    const ModelSpread& spread, const analysis::CompareOptions& opt) {
  std::vector<AlignedCurve> out;
  for (const auto& m : measured) {
    const auto it = std::find(conditions.begin(), conditions.end(), m.condition);
    if (it == conditions.end())
      throw StageError("diagnose", m.source + ": its condition is not among the simulated ones");
    const auto ci = static_cast<std::size_t>(it - conditions.begin());
    if (ci >= runs.size())
      throw StageError("diagnose", "no simulated run for condition " + m.condition.label(true));
    AlignedCurve a = align_curve(m, runs[ci], opt);
    a.condition_index = ci;
    set_floors(a, spread);
    out.push_back(std::move(a));
  }
  return out;
}

namespace {

/// The runs of a batch, `per` at a time: runs[k * per + c] as out[k][c].
std::vector<std::vector<analysis::Recording>> by_variant(const std::vector<analysis::Recording>& runs,
                                                         std::size_t first, std::size_t count, std::size_t per) {
  std::vector<std::vector<analysis::Recording>> out(count);
  for (std::size_t k = 0; k < count; ++k)
    out[k].assign(runs.begin() + static_cast<std::ptrdiff_t>(first + per * k),
                  runs.begin() + static_cast<std::ptrdiff_t>(first + per * (k + 1)));
  return out;
}

/// Each candidate in its own alignment: measured against base + a x signature, a refitted each round.
std::vector<Stacked> own_alignments(const std::vector<analysis::Recording>& measured, const Diagnosis& d,
                                    const Stacked& st, const std::vector<analysis::Recording>& base_runs,
                                    const std::vector<std::vector<analysis::Recording>>& sims,
                                    const DiagnoseOptions& opt,
                                    std::vector<std::vector<AlignedCurve>>& own_curves) {
  const auto& candidates = d.candidates;
  std::vector<Stacked> own(candidates.size());
  own_curves.assign(candidates.size(), {});
  for (std::size_t k = 0; k < candidates.size() && opt.realign_iterations > 0; ++k) {
    const auto& sk = st.signatures[k];
    const double ss = dot(sk, sk);
    const auto [a_lo, a_hi] = candidates[k].amplitude_range();
    double a = std::clamp(ss > 0 ? dot(sk, st.residual) / ss : 0.0, a_lo, a_hi);
    // A candidate with random draws of its own that the base's alignment reads as nothing may be there all
    // the same: 30 N of roots breaking in another order move the shift that aligns the bench with the
    // base, and in that alignment its mean signature can point the other way. It starts from its probe.
    // (Only such a candidate: for the others, a realignment fitted to the probe would pull the residual
    // towards a signature the bench does not hold.)
    if (a == 0.0 && a_lo <= 1.0 && 1.0 <= a_hi && draws_at_random(candidates[k].variant)) a = 1.0;
    for (int it = 0; it < opt.realign_iterations && a != 0.0; ++it) {
      std::vector<AlignedCurve> cur;
      for (std::size_t i = 0; i < measured.size(); ++i) {
        const std::size_t ci = d.curves[i].condition_index;
        AlignedCurve ac = align_curve(measured[i], combined(base_runs[ci], sims[k][ci], a), opt.compare);
        ac.condition_index = ci;
        for (auto& ch : ac.channels) ch.base = analysis::resample(base_runs[ci].series(ch.quantity), ch.t);
        set_floors(ac, d.spread);
        cur.push_back(std::move(ac));
      }
      own[k] = stack(cur, {sims[k]}, opt.nuisance);
      own_curves[k] = cur;
      const auto& s1 = own[k].signatures.front();
      const double s1s = dot(s1, s1);
      a = std::clamp(s1s > 0 ? dot(s1, own[k].residual) / s1s : 0.0, a_lo, a_hi);
    }
  }
  return own;
}

}  // namespace

Diagnosis diagnose(const std::vector<analysis::Recording>& measured, const pull::Variant& base,
                   const std::vector<Candidate>& candidates, const analysis::CurveModel& sim,
                   const DiagnoseOptions& opt) {
  if (measured.empty()) throw InputError("--measured", "no measured curve", "give at least one bench CSV");
  Diagnosis d;
  d.conditions = conditions_of(measured);
  d.candidates = candidates;
  const std::size_t nc = d.conditions.size();
  // One batch: the base, the base on every other bed (its spread), every candidate at its probe.
  std::vector<analysis::CurveJob> req;
  for (const auto& c : d.conditions) req.push_back(curve_job(base, c));
  for (const auto& v : on_beds(base, opt.spread_seeds))
    for (const auto& c : d.conditions) req.push_back(curve_job(v, c));
  for (const auto& cand : candidates)
    for (const auto& c : d.conditions) req.push_back(curve_job(cand.variant, c));
  // A candidate with random draws of its own is read as the base plus its expected change (the mean of its
  // pulls on every bed of the spread less the base's mean there; run_batch in confirm.cpp): its probe too,
  // so that its signature is not one bed's draw.
  std::vector<std::size_t> drawn;
  if (!opt.spread_seeds.empty())
    for (std::size_t k = 0; k < candidates.size(); ++k)
      if (draws_at_random(candidates[k].variant)) {
        drawn.push_back(k);
        for (const auto& v : on_beds(candidates[k].variant, opt.spread_seeds))
          for (const auto& c : d.conditions) req.push_back(curve_job(v, c));
      }
  d.simulations = req.size();
  const auto runs = sim.run(req);
  if (runs.size() != req.size())
    throw StageError("diagnose", "the simulator returned " + std::to_string(runs.size()) + " runs for " +
                                     std::to_string(req.size()) + " requests");
  const std::vector<analysis::Recording> base_runs(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(nc));
  const auto realisations = by_variant(runs, 0, 1 + opt.spread_seeds.size(), nc);
  std::vector<std::uint64_t> seeds = {base.bed_seed};
  seeds.insert(seeds.end(), opt.spread_seeds.begin(), opt.spread_seeds.end());
  d.spread = model_spread(realisations, seeds, d.conditions, opt.compare);
  d.base_mean = mean_of_realisations(realisations, opt.compare);
  d.curves = align_all(measured, base_runs, d.conditions, d.spread, opt.compare);
  auto sims = by_variant(runs, nc * (1 + opt.spread_seeds.size()), candidates.size(), nc);
  std::size_t next = nc * (1 + opt.spread_seeds.size() + candidates.size());
  for (const auto k : drawn) {
    auto real = by_variant(runs, next, opt.spread_seeds.size(), nc);
    next += nc * opt.spread_seeds.size();
    real.insert(real.begin(), sims[k]);
    sims[k] = with_expected_change(base_runs, mean_of_realisations(real, opt.compare), d.base_mean);
  }
  const Stacked st = stack(d.curves, sims, opt.nuisance);

  std::vector<std::vector<AlignedCurve>> own_curves;
  const std::vector<Stacked> own = own_alignments(measured, d, st, base_runs, sims, opt, own_curves);
  d.explanation = explain(st, candidates, opt.explain, &own);
  // The joint fit in the best candidate's alignment, so its fractions compare with the ranking's.
  if (!d.explanation.ranking.empty()) {
    const auto top = static_cast<std::size_t>(
        std::find_if(candidates.begin(), candidates.end(),
                     [&](const Candidate& c) { return c.name == d.explanation.ranking.front().name; }) -
        candidates.begin());
    if (top < candidates.size() && !own_curves[top].empty()) {
      const Stacked joint = stack(own_curves[top], sims, opt.nuisance);
      d.explanation = explain(st, candidates, opt.explain, &own, &joint);
    }
  }
  // What another bed alone reads as each candidate: every other realisation of the base taken as a bench.
  std::vector<double> sd(candidates.size(), 0.0);
  for (std::size_t r = 1; r < realisations.size(); ++r) {
    std::vector<AlignedCurve> as_bench;
    for (std::size_t c = 0; c < nc; ++c) {
      AlignedCurve a = align_curve(realisations[r][c], base_runs[c], opt.compare);
      a.condition_index = c;
      set_floors(a, d.spread);
      as_bench.push_back(std::move(a));
    }
    const Stacked sr = stack(as_bench, sims, opt.nuisance);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const double ss = dot(sr.signatures[k], sr.signatures[k]);
      const double a = ss > 0 ? dot(sr.signatures[k], sr.residual) / ss : 0.0;
      sd[k] += a * a / static_cast<double>(realisations.size() - 1);
    }
  }
  for (auto& e : d.explanation.ranking)
    for (std::size_t k = 0; k < candidates.size(); ++k)
      if (candidates[k].name == e.name) e.amplitude_sd = std::sqrt(sd[k]);
  d.screening_verdict = d.explanation.verdict;
  d.residual = describe_residual(d.curves);
  d.residual_after_model = "the model as it is";
  if (opt.confirm.enabled) {
    const std::vector<AlignedCurve> after = confirm(d, measured, base_runs, sims, sim, opt);
    d.residual_after = describe_residual(after);
    d.residual_after_model = d.confirmation.verdict_stands_on;
  } else {
    d.residual_after = d.residual;
  }
  return d;
}

}  // namespace plantdem::diagnosis
