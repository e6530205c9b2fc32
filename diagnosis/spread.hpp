#pragma once
// The model's own spread: how far two pulls of one model on two realisations of its soil bed differ,
// once aligned as a bench curve is aligned with the model. A bench's trough is never the model's grains,
// so a residual that size is what "nothing is missing" looks like; diagnose scores every candidate
// against measurement noise plus this spread.
//
// Rationale.
// - Realisations: the base model pulled on a few bed seeds (pull::Variant::bed_seed: the same soil,
//   radii and lattice jitter drawn anew), cached like every pull.
// - Pairs, aligned: every pair of realisations is compared as diagnose compares a bench curve with the
//   model (one time shift from F_L, a zero offset per channel), so the spread is the residual a bench
//   with nothing hidden would leave, not the raw difference of two clocks' breakouts.
// - By condition, channel and phase: a quick pull's two realisations differ by a newton or less while
//   the plates close and by several at breakout, so one number per curve would be too strict on the
//   breakout and too lax elsewhere. Phases are the first realisation's (analysis/phases.hpp).
// - spread(phase) = sqrt(mean over pairs and samples of the phase of (y_j - y_k)^2): the RMS difference of
//   two realisations, which is what measured - model holds when the bench is one realisation and the
//   model another. The floor of a sample is sqrt(noise^2 + spread^2).
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "analysis/phases.hpp"

namespace plantdem::diagnosis {

/// The power of a pull-force residual in bands of 5 Hz from 5 Hz up to 200 Hz (or the Nyquist
/// frequency): the mean one-sided power density within each band, N^2/Hz. Below 5 Hz is the pull's own
/// time scale, where the candidates act; a narrow band above it that holds far more power than the floor
/// is an oscillation no candidate of the library makes (a stick-slip, a resonance).
struct BandSpectrum {
  static constexpr double kLow = 5.0, kWidth = 5.0, kHigh = 200.0;  ///< Hz
  std::vector<double> power;     ///< band b covers [kLow + b kWidth, kLow + (b + 1) kWidth)
  std::size_t count = 0;         ///< spectra averaged into it
  double lo(std::size_t b) const { return kLow + static_cast<double>(b) * kWidth; }
  /// Adds the spectrum of `y` (uniform, interval dt, mean removed, Hann window) to the running mean.
  void add(const std::vector<double>& y, double dt);
};

struct PhaseSpread {
  analysis::Phase phase = analysis::Phase::clamping;
  double t_begin = 0.0, t_end = 0.0;  ///< s, simulated-run clock of the first realisation
  bool found = false;
  double spread = 0.0;                ///< channel unit, RMS difference of two aligned realisations
  std::size_t samples = 0;            ///< pair-samples behind it
};

struct ChannelSpread {
  std::string quantity;               ///< "F_L", "F_C"
  std::vector<PhaseSpread> phases;    ///< in analysis::kPhases order
  double overall = 0.0;               ///< over every sample of the curve
  /// Spread at simulated time t: its phase's (the nearest found phase outside them; `overall` when no
  /// phase was found).
  double at(double t) const;
};

struct ConditionSpread {
  analysis::PullCondition condition;
  std::vector<ChannelSpread> channels;
  const ChannelSpread* channel(const std::string& q) const;
};

struct ModelSpread {
  std::vector<std::uint64_t> seeds;   ///< realisations behind it (0: the model's own bed)
  BandSpectrum f_l_bands;             ///< F_L residual of the aligned pairs, every condition
  std::vector<ConditionSpread> conditions;  ///< in the order of the conditions passed in
  /// Spread of `quantity` at condition `ci` and simulated time t; 0 without realisations to compare.
  double at(std::size_t ci, const std::string& quantity, double t) const;
};

/// The mean of realisations `runs[k][c]` (k: bed, c: condition), per condition on the first realisation's
/// times, every other one first aligned with it as a bench curve is aligned with the model (one time shift
/// from F_L; `opt` is the loop's alignment), so a breakout that starts a little later on one bed is not
/// smeared; a realisation that ends sooner holds its last value.
std::vector<analysis::Recording> mean_of_realisations(const std::vector<std::vector<analysis::Recording>>& runs,
                                                      const analysis::CompareOptions& opt);

/// A run that stands for a variant read as the mean of its realisations: `own` (the base on its own bed)
/// plus the variant's expected change, mean - base_mean, both means over the same beds, on own's times.
/// Its soil is one realisation, like every other run the loop compares, and only the variant's own
/// draws are averaged.
std::vector<analysis::Recording> with_expected_change(const std::vector<analysis::Recording>& own,
                                                      const std::vector<analysis::Recording>& mean,
                                                      const std::vector<analysis::Recording>& base_mean);

/// The spread such a run is judged against: per condition, channel and phase (and 5 Hz band) the base's
/// plus what the variant's realisations add to it, as a mean of n holds it: sqrt(b^2 + max(0, v^2 - b^2)
/// (1 + 1/n) / 2). The bench is one more realisation of the variant's draws, so measured - mean has
/// (1 + 1/n) times the variance of one draw where the spread, an RMS difference of two, holds it twice.
/// Phases and windows are the variant's.
ModelSpread judged_spread(const ModelSpread& base, const ModelSpread& variant, std::size_t n);

/// The spread from `runs[k][c]`: realisation k (seed `seeds[k]`) at condition c. Fewer than two
/// realisations give a spread of 0. `opt` is the loop's alignment (loop_compare_options()).
ModelSpread model_spread(const std::vector<std::vector<analysis::Recording>>& runs,
                         const std::vector<std::uint64_t>& seeds,
                         const std::vector<analysis::PullCondition>& conditions,
                         const analysis::CompareOptions& opt);

}  // namespace plantdem::diagnosis
