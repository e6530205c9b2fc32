// viscous_drag in a pull: rate-dependent soil resistance on the corm (effects/viscous_drag.hpp).
//
// Rationale.
// - The drag acts on the part of the corm that is in the soil: F = drag_force(v) * phi, v the corm's
//   mass-weighted mean vertical velocity (the bed is at rest, so it is the velocity relative to the
//   bed), phi the buried fraction of the corm's sphere volume (each sphere's cap below the soil
//   surface, pi h^2 (3 r - h) / 3). A corm that is out of the soil feels none. Vertical only: the pull
//   is vertical and the corm's sideways motion is small.
// - The force is shared among the corm particles by mass (no torque on a vertical stack of spheres).
//   Stateless: it is computed afresh from the state after every step.
#include <algorithm>
#include <numbers>

#include "effects/viscous_drag.hpp"
#include "pull/hooks/hook_table.hpp"

namespace plantdem::pull {

namespace {

double cap_below(double r, double z, double surface) {
  const double h = std::clamp(surface - (z - r), 0.0, 2.0 * r);
  return std::numbers::pi * h * h * (3.0 * r - h) / 3.0;
}

class ViscousDragHook : public EffectHook {
 public:
  ViscousDragHook(const EffectValues& v, const HookSite& site, const dem::World& w)
      : corm_(site.corm), surface_(site.surface) {
    p_.coefficient = v.at("coefficient");
    p_.exponent = v.at("exponent");
    const dem::Particles& p = w.particles();
    double m = 0.0;
    for (int i : corm_) m += p.m[i];
    for (int i : corm_) share_.push_back(p.m[i] / m);
  }

  void before_step(dem::World& w, HookLoads& loads) override {
    const dem::Particles& p = w.particles();
    double v = 0.0, buried = 0.0, volume = 0.0;
    for (size_t k = 0; k < corm_.size(); ++k) {
      const int i = corm_[k];
      v += share_[k] * p.v[i].z();
      buried += cap_below(p.r[i], p.x[i].z(), surface_);
      volume += 4.0 / 3.0 * std::numbers::pi * p.r[i] * p.r[i] * p.r[i];
    }
    const double f = effects::drag_force(p_, v) * (buried / volume);
    for (size_t k = 0; k < corm_.size(); ++k) loads.particle[corm_[k]].z() += f * share_[k];
  }

 private:
  effects::ViscousDragParams p_;
  std::vector<int> corm_;
  std::vector<double> share_;
  double surface_ = 0.0;
};

}  // namespace

std::unique_ptr<EffectHook> make_viscous_drag_hook(const EffectValues& v, const HookSite& site, const dem::World& w) {
  if (site.corm.empty()) throw InputError("viscous_drag", "the plant has no corm particles", "pull a plant with a corm");
  return std::make_unique<ViscousDragHook>(v, site, w);
}

}  // namespace plantdem::pull
