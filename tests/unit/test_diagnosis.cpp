// The diagnosis core on closed-form curves (tests/unit/diagnosis_fixtures.hpp): the hidden candidate
// ranks first, a parameter change is named as one, pure noise gives "none", the residual is described,
// add-effect's calibration finds a known answer, and the ledger keeps every version.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "diagnosis/calibrate.hpp"
#include "diagnosis/diagnose.hpp"
#include "diagnosis/ledger.hpp"
#include "diagnosis_fixtures.hpp"
#include "solver/error.hpp"

namespace plantdem::diagnosis {
namespace {

using testing::bench_curve;
using testing::fake_simulator;

constexpr double kNoise = 0.3;  // N, bench noise sigma of the synthetic curves

std::vector<analysis::Recording> bench(const pull::Variant& truth, unsigned seed = 1) {
  std::vector<analysis::Recording> m;
  for (double s : {0.1, 0.3, 0.5}) m.push_back(bench_curve(truth, s, kNoise, seed++));
  return m;
}

std::vector<Candidate> all_candidates() {
  auto c = effect_candidates({}, {}, {}, "--effects");
  auto p = param_candidates({}, testing::fake_params(), testing::fake_values());
  c.insert(c.end(), p.begin(), p.end());
  return c;
}

Diagnosis run(const std::vector<analysis::Recording>& measured) {
  const DiagnoseOptions opt;
  return diagnose(measured, {}, all_candidates(), fake_simulator(), opt);
}

const RankEntry& entry(const Diagnosis& d, const std::string& name) {
  for (const auto& e : d.explanation.ranking)
    if (e.name == name) return e;
  throw std::runtime_error("no ranking entry " + name);
}

TEST(Diagnosis, CandidatesCoverEveryEffectAndParameter) {
  const auto c = all_candidates();
  // Six effects of the table and the two fake model parameters.
  ASSERT_EQ(c.size(), 8u);
  // A probe switches the effect on with a strength away from its null, so the signature is not zero.
  for (const auto& k : c) EXPECT_NE(k.probe_value, k.null_value) << k.name;
  // An effect the model already carries is not a candidate.
  pull::Variant has_drag;
  has_drag.effects.push_back({"viscous_drag", {{"coefficient", 10.0}}});
  for (const auto& k : effect_candidates(has_drag, {}, {}, "--effects")) EXPECT_NE(k.name, "viscous_drag");
  EXPECT_THROW(effect_candidates({}, {"root_anchorage", "wind"}, {}, "--effects"), InputError);
}

TEST(Diagnosis, NnlsMatchesTheConstrainedOptimum) {
  // b = 2 a1 - 1 a2 exactly: unconstrained x = (2, -1); with x >= 0 the optimum is x2 = 0 and
  // x1 = <a1, b> / <a1, a1> (a1 and a2 are orthogonal here), to round-off.
  const std::vector<double> a1 = {1, 0, 1, 0}, a2 = {0, 1, 0, 1};
  std::vector<double> b(4);
  for (int i = 0; i < 4; ++i) b[i] = 2 * a1[i] - a2[i];
  const auto x = nnls({a1, a2}, b);
  EXPECT_NEAR(x[0], 2.0, 1e-12);
  EXPECT_NEAR(x[1], 0.0, 1e-12);
  // With both coefficients positive the solution is the least-squares one.
  for (int i = 0; i < 4; ++i) b[i] = 0.5 * a1[i] + 3 * a2[i] + (i == 0 ? 0.1 : 0.0);
  const auto y = nnls({a1, a2}, b);
  EXPECT_NEAR(y[0], 0.55, 1e-12);  // (0.6 + 0.5) / 2
  EXPECT_NEAR(y[1], 3.0, 1e-12);
}

TEST(Diagnosis, HiddenDragRanksFirstWithItsCoefficient) {
  pull::Variant truth;
  truth.effects.push_back({"viscous_drag", {{"coefficient", 20.0}}});
  const auto d = run(bench(truth));
  EXPECT_EQ(d.explanation.verdict, "viscous_drag") << d.explanation.reason;
  ASSERT_FALSE(d.explanation.ranking.empty());
  EXPECT_EQ(d.explanation.ranking.front().name, "viscous_drag");
  const auto& e = entry(d, "viscous_drag");
  // The fake is linear in c: residual = signature (c = 40) / 2 + noise. The drag signal (2-10 N over
  // hundreds of samples) against 0.3 N noise leaves more than 95 % explained and c within 3 %.
  EXPECT_GT(e.explained_fraction, 0.95);
  EXPECT_NEAR(e.estimate, 20.0, 0.6);
  // base, the base on 3 more beds (its spread), 8 candidates and the root fibres' probe (random draws of
  // their own) on the 3 more beds, at 3 speeds, one batch
  EXPECT_EQ(d.simulations, 3u * 15u);
  // The joint fit runs in the winner's alignment: its first step is the winner, explaining what the
  // ranking says it explains (to 2 %: the nuisance and the shift are shared).
  ASSERT_FALSE(d.explanation.selection.empty());
  EXPECT_EQ(d.explanation.selection.front().name, "viscous_drag");
  EXPECT_NEAR(d.explanation.selection.front().explained_fraction, e.explained_fraction, 0.02);
  // The noise is estimated from the data: second differences recover sigma within 15 %.
  for (const auto& c : d.curves) EXPECT_NEAR(c.channels.front().noise, kNoise, 0.15 * kNoise);
  // Drag grows with speed: the description says so.
  EXPECT_GT(d.residual.speed_slope, 0.0);
  bool said = false;
  for (const auto& s : d.residual.text) said = said || s.find("rate-dependent") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(Diagnosis, HiddenRootsRankFirst) {
  pull::Variant truth;
  truth.effects.push_back({"root_anchorage", {{"fibres", 35.0}}});
  const auto d = run(bench(truth, 7));
  EXPECT_EQ(d.explanation.verdict, "root_anchorage") << d.explanation.reason;
  // Linear in the fibre count from 0: the amplitude of the 20-fibre probe gives 35 within 3 %.
  EXPECT_NEAR(entry(d, "root_anchorage").estimate, 35.0, 1.05);
}

TEST(Diagnosis, HiddenCapillaryCohesionRanksFirst) {
  pull::Variant truth;
  truth.effects.push_back({"capillary_cohesion", {{"saturation", 0.05}}});
  const auto d = run(bench(truth, 11));
  EXPECT_EQ(d.explanation.verdict, "capillary_cohesion") << d.explanation.reason;
  // Within 10 %: the cohesion acts right at the start of the pull, where the time shift (re-estimated
  // against the fitted model) and the nuisance slope trade off with it; elsewhere the estimate is
  // noise-limited (drag, roots: 3 %).
  EXPECT_NEAR(entry(d, "capillary_cohesion").estimate, 0.05, 0.005);
}

TEST(Diagnosis, ParameterChangeIsNamedAsParameter) {
  pull::Variant truth;
  truth.params["X3"] = 1.2 * 6.65e6;
  const auto d = run(bench(truth, 21));
  EXPECT_EQ(d.explanation.verdict, "param:X3") << d.explanation.reason;
  // Log coordinates: 1.25^a = 1.2 for the linear fake, so X3 comes back within 2 %.
  EXPECT_NEAR(entry(d, "param:X3").estimate / (1.2 * 6.65e6), 1.0, 0.02);
  // The residual follows the anchorage force, which the description reports as a scaled term.
  EXPECT_GT(d.residual.force_correlation, 0.5);
}

TEST(Diagnosis, PureNoiseGivesNone) {
  const auto d = run(bench({}, 31));
  EXPECT_EQ(d.explanation.verdict, "none") << d.explanation.reason;
  // Chance alignment of noise with a signature explains of order 1/n of the residual: under 5 %.
  for (const auto& e : d.explanation.ranking) {
    EXPECT_LT(e.explained_fraction, 0.05) << e.name;
    EXPECT_FALSE(e.beats_noise) << e.name;
  }
  // chi^2 per sample of a residual that is noise: 1 within 15 % (noise estimate and nuisance fit).
  EXPECT_NEAR(d.explanation.residual_chi2_per_sample, 1.0, 0.15);
  EXPECT_TRUE(d.explanation.selection.empty());
  for (const auto& e : d.explanation.ranking) EXPECT_EQ(e.amplitude_sd, 0.0) << e.name;  // one bed for all
  bool within = false;
  for (const auto& s : d.residual.text) within = within || s.find("within the noise") != std::string::npos;
  EXPECT_TRUE(within);
}

namespace {

/// A residual that is 5 x a sine, and two candidates whose signatures are that sine (noise sigma 1).
Stacked five_times_the_signature() {
  Stacked st;
  const std::size_t n = 400;
  std::vector<double> shape(n);
  for (std::size_t i = 0; i < n; ++i) shape[i] = std::sin(static_cast<double>(i) * 0.05);
  st.residual = shape;
  for (auto& v : st.residual) v *= 5.0;
  st.signatures = {shape, shape};
  st.blocks.push_back({0, 0, 0, n, 1.0});
  return st;
}

}  // namespace

TEST(Diagnosis, EffectMustBeatEveryParameter) {
  // Only the X3 signature exists among the candidates as an effect would look, and an effect whose
  // signature is the same shape as a parameter's cannot win: explain() on hand-made signatures.
  const Stacked st = five_times_the_signature();
  Candidate eff, prm;
  eff.name = "viscous_drag", eff.kind = CandidateKind::effect;
  prm.name = "param:X3", prm.kind = CandidateKind::param, prm.estimate_param = "X3";
  const auto ex = explain(st, {eff, prm}, {});
  // Equal signatures give equal scores: the effect does not beat the parameter by the margin.
  EXPECT_EQ(ex.verdict, "param:X3");
}

TEST(Diagnosis, AParameterExplainsOnlyWhatItsRangeAllows) {
  // The residual is 5 x the parameter's probe signature, but its range allows 2 x at most (null 1.0,
  // probe 1.25, range 0.5-1.5): it explains 1 - (3/5)^2 = 64 %, the effect (unbounded above) 100 %.
  const Stacked st = five_times_the_signature();
  Candidate eff, prm;
  eff.name = "viscous_drag", eff.kind = CandidateKind::effect;
  prm.name = "param:mu", prm.kind = CandidateKind::param, prm.estimate_param = "mu";
  prm.null_value = 1.0, prm.probe_value = 1.25, prm.min = 0.5, prm.max = 1.5;
  const auto ex = explain(st, {eff, prm}, {});
  EXPECT_EQ(ex.verdict, "viscous_drag") << ex.reason;
  for (const auto& e : ex.ranking)
    if (e.name == "param:mu") {
      EXPECT_NEAR(e.amplitude, 2.0, 1e-12);
      EXPECT_NEAR(e.explained_fraction, 0.64, 1e-9);  // exact algebra: only round-off
      EXPECT_NEAR(e.estimate, 1.5, 1e-12);
    }
}

TEST(Diagnosis, ARealignmentAloneIsNoCandidatesCredit) {
  // The candidate's own alignment fits the base far better than the base alignment did (residual
  // 5 x the sine there, 0.1 x a cosine in its own), but its signature points the wrong way (an effect
  // cannot enter with a negative amplitude): it explains nothing, not the 99.96 % the realignment
  // gained; the parameter (no realignment) explains all of it.
  const Stacked st = five_times_the_signature();
  std::vector<Stacked> own(2);
  own[0] = st;
  for (std::size_t i = 0; i < own[0].residual.size(); ++i) {
    own[0].residual[i] = 0.1 * std::cos(static_cast<double>(i) * 0.05);
    own[0].signatures[0][i] = -own[0].residual[i];
  }
  own[0].signatures.resize(1);
  Candidate eff, prm;
  eff.name = "capillary_cohesion", eff.kind = CandidateKind::effect;
  prm.name = "param:X3", prm.kind = CandidateKind::param, prm.estimate_param = "X3";
  const auto ex = explain(st, {eff, prm}, {}, &own);
  for (const auto& e : ex.ranking)
    if (e.name == "capillary_cohesion") {
      EXPECT_EQ(e.amplitude, 0.0);
      EXPECT_NEAR(e.explained_fraction, 0.0, 1e-12);
    }
  EXPECT_EQ(ex.verdict, "param:X3") << ex.reason;
}

TEST(Diagnosis, ForwardSelectionFindsACombination) {
  // Residual = 2 s1 + 0.5 s2 + unit-variance noise, s1 and s2 independent sines of unit RMS over 2000
  // samples, s3 a third shape not in it: the joint fit picks s1 then s2 (in that order, by size), stops
  // before s3 (no BIC gain), and recovers the coefficients to a few noise standard errors (1/sqrt(1000)).
  const std::size_t n = 2000;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  Stacked st;
  std::vector<double> s1(n), s2(n), s3(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) / static_cast<double>(n);
    s1[i] = std::sqrt(2.0) * std::sin(2 * std::numbers::pi * 3 * x);
    s2[i] = std::sqrt(2.0) * std::sin(2 * std::numbers::pi * 7 * x);
    s3[i] = std::sqrt(2.0) * std::sin(2 * std::numbers::pi * 11 * x);
    st.residual.push_back(2.0 * s1[i] + 0.5 * s2[i] + g(rng));
  }
  st.signatures = {s1, s2, s3};
  st.blocks.push_back({0, 0, 0, n, 1.0});
  std::vector<Candidate> c(3);
  c[0].name = "a", c[1].name = "b", c[2].name = "c";
  const auto ex = explain(st, c, {});
  ASSERT_EQ(ex.selection.size(), 2u);
  EXPECT_EQ(ex.selection[0].name, "a");
  EXPECT_EQ(ex.selection[1].name, "b");
  EXPECT_NEAR(ex.selection[1].coefficient, 0.5, 4.0 / std::sqrt(1000.0));
  // 4.25 of the residual's ~5.25 mean square is explained.
  EXPECT_NEAR(ex.selection[1].explained_fraction, 4.25 / 5.25, 0.03);
}

TEST(Diagnosis, EstimatesFollowTheProbeCoordinates) {
  Candidate lin, lg;
  lin.estimate_param = "coefficient", lin.null_value = 0, lin.probe_value = 40, lin.min = 0, lin.max = 200;
  EXPECT_DOUBLE_EQ(lin.estimate(0.5), 20.0);
  EXPECT_DOUBLE_EQ(lin.estimate(10.0), 200.0);  // clamped to the range
  lg.estimate_param = "cutoff", lg.null_value = 5000, lg.probe_value = 20, lg.min = 1, lg.max = 5000, lg.log_scale = true;
  EXPECT_NEAR(lg.estimate(0.5), std::sqrt(5000.0 * 20.0), 1e-9);  // half-way in log: the geometric mean
  // A lag's size goes as tau = 1 / (2 pi f_c): amplitude 4/3 of a 20 Hz probe is a 15 Hz cut-off (from a
  // null of 5 kHz: 1 / (1/5000 + (4/3) (1/20 - 1/5000))), and the amplitude range is 0 (5 kHz) up to 1 Hz.
  Candidate inv = lg;
  inv.inverse = true;
  EXPECT_NEAR(inv.estimate(4.0 / 3.0), 1.0 / (1.0 / 5000 + (4.0 / 3.0) * (1.0 / 20 - 1.0 / 5000)), 1e-9);
  EXPECT_NEAR(inv.estimate(4.0 / 3.0), 15.0, 0.02);
  EXPECT_DOUBLE_EQ(inv.estimate(1e6), 1.0);  // clamped to the range
  inv.kind = CandidateKind::effect;
  const auto [lo, hi] = inv.amplitude_range();
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_NEAR(inv.estimate(hi), 1.0, 1e-9);
}

TEST(Diagnosis, SpectrumFindsAPeriodicResidual) {
  // A 30 Hz, 1 N sine on 0.3 N noise: the strongest peak lies within one bin (1000 Hz / 2048) of 30 Hz.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, kNoise);
  AlignedCurve c;
  c.condition.pull_speed = 0.3;
  AlignedChannel ch;
  ch.quantity = "F_L";
  for (int i = 0; i < 1500; ++i) {
    const double t = i * 1e-3;
    ch.t.push_back(t);
    ch.base.push_back(10.0);
    ch.measured.push_back(10.0 + std::sin(2 * std::numbers::pi * 30.0 * t) + g(rng));
  }
  ch.noise = kNoise, ch.scale = 11.0;
  c.channels.push_back(ch);
  const auto d = describe_residual({c});
  ASSERT_FALSE(d.peaks.empty());
  EXPECT_NEAR(d.peaks.front().frequency, 30.0, 1000.0 / 2048);
  EXPECT_GT(d.mid_fraction, 0.5);  // the sine holds 0.5 N^2 of ~0.59 N^2
}

// ---- Another bed: the model's spread, confirmation by real runs, pairs, unexplained ----

/// Bench curves of `truth` at 0.1, 0.3 and 0.5 m/s with the closed form's bed term (truth.bed_seed: the
/// bench's bed), optionally with `extra` (N, at time t) added to F_L.
std::vector<analysis::Recording> bench_on_bed(const pull::Variant& truth, unsigned seed,
                                              const std::function<double(double)>& extra = {}) {
  std::vector<analysis::Recording> m;
  for (double s : {0.1, 0.3, 0.5}) {
    auto r = testing::bench_curve(truth, s, kNoise, seed++, 0.0123, 0.7, true);
    if (extra)
      for (std::size_t i = 0; i < r.t.size(); ++i) r.channels["F_L"][i] += extra(r.t[i]);
    m.push_back(std::move(r));
  }
  return m;
}

Diagnosis run_with_beds(const std::vector<analysis::Recording>& measured, int* calls = nullptr) {
  const DiagnoseOptions opt;
  return diagnose(measured, {}, all_candidates(), testing::fake_simulator_with_beds(calls), opt);
}

TEST(DiagnosisOnAnotherBed, TheSpreadOfBedsIsTheFloorAndNothingHiddenGivesNone) {
  pull::Variant truth;
  truth.bed_seed = 11;
  const auto d = run_with_beds(bench_on_bed(truth, 41));
  // The bed term (two bumps of up to 2 N at breakout) is far above the 0.3 N noise: the screening alone
  // finds candidates that "explain" it, the floor does not.
  EXPECT_EQ(d.explanation.verdict, "none") << d.explanation.reason;
  EXPECT_TRUE(d.confirmation.verdict_effects.empty());
  // The spread is where the bumps are: while the plates close (rise 0, no bed term) only the alignment's
  // rounding is left, a fifth of the spread over the whole curve at most.
  const auto* fl = d.spread.conditions.front().channel("F_L");
  ASSERT_NE(fl, nullptr);
  EXPECT_GT(fl->overall, 0.3);
  EXPECT_LT(d.spread.at(0, "F_L", 0.05), 0.2 * fl->overall);
  EXPECT_GT(d.confirmation.floor_N, 1.5 * d.confirmation.noise_N);
  EXPECT_LE(d.confirmation.base_rms_ratio, 1.2);
  // The bumps read as candidates: another bed alone gives them amplitudes (0 where every bed is the same,
  // as in PureNoiseGivesNone).
  double largest = 0;
  for (const auto& e : d.explanation.ranking) largest = std::max(largest, e.amplitude_sd);
  EXPECT_GT(largest, 1e-3);
}

TEST(DiagnosisOnAnotherBed, AnEffectFarFromItsProbeIsConfirmedAndEstimated) {
  // A 7 Hz load cell against the 20 Hz probe: the lag is nonlinear in 1 / f_c at that size (the curve is
  // no longer smooth on the filter's scale), so the screening's estimate is off and the confirmation
  // (real runs and a secant step) must bring it within 10 %.
  pull::Variant truth;
  truth.bed_seed = 12;
  truth.effects.push_back({"measurement_chain", {{"cutoff", 7.0}}});
  int calls = 0;
  const auto d = run_with_beds(bench_on_bed(truth, 43), &calls);
  EXPECT_EQ(d.explanation.verdict, "measurement_chain") << d.explanation.reason;
  ASSERT_FALSE(d.confirmation.candidates.empty());
  const auto& c = d.confirmation.candidates.front();
  EXPECT_EQ(c.name, "measurement_chain");
  EXPECT_TRUE(c.within_floor);
  EXPECT_NEAR(c.best_run().estimate / 7.0, 1.0, 0.10);
  // Every real run was asked of the simulator: screening + confirmation.
  EXPECT_EQ(static_cast<std::size_t>(calls), d.simulations + d.confirmation.simulations);
}

TEST(DiagnosisOnAnotherBed, TwoEffectsAreNamedTogether) {
  pull::Variant truth;
  truth.bed_seed = 11;
  truth.effects.push_back({"viscous_drag", {{"coefficient", 60.0}}});
  truth.effects.push_back({"root_anchorage", {{"fibres", 30.0}}});
  const auto d = run_with_beds(bench_on_bed(truth, 45));
  auto names = d.confirmation.verdict_effects;
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"root_anchorage", "viscous_drag"})) << d.explanation.reason;
  // Both strengths refitted together: the drag confirmed alone stood in for part of the roots (62 N s/m);
  // in the pair it comes back towards the truth, and the closed form is additive, so the joint secant
  // step leaves both within 5 %.
  ASSERT_FALSE(d.confirmation.pairs.empty());
  const auto& p = d.confirmation.pairs.front();
  ASSERT_EQ(p.first, "viscous_drag");
  ASSERT_EQ(p.second, "root_anchorage");
  double alone = 0.0;
  for (const auto& c : d.confirmation.candidates)
    if (c.name == "viscous_drag") alone = c.best_run().estimate;
  EXPECT_LT(std::abs(p.first_run.estimate - 60.0), std::abs(alone - 60.0));
  EXPECT_NEAR(p.first_run.estimate / 60.0, 1.0, 0.05);
  EXPECT_NEAR(p.second_run.estimate / 30.0, 1.0, 0.05);
}

