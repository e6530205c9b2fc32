// velocity_friction in a pull: the plate-petiole friction coefficient follows the Stribeck curve
// (effects/velocity_friction.hpp) of the clamp's slip speed.
//
// Rationale.
// - The engine has one friction coefficient per material pair, so the coefficient follows one slip
//   speed: that of the clamped petiole against the plates, |v_t|, v_t the part of (mass-weighted mean
//   velocity of the petiole particles between the plates - plate velocity) in the plate's face (the
//   closing motion, normal to the face, is not slip), averaged over the plates. This is the slip the
//   protocol's eta measures (V_plate against V_plant). Before every step the pair (petiole, plate) of
//   each petiole-like material gets mu(v) = friction_coefficient(mu_s, v), mu_s the pair's own static
//   friction when the pull starts (the model's petiole_steel value).
// - Stateless: the coefficient is computed afresh from the state after every step; a resumed pull sets
//   it again before its first step.
#include <cmath>

#include "effects/velocity_friction.hpp"
#include "pull/hooks/hook_table.hpp"

namespace plantdem::pull {

namespace {

class VelocityFrictionHook : public EffectHook {
 public:
  VelocityFrictionHook(const EffectValues& v, const HookSite& site, const dem::World& w)
      : clamp_(site.clamp), plates_(site.plates), normals_(site.plate_normals), materials_(site.petiole_materials),
        plate_material_(site.plate_material) {
    p_.kinetic_friction = v.at("kinetic_friction");
    p_.stribeck_velocity = v.at("stribeck_velocity");
    for (int m : materials_) static_.push_back(w.interactions().interaction(m, plate_material_).static_friction);
    for (int i : clamp_) mass_ += w.particles().m[i];
  }

  void before_step(dem::World& w, HookLoads&) override {
    const dem::Particles& p = w.particles();
    dem::Vec3 v = dem::Vec3::Zero();
    for (int i : clamp_) v += p.m[i] * p.v[i];
    v /= mass_;
    double slip = 0.0;
    for (size_t k = 0; k < plates_.size(); ++k) {
      const dem::Vec3 rel = v - w.geometries()[plates_[k]].velocity;
      slip += (rel - rel.dot(normals_[k]) * normals_[k]).norm();
    }
    slip /= static_cast<double>(plates_.size());
    for (size_t k = 0; k < materials_.size(); ++k)
      w.set_pair_friction(materials_[k], plate_material_, effects::friction_coefficient(p_, static_[k], slip));
  }

 private:
  effects::VelocityFrictionParams p_;
  std::vector<int> clamp_, plates_;
  std::vector<dem::Vec3> normals_;
  std::vector<int> materials_;
  int plate_material_ = -1;
  std::vector<double> static_;
  double mass_ = 0.0;
};

}  // namespace

std::unique_ptr<EffectHook> make_velocity_friction_hook(const EffectValues& v, const HookSite& site, const dem::World& w) {
  if (site.clamp.empty() || site.plates.empty() || site.plates.size() != site.plate_normals.size() ||
      site.petiole_materials.empty() || site.plate_material < 0)
    throw InputError("velocity_friction", "the pull has no clamped petiole or no plates", "pull a plant with a petiole");
  return std::make_unique<VelocityFrictionHook>(v, site, w);
}

}  // namespace plantdem::pull
