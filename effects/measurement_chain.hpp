#pragma once
// The measurement chain between the force on the plate and the recorded curve: the platform's
// resonance (second order, natural frequency f_n, damping ratio zeta), the load cell's first-order
// low-pass (cut-off f_c) and a zero drift (N/s), applied in that order to a uniformly sampled series.
//
// Rationale.
// - Low-pass tau dy/dt = u - y, tau = 1 / (2 pi f_c), discretised exactly for an input held over each
//   sample (zero-order hold): y[k+1] = a y[k] + (1 - a) u[k], a = exp(-dt / tau). Its step response is
//   1 - exp(-t / tau) at the samples, for any dt.
// - Resonance H(s) = w^2 / (s^2 + 2 zeta w s + w^2), w = 2 pi f_n, by the bilinear (Tustin) transform
//   prewarped at w, so the digital filter's resonance sits at f_n exactly and its DC gain is 1
//   (Oppenheim & Schafer, Discrete-Time Signal Processing, sec. 7.1). Needs f_n below Nyquist.
// - Both filters start at rest at the first sample (a constant series passes unchanged); the drift
//   adds drift * (t - t_0).
#include <array>
#include <vector>

#include "effects/effect_param.hpp"

namespace plantdem::effects {

inline constexpr std::array<EffectParam, 4> kMeasurementChainParams = {{
    {"cutoff", "Hz", 500.0, 1.0, 5000.0,
     "load-cell low-pass cut-off f_c; default 500 Hz, the Nyquist frequency of the default 1 kHz sampling"},
    {"natural_frequency", "Hz", 400.0, 1.0, 5000.0,
     "platform natural frequency f_n; default 400 Hz, below the Nyquist frequency of 1 kHz sampling "
     "(must stay below the series' Nyquist frequency)"},
    {"damping_ratio", "-", 1.0, 0.005, 2.0, "platform damping ratio zeta; default 1 (critically damped, no overshoot)"},
    {"drift", "N/s", 0.0, -0.5, 0.5, "zero drift of the load cell; default 0"},
}};

inline constexpr EffectEntry kMeasurementChain = {
    "measurement_chain",
    "load-cell low-pass, platform resonance and zero drift applied to the recorded force",
    "first-order and second-order linear systems, exact (zero-order hold) and prewarped bilinear "
    "discretisation: Oppenheim & Schafer, Discrete-Time Signal Processing (3rd ed. 2010), sec. 7.1",
    kMeasurementChainParams,
};

struct MeasurementChainParams {
  double cutoff = param_default(kMeasurementChainParams, "cutoff");                        ///< Hz
  double natural_frequency = param_default(kMeasurementChainParams, "natural_frequency");  ///< Hz
  double damping_ratio = param_default(kMeasurementChainParams, "damping_ratio");          ///< -
  double drift = param_default(kMeasurementChainParams, "drift");                          ///< N/s
};

/// First-order low-pass of `u` sampled every `dt` s, cut-off `cutoff_hz`.
std::vector<double> low_pass(const std::vector<double>& u, double dt, double cutoff_hz);

/// Second-order resonance of `u` sampled every `dt` s (f_n < 1 / (2 dt)).
std::vector<double> resonance(const std::vector<double>& u, double dt, double natural_frequency_hz,
                              double damping_ratio);

/// The whole chain: resonance, then low-pass, then drift.
std::vector<double> apply_measurement_chain(const MeasurementChainParams& p, const std::vector<double>& force,
                                            double dt);

}  // namespace plantdem::effects