TEST(DiagnosisOnAnotherBed, AnEffectWithDrawsOfItsOwnIsJudgedOnItsOwnSpread) {
  // 30 root fibres, each breaking at its own Weibull strain drawn from the bed: the bench's bed 11 breaks
  // them in another order than any bed of the model. The candidate is read as the mean of its pulls on
  // the spread's four beds and judged against their own spread: the roots are named and counted. (The
  // base's alignment reads this bench as no roots at all: the candidate starts from its probe.)
  pull::Variant truth;
  truth.bed_seed = 11;
  truth.effects.push_back({"root_anchorage", {{"fibres", 30.0}}});
  std::vector<analysis::Recording> m;
  unsigned seed = 55;
  for (double s : {0.1, 0.3, 0.5}) m.push_back(testing::bench_curve(truth, s, kNoise, seed++, 0.0123, 0.7, true, true));
  const DiagnoseOptions opt;
  const auto d = diagnose(m, {}, all_candidates(), testing::fake_simulator_with_fibre_draws(), opt);
  EXPECT_EQ(d.explanation.verdict, "root_anchorage") << d.explanation.reason;
  const ConfirmedCandidate* roots = nullptr;
  for (const auto& c : d.confirmation.candidates)
    if (c.name == "root_anchorage") roots = &c;
  ASSERT_NE(roots, nullptr) << d.explanation.reason;
  EXPECT_EQ(roots->best_run().realisations, 4);  // the model's bed and the three of its spread
  // Within 25 % of the truth (32 here): the mean of four beds' fibre draws is not the bench's draw.
  EXPECT_NEAR(roots->best_run().estimate / 30.0, 1.0, 0.25);
  // The floor the verdict stands on holds the fibres' own spread (each break drops 1-2 N, at another rise
  // on every bed): 1.9 times the soil's floor here, asserted above 1.5 times.
  EXPECT_GT(d.confirmation.verdict_floor_N, 1.5 * d.confirmation.floor_N);
}

