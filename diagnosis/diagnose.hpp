#pragma once
// Which candidate explains the residual between measured curves and the model (the diagnose verb).
//
// Rationale.
// - Alignment is compare's (analysis/compare): one time shift per measured curve from F_L and a zero
//   offset per channel, estimated against the base simulation; every candidate's simulated curve is
//   read on the same shifted measured times, so signature = candidate - base and residual =
//   measured - base share one time base and the offsets cancel.
// - Every sample is divided by its floor: the noise sigma of its channel (analysis::noise_sigma of the
//   measured channel, from second differences; a noise-free curve gets 1e-4 of its scale, a 16-bit load
//   cell's resolution) and the model's spread over bed realisations at its phase (diagnosis/spread.hpp),
//   in quadrature, so F_L and F_C add up as chi-square and "beats the floor" has a scale.
// - Nuisance first: per block a constant (what is left of the zero offset) and the base curve's time
//   derivative (what is left of the time shift), a linear drift of the zero and mains hum (Nuisance)
//   are projected out of the residual and of every
//   signature, so no candidate is credited for what the alignment itself can absorb (a low-pass looks
//   like a delay to first order). The shift itself is estimated for each candidate against the base plus
//   the candidate's fitted signature (diagnose()), since a missing effect pulls the base's best shift away.
// - Ranking: each candidate alone, by one amplitude (>= 0 for an effect, either sign for a parameter);
//   explained fraction = 1 - RSS / RSS0 and score = delta BIC = (RSS0 - RSS) / sigma^2 - k ln n with
//   k = 1 fitted amplitude and n the number of samples (Schwarz 1978; with the noise sigma known, the
//   Gaussian log-likelihood difference is the chi-square difference / 2). delta AIC = ... - 2k is
//   reported beside it. A candidate beats the noise when its delta BIC > 0 and it explains at least
//   `min_explained` of the residual.
// - Screening verdict (explain()): the best candidate that beats the noise. An effect is named only where
//   its score exceeds every parameter's by `evidence_margin` (6: "strong" evidence on the BIC scale of
//   Kass & Raftery 1995); otherwise the best parameter that beats the noise (param:NAME); "none" when
//   nothing does. diagnose() then confirms it with real runs and reads the verdict off them
//   (confirm.hpp): `none`, an effect, a parameter, a pair `A+B`, or `unexplained`.
// - Forward selection with non-negative least squares (Lawson & Hanson 1974) adds candidates while
//   delta BIC improves, to show combinations; the verdict stays the single best explanation.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "diagnosis/candidates.hpp"
#include "diagnosis/confirm.hpp"
#include "diagnosis/residual.hpp"
#include "diagnosis/spread.hpp"

