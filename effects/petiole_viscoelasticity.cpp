#include "effects/petiole_viscoelasticity.hpp"

#include <cmath>

#include "solver/error.hpp"

namespace plantdem::effects {

namespace {

void check(const PetioleViscoelasticityParams& p) {
  if (!(p.relaxed_ratio > 0 && p.relaxed_ratio <= 1))
    throw InputError("petiole_viscoelasticity.relaxed_ratio", "must lie in (0, 1]", "give E_inf / E0, e.g. 0.7");
  if (!(p.relaxation_time > 0) || !std::isfinite(p.relaxation_time))
    throw InputError("petiole_viscoelasticity.relaxation_time", "must be positive", "give tau in s");
}

}  // namespace

double viscoelastic_step(const PetioleViscoelasticityParams& p, double k0, MaxwellState& state, double x0,
                         double x1, double dt) {
  check(p);
  if (dt < 0) throw InputError("petiole_viscoelasticity", "negative time step", "pass dt >= 0");
  const double k_inf = p.relaxed_ratio * k0;
  const double k_arm = (1.0 - p.relaxed_ratio) * k0;
  const double dx = x1 - x0;
  if (dt == 0.0) {
    state.arm_force += k_arm * dx;
  } else {
    const double tau = p.relaxation_time;
    const double decay = std::exp(-dt / tau);
    // -expm1(-h/tau) = 1 - exp(-h/tau) without cancellation for h << tau.
    state.arm_force = state.arm_force * decay + k_arm * (dx / dt) * tau * -std::expm1(-dt / tau);
  }
  return k_inf * x1 + state.arm_force;
}

double relaxation_fraction(const PetioleViscoelasticityParams& p, double t) {
  check(p);
  return p.relaxed_ratio + (1.0 - p.relaxed_ratio) * std::exp(-t / p.relaxation_time);
}

}  // namespace plantdem::effects