TEST(DiagnosisOnAnotherBed, AResidualOutsideTheLibraryIsUnexplained) {
  // 6 N at 35 Hz on F_L over the whole record: no candidate of the closed form oscillates.
  pull::Variant truth;
  truth.bed_seed = 11;
  const auto d = run_with_beds(bench_on_bed(truth, 47, [](double t) { return 6.0 * std::sin(2 * std::numbers::pi * 35.0 * t); }));
  EXPECT_EQ(d.explanation.verdict, "unexplained") << d.explanation.reason;
  EXPECT_TRUE(d.confirmation.verdict_effects.empty());
  EXPECT_FALSE(d.confirmation.best_partial.empty());
  // What is left after the best partial candidate is the oscillation: its peak within 1 Hz.
  ASSERT_FALSE(d.residual_after.peaks.empty());
  EXPECT_NEAR(d.residual_after.peaks.front().frequency, 35.0, 1.0);
}

TEST(DiagnosisOnAnotherBed, DriftAndHumAreNuisanceNotEffects) {
  // A 2 N zero drift over the record and 1 N of 50 Hz hum, nothing hidden: none.
  pull::Variant truth;
  truth.bed_seed = 12;
  const auto d = run_with_beds(bench_on_bed(truth, 49, [](double t) {
    return 2.0 * t / 1.2 + std::sin(2 * std::numbers::pi * 50.0 * t);
  }));
  EXPECT_EQ(d.explanation.verdict, "none") << d.explanation.reason;
}

