#pragma once
// What the real runs say: the leading candidates re-simulated at their fitted strengths, and the verdict
// that follows from the residual those runs leave against the floor (noise and model spread).
//
// Rationale.
// - A signature taken at one probe and scaled is a first-order guess: far from the probe (three times
//   the probe's roots, a third of its drag) the plant comes out another way, and the scaled signature
//   neither follows the residual nor estimates the strength. So the screening (diagnose.hpp: scaled
//   signatures ranked by delta BIC) only chooses which candidates to simulate; the verdict is read off
//   real pulls.
// - Refinement: the candidate is pulled at the screening's amplitude, then a secant step on the real
//   runs (the chord from the nearest known point, the base at amplitude 0 or the probe at 1, to that run)
//   fits the amplitude again, and it is pulled there; the best real run counts.
// - The floor: an RMSE of measured - model within `floor_ratio` (1.2) of the floor, i.e. a chi^2 per
//   degree of freedom within 1.44 with every sample divided by its floor, is what a model with nothing
//   missing leaves on another bed. Scaled chi^2 differences (delta BIC) assume white residuals; the
//   spread of a bed is not white (it is correlated over a breakout), so the verdict does not rest on them.
// - A narrow band breaks the floor too: an oscillation of a few newtons (a stick-slip) hardly moves an
//   RMSE dominated by the breakout's spread, but it holds many times the floor's power in its 5 Hz band.
//   The floor's spectrum is the aligned pairs' (spread.hpp) plus the white noise's.
// - Verdict: `none` when the base model is already within the floor; else the best confirmed candidate
//   that reaches the floor (an effect is named over a parameter change only when its RSS is lower by the
//   evidence margin); else the best pair (the second candidate fitted by its scaled signature on what
//   the first leaves, the two then pulled together); else `unexplained`, with the best partial
//   explanation beside it. A library effect is never named for a residual it does not explain.
#include <cstdint>
#include <string>
#include <vector>

#include "diagnosis/candidates.hpp"

namespace plantdem::diagnosis {

struct ConfirmOptions {
  bool enabled = true;
  /// Leading candidates of the screening pulled at their estimates. Six: a strength far from its probe
  /// (6 roots against the probe's 20) can rank fourth on its scaled signature and still be the answer.
  std::size_t candidates = 6;
  int rounds = 2;                ///< real runs per candidate (the screening's amplitude, then secant steps)
  std::size_t pair_candidates = 2;  ///< second candidates tried on what the best one leaves
  double floor_ratio = 1.2;      ///< RMSE / floor at or under which a model explains the bench
  /// Power of the F_L residual in a 5 Hz band over the floor's power there (the spread's and the noise's)
  /// above which a narrow-band residual breaks the floor, whatever the RMSE: an oscillation no candidate
  /// makes. A band's mean over its bins and two curves has of order ten degrees of freedom, so noise
  /// alone reaches 6 x its expectation less than once in a million; the margin is for the floor's own
  /// uncertainty (a few pairs of beds).
  double band_ratio = 6.0;
};

/// One real run of a candidate.
struct ConfirmedRun {
  double amplitude = 0.0;        ///< of the probe's signature (the candidate's coordinates)
  double estimate = 0.0;         ///< Candidate::estimate(amplitude)
  /// RMSE / floor: sqrt(chi^2 per degree of freedom). The mean of several pulls (`realisations` > 1)
  /// against its own spread, scaled to what a bench leaves against a mean of that many.
  double rms_ratio = 0.0;
  /// RSS whitened by the base's floor; for a run read from several pulls its deviance against its own
  /// floors, chi^2 + 2 sum ln(floor / base floor): comparable between candidates either way.
  double rss = 0.0;
  double band_ratio = 0.0;       ///< largest band power of the F_L residual over the floor's there
  double band_hz = 0.0;          ///< that band's lower edge, Hz
  bool within_floor = false;     ///< rms_ratio <= floor_ratio and band_ratio <= band_ratio
  /// N, the floor one pull of this model leaves on another bed (noise and spread; pooled): the base's,
  /// or for a candidate with random draws of its own the noise and its own spread over the beds.
  double floor_N = 0.0;
  int realisations = 1;          ///< pulls behind the run: one, or one per bed of the model's spread
};

struct ConfirmedCandidate {
  std::string name;              ///< "viscous_drag", "param:X3"
  CandidateKind kind = CandidateKind::effect;
  std::string estimate_param, unit;
  std::vector<ConfirmedRun> runs;  ///< in the order pulled
  std::size_t best = 0;          ///< into runs
  /// The best run's estimate with the amplitude another bed alone gives (RankEntry::amplitude_sd) on
  /// either side: what the model's spread leaves of the estimate's precision.
  double estimate_low = 0.0, estimate_high = 0.0;
  bool within_floor = false;
  const ConfirmedRun& best_run() const { return runs.at(best); }
};

struct ConfirmedPair {
  std::string first, second;     ///< candidate names
  ConfirmedRun first_run, second_run;  ///< amplitude and estimate of each (rms_ratio, rss: the pair's)
  bool within_floor = false;
};

struct Confirmation {
  double floor_N = 0.0;          ///< pooled floor over every sample: sqrt(mean floor^2), N
  /// N, the floor of the model the verdict stands on (ConfirmedRun::floor_N; floor_N for the model as it
  /// is): what one pull of it leaves on another bed, the bar add-effect's RMSE is held to.
  double verdict_floor_N = 0.0;
  double noise_N = 0.0;          ///< pooled measurement noise: sqrt(mean noise^2), N
  double base_rms_ratio = 0.0;   ///< RMSE / floor of the model as it is
  double base_rms_N = 0.0;       ///< RMSE of the model as it is, N
  double base_band_ratio = 0.0, base_band_hz = 0.0;  ///< the model as it is: its largest band excess
  std::vector<ConfirmedCandidate> candidates;  ///< best rms_ratio first
  std::vector<ConfirmedPair> pairs;             ///< best rms_ratio first
  std::vector<std::string> verdict_effects;     ///< what the verdict names (empty: none / unexplained)
  std::string best_partial;      ///< unexplained: the candidate (or pair) that left the least
  std::string verdict_stands_on; ///< the model whose run the verdict reads ("the model as it is", a name)
  std::size_t simulations = 0;   ///< real runs asked for
  std::vector<std::string> failures;  ///< confirmation pulls that failed (variant: why); not explanations
};

}  // namespace plantdem::diagnosis