namespace plantdem::diagnosis {

/// One channel of one measured curve, aligned with the base simulation.
struct AlignedChannel {
  std::string quantity;          ///< "F_L", "F_C"
  std::vector<double> t;         ///< s, simulated-run clock (measured time - shift)
  std::vector<double> measured;  ///< zero offset removed
  std::vector<double> base;      ///< base simulation at t
  double noise = 0.0;            ///< measured noise sigma (channel unit), floored as above
  double scale = 0.0;            ///< max |measured|
  /// Per sample, channel unit: sqrt(noise^2 + model spread^2) (set_floors); empty: the noise alone.
  std::vector<double> floor;
  double weight(std::size_t i) const { return floor.empty() ? noise : floor[i]; }
};

struct AlignedCurve {
  std::string source;
  analysis::PullCondition condition;
  std::size_t condition_index = 0;  ///< into the condition list the simulations were run for
  double shift = 0.0;               ///< s
  double t_pull = 0.0;              ///< s, simulated-run clock: F_L starts to rise (phases)
  analysis::PhaseSegmentation phases;
  std::vector<AlignedChannel> channels;
};

/// Inner product of two stacked vectors of one length (residuals, signatures).
double dot(const std::vector<double>& a, const std::vector<double>& b);

/// Aligns a measured curve with the base run of its condition (compare_curve) on `opt.channels`.
AlignedCurve align_curve(const analysis::Recording& measured, const analysis::Recording& base,
                         const analysis::CompareOptions& opt);

/// A simulated curve read on an aligned channel's times, minus the base: the candidate's signature there.
std::vector<double> signature_on(const AlignedChannel& ch, const analysis::Recording& candidate);

/// What the alignment and the bench's own artefacts may absorb, projected out of the residual and every
/// signature per block, so no candidate is credited for it.
struct Nuisance {
  bool enabled = true;
  bool drift = true;                    ///< a zero drifting linearly over the record
  std::vector<double> hum = {50.0, 60.0};  ///< Hz: mains hum (sine and cosine) where the rate resolves it
};

/// Residual and signatures stacked over every aligned channel, each sample divided by its floor
/// (AlignedChannel::weight: the noise sigma, or noise and model spread together).
struct Stacked {
  std::vector<double> residual;
  std::vector<std::vector<double>> signatures;  ///< one per candidate
  struct Block {
    std::size_t curve = 0, channel = 0, begin = 0, size = 0;
    double noise = 1.0;
  };
  std::vector<Block> blocks;
  std::size_t nuisance = 0;  ///< columns projected out (up to 3 + 2 per hum frequency per block)
  /// Residual chi^2 per degree of freedom: RSS / (samples - nuisance columns).
  double chi2_per_sample() const;
};

/// Stacks the residual and the signatures (`sims[k][c]`: candidate k's run at condition c, in the order of
/// the curves' condition_index) and projects out the nuisance columns.
Stacked stack(const std::vector<AlignedCurve>& curves, const std::vector<std::vector<analysis::Recording>>& sims,
              const Nuisance& nuisance);

struct ExplainOptions {
  double min_explained = 0.3;    ///< fraction of the residual a verdict must explain
  double evidence_margin = 6.0;  ///< delta BIC by which an effect must beat every parameter
  std::size_t max_terms = 3;     ///< forward selection stops after this many candidates
};

struct RankEntry {
  std::string name;              ///< verdict name: effect or "param:NAME"
  CandidateKind kind = CandidateKind::effect;
  double amplitude = 0.0;        ///< fitted multiple of the probe's signature
  /// The amplitude another bed alone gives it: RMS over the base's other realisations, each read as a
  /// bench with nothing hidden (0 without them). The estimate's uncertainty from the model's spread.
  double amplitude_sd = 0.0;
  double explained_fraction = 0.0;
  double delta_chi2 = 0.0;       ///< (RSS0 - RSS) / sigma^2
  double score = 0.0;            ///< delta BIC (> 0: better than no change, after the penalty)
  double delta_aic = 0.0;
  int fitted_parameters = 1;
  bool beats_noise = false;
  std::string estimate_param, unit;
  double estimate = 0.0;         ///< estimate_param from the amplitude (Candidate::estimate)
  double probe_value = 0.0, null_value = 0.0;
  std::vector<double> explained_by_curve;  ///< explained fraction within each measured curve
};

struct SelectionStep {
  std::string name;
  double coefficient = 0.0;      ///< amplitude in the joint fit
  double explained_fraction = 0.0;  ///< cumulative, with the steps before
  double score = 0.0;            ///< cumulative delta BIC
};

struct Explanation {
  std::string verdict;           ///< effect name, "param:NAME" or "none"
  std::string reason;            ///< one line
  std::vector<RankEntry> ranking;  ///< best score first
  std::vector<SelectionStep> selection;
  std::size_t samples = 0;
  double residual_chi2_per_sample = 0.0;  ///< ~1 when the residual is noise
};

/// Ranks the candidates by how much of the stacked residual each explains, and names the verdict.
/// `own` (optional, one per candidate): the residual and the candidate's signature (signatures[0]) in the
/// candidate's own alignment (see diagnose()); a candidate's RSS is then taken there, against the RSS0 of
/// `data`. An empty entry means the candidate is read in `data`.
/// `joint` (optional): every signature in one alignment (diagnose(): the best candidate's) for the forward
/// selection; its fractions are taken against the RSS0 of `data` as well.
Explanation explain(const Stacked& data, const std::vector<Candidate>& candidates, const ExplainOptions& opt,
                    const std::vector<Stacked>* own = nullptr, const Stacked* joint = nullptr);

/// Non-negative least squares min |A x - b|^2, x >= 0 (Lawson-Hanson active set), A given by columns.
std::vector<double> nnls(const std::vector<std::vector<double>>& columns, const std::vector<double>& b);

struct DiagnoseOptions {
  analysis::CompareOptions compare = loop_compare_options();
  ExplainOptions explain{};
  Nuisance nuisance{};
  int realign_iterations = 3;  ///< shift re-estimated against base + amplitude x signature (0: base shift only)
  /// Bed seeds of the base model's extra realisations, for its spread (diagnosis/spread.hpp); empty: the
  /// floor is the measurement noise alone.
  std::vector<std::uint64_t> spread_seeds = {2, 3, 4};
  ConfirmOptions confirm{};
};

struct Diagnosis {
  /// The verdict and its ranking: explanation.verdict is the confirmed verdict (confirm.hpp); the
  /// screening's own, from the scaled signatures alone, is in `screening_verdict`.
  Explanation explanation;
  std::string screening_verdict;
  ModelSpread spread;
  /// The base's realisations on the spread's beds averaged (aligned with its own bed), per condition: the
  /// reference of a candidate read as the mean of its realisations (with_expected_change).
  std::vector<analysis::Recording> base_mean;
  Confirmation confirmation;
  ResidualDescription residual;         ///< measured - the model as it is
  /// What is left after the run the verdict stands on (the confirmed candidate or pair; for
  /// `unexplained` the best partial explanation; for `none` the model as it is), and its name.
  ResidualDescription residual_after;
  std::string residual_after_model;
  std::vector<analysis::PullCondition> conditions;
  std::vector<AlignedCurve> curves;
  std::vector<Candidate> candidates;
  std::size_t simulations = 0;   ///< requests of the screening batch (base, its other beds, probes)
};

/// Sets every channel's per-sample floor, sqrt(noise^2 + spread^2), from the model spread at its
/// condition (AlignedCurve::condition_index) and time.
void set_floors(AlignedCurve& c, const ModelSpread& spread);

/// Every measured curve aligned against the run of its condition (`runs` in the order of `conditions`),
/// with its floors set.
std::vector<AlignedCurve> align_all(const std::vector<analysis::Recording>& measured,
                                    const std::vector<analysis::Recording>& runs,
                                    const std::vector<analysis::PullCondition>& conditions,
                                    const ModelSpread& spread, const analysis::CompareOptions& opt);

/// Confirms the screening of `d` with real runs (confirm.hpp): pulls the leading candidates at their
/// fitted strengths (refined by secant steps), then pairs, and sets d.confirmation and the verdict in
/// d.explanation (verdict, reason). `base_runs` per condition, `probe_runs[k][c]` candidate k at its
/// probe. Returns the measured curves aligned against the run the verdict stands on (the base for
/// `none`, the best partial explanation for `unexplained`), for describing what is left.
std::vector<AlignedCurve> confirm(Diagnosis& d, const std::vector<analysis::Recording>& measured,
                                  const std::vector<analysis::Recording>& base_runs,
                                  const std::vector<std::vector<analysis::Recording>>& probe_runs,
                                  const analysis::CurveModel& sim, const DiagnoseOptions& opt);

/// Simulates the base (on its own bed and on the spread seeds' beds) and every candidate at each measured
/// condition (one batch), aligns, screens, confirms with real runs (confirm()) and describes the residual. The bench clock's shift is a nuisance of every model compared: a large missing
/// effect biases the shift estimated against the base, so each candidate is re-aligned against
/// base + a x signature with its fitted amplitude a (a few fixed-point rounds), and its RSS read there. Throws InputError when a simulation is missing or has too few samples.
Diagnosis diagnose(const std::vector<analysis::Recording>& measured, const pull::Variant& base,
                   const std::vector<Candidate>& candidates, const analysis::CurveModel& sim,
                   const DiagnoseOptions& opt);

}  // namespace plantdem::diagnosis