TEST(DiagnosisOnAnotherBed, BenchRealitiesDoNotChangeTheAnswer) {
  // A bench as benches are: two repeats at 0.3 m/s (the second stopped at 70 % of its record), one curve
  // at 0.5 m/s sampled at 200 Hz, drag 60 N s/m hidden on another bed. Expected as on a clean bench:
  // viscous drag, its coefficient within 10 % (the clean closed-form cases: 3 %).
  pull::Variant truth;
  truth.bed_seed = 12;
  truth.effects.push_back({"viscous_drag", {{"coefficient", 60.0}}});
  std::vector<analysis::Recording> m;
  m.push_back(testing::bench_curve(truth, 0.3, kNoise, 51, 0.0123, 0.7, true));
  auto repeat = testing::bench_curve(truth, 0.3, kNoise, 52, 0.02, 0.4, true);
  const std::size_t keep = repeat.t.size() * 7 / 10;
  repeat.t.resize(keep);
  for (auto& [q, y] : repeat.channels) y.resize(keep);
  m.push_back(repeat);
  auto slow = testing::bench_curve(truth, 0.5, kNoise, 53, 0.0123, 0.7, true);
  analysis::Recording dec = slow;
  dec.t.clear();
  for (auto& [q, y] : dec.channels) y.clear();
  for (std::size_t i = 0; i < slow.t.size(); i += 5) {
    dec.t.push_back(slow.t[i]);
    for (auto& [q, y] : dec.channels) y.push_back(slow.channels.at(q)[i]);
  }
  m.push_back(dec);
  const auto d = run_with_beds(m);
  EXPECT_EQ(d.explanation.verdict, "viscous_drag") << d.explanation.reason;
  ASSERT_FALSE(d.confirmation.candidates.empty());
  EXPECT_NEAR(d.confirmation.candidates.front().best_run().estimate / 60.0, 1.0, 0.10);
  EXPECT_EQ(d.conditions.size(), 2u);  // the repeats share one condition: one simulation each
}

