#include "effects/viscous_drag.hpp"

#include <cmath>

#include "solver/error.hpp"

namespace plantdem::effects {

double drag_force(const ViscousDragParams& p, double v) {
  if (!(p.coefficient >= 0) || !std::isfinite(p.coefficient))
    throw InputError("viscous_drag.coefficient", "must be >= 0", "give the drag coefficient in N (s/m)^n");
  if (!(p.exponent > 0) || !std::isfinite(p.exponent))
    throw InputError("viscous_drag.exponent", "must be positive", "give the rate exponent, 1 for linear drag");
  if (v == 0.0) return 0.0;
  if (p.exponent == 1.0) return -p.coefficient * v;
  return -p.coefficient * std::pow(std::abs(v), p.exponent - 1.0) * v;
}

}  // namespace plantdem::effects
