#include "effects/measurement_chain.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "solver/error.hpp"

namespace plantdem::effects {

namespace {

void check_dt(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("measurement_chain", "sample interval must be positive", "pass the series' time step in s");
}

}  // namespace

std::vector<double> low_pass(const std::vector<double>& u, double dt, double cutoff_hz) {
  check_dt(dt);
  if (!(cutoff_hz > 0) || !std::isfinite(cutoff_hz))
    throw InputError("measurement_chain.cutoff", "must be positive", "give the load-cell cut-off in Hz");
  std::vector<double> y(u.size());
  if (u.empty()) return y;
  const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  const double a = std::exp(-dt / tau);
  y[0] = u[0];
  for (std::size_t k = 0; k + 1 < u.size(); ++k) y[k + 1] = a * y[k] + (1.0 - a) * u[k];
  return y;
}

std::vector<double> resonance(const std::vector<double>& u, double dt, double natural_frequency_hz,
                              double damping_ratio) {
  check_dt(dt);
  const double nyquist = 0.5 / dt;
  if (!(natural_frequency_hz > 0) || !(natural_frequency_hz < nyquist)) {
    std::ostringstream fix;
    fix << "give f_n in (0, " << nyquist << ") Hz or sample the series faster";
    throw InputError("measurement_chain.natural_frequency", "must lie below the Nyquist frequency", fix.str());
  }
  if (!(damping_ratio > 0) || !std::isfinite(damping_ratio))
    throw InputError("measurement_chain.damping_ratio", "must be positive", "give the damping ratio zeta");
  std::vector<double> y(u.size());
  if (u.empty()) return y;
  const double w = 2.0 * std::numbers::pi * natural_frequency_hz;
  const double K = w / std::tan(0.5 * w * dt);  // prewarped: s = K (z - 1) / (z + 1)
  const double a0 = K * K + 2.0 * damping_ratio * w * K + w * w;
  const double a1 = 2.0 * (w * w - K * K) / a0;
  const double a2 = (K * K - 2.0 * damping_ratio * w * K + w * w) / a0;
  const double b0 = w * w / a0, b1 = 2.0 * w * w / a0, b2 = w * w / a0;
  // Direct form I, history at rest at the first sample.
  double x1 = u[0], x2 = u[0], y1 = u[0], y2 = u[0];
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double yk = b0 * u[k] + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = u[k];
    y2 = y1;
    y1 = yk;
    y[k] = yk;
  }
  return y;
}

std::vector<double> apply_measurement_chain(const MeasurementChainParams& p, const std::vector<double>& force,
                                            double dt) {
  std::vector<double> y = low_pass(resonance(force, dt, p.natural_frequency, p.damping_ratio), dt, p.cutoff);
  if (!std::isfinite(p.drift))
    throw InputError("measurement_chain.drift", "must be finite", "give the zero drift in N/s");
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += p.drift * dt * static_cast<double>(k);
  return y;
}

}  // namespace plantdem::effects