TEST(Calibration, FindsTheHiddenDragCoefficient) {
  pull::Variant truth;
  truth.effects.push_back({"viscous_drag", {{"coefficient", 25.0}}});
  const auto measured = bench(truth, 41);
  int calls = 0;
  CalibrationOptions opt;
  opt.max_evaluations = 40;
  const auto r = calibrate_effect(measured, {}, "viscous_drag", fake_simulator(&calls), opt);
  // BOBYQA in the unit coordinate of [0, 200]: c within 2 % of the truth (the noise limits it far below).
  EXPECT_NEAR(r.params.at("coefficient"), 25.0, 0.5);
  // After: the residual is the noise (RMSE within 10 % of sigma); before: the missing drag (>= 3x).
  EXPECT_LT(r.after.rmse, 1.1 * kNoise);
  EXPECT_GT(r.before.rmse, 3.0 * r.after.rmse);
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  EXPECT_EQ(calls, 3 * (r.evaluations + 1));  // every evaluation runs the 3 speeds, plus the model as it is
  EXPECT_EQ(r.settings.front().params.at("coefficient"), r.params.at("coefficient"));
  EXPECT_EQ(r.settings.front().params.size(), 2u);  // every parameter written, the exponent at its default
}

TEST(Calibration, LogCoordinatesForACutOff) {
  // The cut-off spans 1-5000 Hz: fitted in log coordinates, a 12 Hz low-pass comes back within 5 %.
  pull::Variant truth;
  truth.effects.push_back({"measurement_chain", {{"cutoff", 12.0}}});
  CalibrationOptions opt;
  opt.max_evaluations = 60;
  opt.compare.align.max_shift = 0.0;  // a shift would absorb the low-pass's delay
  const auto measured = [&] {
    std::vector<analysis::Recording> m;
    unsigned seed = 51;
    for (double s : {0.1, 0.3, 0.5}) m.push_back(bench_curve(truth, s, kNoise, seed++, 0.0, 0.0));
    return m;
  }();
  const auto r = calibrate_effect(measured, {}, "measurement_chain", fake_simulator(), opt);
  EXPECT_NEAR(r.params.at("cutoff") / 12.0, 1.0, 0.05);
}

