#pragma once
// What diagnose and add-effect may blame for a residual: candidate effects (effects/effect_table.hpp)
// and the model's own parameters (pull::model_params()), each turned into a variant to simulate
// through the project's curve model (analysis/curve_model.hpp), which every simulation of the loop
// runs on.
//
// Rationale.
// - Several effects are switched off by their table defaults (viscous drag with c = 0, a petiole that
//   keeps all its stiffness, kinetic = static friction): their signature at the defaults would be zero.
//   So each effect has a probe: one row below naming the parameter that sets its strength, the value
//   at which it vanishes (`null`) and the value at which its signature is taken (`probe`), plus the
//   parameters add-effect calibrates by default. An effect without a row is probed at its table
//   defaults and calibrates all its parameters, so a new effect works without touching this file.
// - The signature of a candidate is taken at one probe and fitted by one amplitude a (the residual is
//   explained by a times the signature), so the strength estimate is null + a (probe - null), in log
//   coordinates where the parameter's range spans two decades or more, in 1 / value where the effect's
//   size goes as the inverse of its strength (a load cell's lag, tau = 1 / (2 pi f_c)).
// - A model parameter is probed at its value times 1.25 (times 0.8 where that leaves its range); its
//   amplitude may have either sign (a parameter can be off either way), an effect's only a >= 0.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analysis/compare.hpp"
#include "analysis/curve_model.hpp"
#include "pull/simulate.hpp"

namespace plantdem::diagnosis {

/// One simulation the loop asks for: variant `v` at the condition of a measured curve. The loop's
/// simulations run on an analysis::CurveModel: make_simulator() (diagnosis/simulator.hpp) wraps
/// pull::simulate(); tests pass closed forms.
analysis::CurveJob curve_job(const pull::Variant& v, const analysis::PullCondition& c);

/// Where an effect's signature is taken and what add-effect calibrates by default.
struct EffectProbe {
  const char* effect;
  const char* strength;          ///< parameter that sets the effect's size
  double null_value;             ///< strength at which the effect vanishes
  std::map<std::string, double> probe;  ///< parameter values of the probe (the rest: table defaults)
  std::vector<std::string> calibrate;   ///< parameters add-effect fits by default
  /// The effect's size goes as 1 / strength (a lag from a cut-off frequency): the amplitude is linear in
  /// 1 / strength.
  bool inverse = false;
};

/// The probe of `effect`: its row, or (no row) the table defaults with every parameter calibrated.
EffectProbe effect_probe(const std::string& effect);

enum class CandidateKind { effect, param };

struct Candidate {
  std::string name;              ///< "viscous_drag" or "param:X1": the verdict when it wins
  CandidateKind kind = CandidateKind::effect;
  std::string target;            ///< effect or model parameter name
  pull::Variant variant;         ///< the base variant with this candidate at its probe
  std::string estimate_param;    ///< parameter whose value the amplitude estimates ("" for none)
  std::string unit;              ///< of estimate_param
  double null_value = 0.0;       ///< estimate_param where the amplitude is 0
  double probe_value = 0.0;      ///< estimate_param at the probe (amplitude 1)
  double min = 0.0, max = 0.0;   ///< range of estimate_param
  bool log_scale = false;        ///< estimate in log coordinates
  bool inverse = false;          ///< estimate in 1 / value (EffectProbe::inverse); before log_scale
  bool whole = false;            ///< a count (fibres): the value pulled is the estimate rounded
  /// null + a (probe - null) (in 1 / value where inverse, else log coordinates where log_scale),
  /// clamped to [min, max].
  double estimate(double amplitude) const;
  /// The amplitudes whose estimate stays in [min, max] (an effect's from 0, switched off, up to its
  /// max): a candidate explains a residual only as far as its physical range lets it. Unbounded
  /// without a range.
  std::pair<double, double> amplitude_range() const;
  /// The value a run at `amplitude` pulls with: estimate(amplitude), rounded to a whole number in range
  /// for a count.
  double value_at(double amplitude) const;
  /// The variant with this candidate's strength at value_at(amplitude): what a fitted amplitude proposes,
  /// simulated to confirm it. Without an estimate_param, the probe's variant.
  pull::Variant at(double amplitude) const;
};

/// True when `v` switches on an effect that draws random numbers of its own (EffectEntry::random_draws):
/// its pulls differ from bed to bed by more than the soil, so diagnose reads such a candidate as the mean
/// of its pulls on every bed of the model's spread.
bool draws_at_random(const pull::Variant& v);

/// `v` once per bed seed of `seeds`, in that order: the same model pulled on each bed.
std::vector<pull::Variant> on_beds(const pull::Variant& v, const std::vector<std::uint64_t>& seeds);

/// `a` with what `b` adds to the same base: `b`'s effects that `a` lacks, and `b`'s parameter values.
/// Two candidates' variants combined, to confirm a pair.
pull::Variant combine(const pull::Variant& a, const pull::Variant& b);

/// True where a range spans two decades or more (and is positive): fitted in log coordinates.
bool spans_decades(double min, double max);

/// Candidates for the effects `names` (empty: every effect of the table) that the base variant does
/// not switch on already. `probe_overrides` (effect -> parameter -> value) replaces probe values.
/// InputError (where) for an unknown effect name or an out-of-range override.
std::vector<Candidate> effect_candidates(const pull::Variant& base, const std::vector<std::string>& names,
                                         const std::map<std::string, std::map<std::string, double>>& probe_overrides,
                                         const std::string& where);

/// Candidates for model parameters, with the model's current value of each (`values`, by name).
std::vector<Candidate> param_candidates(const pull::Variant& base, const std::vector<pull::ModelParam>& params,
                                        const std::map<std::string, double>& values);

/// Alignment of the loop (diagnose, add-effect): compare's, with the time shift resolved to 0.1 ms. At
/// compare's 1 ms a shift off by half a sample on the clamp ramp (300 N in 0.1 s) alone leaves a 1.5 N
/// error, several bench noise sigmas, which would be read as model error.
analysis::CompareOptions loop_compare_options();

/// The distinct conditions of the measured curves, sorted (the order of every batch the loop runs).
using analysis::conditions_of;

}  // namespace plantdem::diagnosis