TEST(Calibration, ACountIsCalibratedInWholeNumbers) {
  // root_anchorage.fibres is a count: every value the optimiser tries, and the result, is whole (the
  // engine refuses 20.0000001 roots), and the hidden 30 comes back within 10 % (the stand-in's force is
  // proportional to the count; noise and the 1-root grain limit it).
  pull::Variant truth;
  truth.effects.push_back({"root_anchorage", {{"fibres", 30.0}}});
  const auto measured = bench(truth, 71);
  CalibrationOptions opt;
  opt.max_evaluations = 30;
  opt.params = {"fibres"};
  bool all_whole = true;
  opt.progress = [&](const std::string& line) {
    const auto at = line.find("fibres = ");
    if (at == std::string::npos) return;
    const double v = std::stod(line.substr(at + 9));
    all_whole = all_whole && v == std::round(v);
  };
  const auto r = calibrate_effect(measured, {}, "root_anchorage", fake_simulator(), opt);
  EXPECT_TRUE(all_whole);
  const double n = r.params.at("fibres");
  EXPECT_EQ(n, std::round(n));
  EXPECT_NEAR(n / 30.0, 1.0, 0.10);
}

TEST(Calibration, RefusesBadRequests) {
  const auto measured = bench({}, 61);
  pull::Variant has;
  has.effects.push_back({"viscous_drag", {}});
  EXPECT_THROW(calibrate_effect(measured, has, "viscous_drag", fake_simulator(), {}), InputError);
  EXPECT_THROW(calibrate_effect(measured, {}, "wind", fake_simulator(), {}), InputError);
  CalibrationOptions opt;
  opt.params = {"viscosity"};
  EXPECT_THROW(calibrate_effect(measured, {}, "viscous_drag", fake_simulator(), opt), InputError);
}

TEST(Ledger, AppendsVersionsAndSkipsAKnownParent) {
  const auto dir = std::filesystem::temp_directory_path() / ("plantdem_ledger_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto file = dir / "ledger.json";
  LedgerEntry p0{0, "plant.h5", "aaa", "", "", {}, 12.0, 0.3, {{"0.1 m/s", 0.1, 10.0, 0.3}}, {"m.csv"}, utc_now(), "x"};
  LedgerEntry p1{0, "plant2.h5", "bbb", "plant.h5", "viscous_drag", {{"viscous_drag", {{"coefficient", 20.0}}}},
                 0.35, 0.3, {{"0.1 m/s", 0.1, 0.33, 0.3}}, {"m.csv"}, utc_now(), "y"};
  append_to_ledger(file, {p0, p1});
  LedgerEntry p2 = p1;
  p2.model = "plant3.h5", p2.model_sha256 = "ccc", p2.parent = "plant2.h5", p2.rmse = 0.31;
  const auto l = append_to_ledger(file, {p1, p2});  // p1 is already there: not added twice
  ASSERT_EQ(l.entries.size(), 3u);
  const auto r = read_ledger(file);
  ASSERT_EQ(r.entries.size(), 3u);
  EXPECT_EQ(r.entries[0].version, 0);
  EXPECT_EQ(r.entries[2].version, 2);
  EXPECT_EQ(r.entries[2].parent, "plant2.h5");
  EXPECT_EQ(r.entries[1].effects.at(0).params.at("coefficient"), 20.0);
  EXPECT_DOUBLE_EQ(r.entries[1].conditions.at(0).rmse, 0.33);
  {
    std::ofstream(dir / "bad.json") << "{\"format\": \"something else\"}";
  }
  EXPECT_THROW(read_ledger(dir / "bad.json"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace plantdem::diagnosis
