// petiole_viscoelasticity in a pull: the clamped petiole relaxes under the plates (standard linear
// solid, effects/petiole_viscoelasticity.hpp).
//
// Rationale.
// - The relaxation acts on the plate-petiole contact, where the clamp force is made: each petiole
//   sphere's elastic Hertz force against each plate, F_H(overlap) (the engine's kernel,
//   hertz_mindlin_normal), is the instantaneous response, and the force the petiole carries is
//   F_H convolved with the reduced relaxation function G(t) = r + (1 - r) exp(-t / tau) (Fung's
//   quasi-linear viscoelasticity, Biomechanics 1993 ch. 7: the usual model of soft plant and animal
//   tissue). That is the SLS kernel viscoelastic_step with "extension" F_H and unit stiffness:
//   F = r F_H + F_m, F_m the Maxwell arm. At a held gap the clamp force falls as relaxation_fraction(t).
// - The engine keeps computing F_H (and its damping); the hook adds the difference F - F_H along the
//   contact normal on the petiole sphere and its reaction on the plate's sensed force
//   (World::set_geometry_load), so F_C and the fixed-force servo see the relaxed force. The total never
//   pulls (F >= 0: no adhesion); out of contact the arm keeps relaxing and adds nothing.
// - Per (petiole sphere, plate): the arm force and the last F_H are hook state (checkpointed).
#include <algorithm>

#include "effects/petiole_viscoelasticity.hpp"
#include "pull/hooks/hook_io.hpp"
#include "pull/hooks/hook_table.hpp"
#include "solver/contact/hertz_mindlin.hpp"

namespace plantdem::pull {

namespace {

class PetioleViscoelasticityHook : public EffectHook {
 public:
  PetioleViscoelasticityHook(const EffectValues& v, const HookSite& site)
      : petiole_(site.petiole), plates_(site.plates) {
    p_.relaxed_ratio = v.at("relaxed_ratio");
    p_.relaxation_time = v.at("relaxation_time");
    arm_.assign(petiole_.size() * plates_.size(), 0.0);
    last_.assign(arm_.size(), 0.0);
  }

  void before_step(dem::World& w, HookLoads& loads) override {
    const dem::Particles& p = w.particles();
    const double dt = w.dt();
    for (size_t k = 0; k < petiole_.size(); ++k) {
      const int i = petiole_[k];
      for (size_t g = 0; g < plates_.size(); ++g) {
        const dem::Geometry& geo = w.geometries()[plates_[g]];
        const dem::WallGap gap = dem::wall_gap(geo, p.x[i]);
        const double overlap = p.r[i] - gap.distance;
        double elastic = 0.0;
        if (overlap > 0.0) {
          dem::ContactGeometry cg;
          cg.overlap = overlap;
          cg.r_eff = p.r[i];
          cg.m_eff = p.m_contact[i];
          elastic = dem::hertz_mindlin_normal(w.interactions().pair(p.material[i], geo.def.material), cg).elastic;
        }
        const size_t s = k * plates_.size() + g;
        effects::MaxwellState arm{arm_[s]};
        const double total = effects::viscoelastic_step(p_, 1.0, arm, last_[s], elastic, dt);
        arm_[s] = arm.arm_force;
        last_[s] = elastic;
        if (overlap <= 0.0) continue;
        const dem::Vec3 extra = (std::max(total, 0.0) - elastic) * gap.normal;
        loads.particle[i] += extra;
        loads.geometry[plates_[g]] -= extra;
      }
    }
  }

  void save_state(std::ostream& out) const override {
    support::BinaryWriter w(out);
    w.vec(arm_);
    w.vec(last_);
  }
  void load_state(std::istream& in, const std::string& where) override {
    auto rd = hook_io::reader(in, where);
    hook_io::get_vec(rd, arm_, where, static_cast<long long>(arm_.size()));
    hook_io::get_vec(rd, last_, where, static_cast<long long>(last_.size()));
  }

 private:
  effects::PetioleViscoelasticityParams p_;
  std::vector<int> petiole_, plates_;
  std::vector<double> arm_, last_;
};

}  // namespace

std::unique_ptr<EffectHook> make_petiole_viscoelasticity_hook(const EffectValues& v, const HookSite& site,
                                                              const dem::World&) {
  if (site.petiole.empty() || site.plates.empty())
    throw InputError("petiole_viscoelasticity", "the pull has no petiole or no plates", "pull a plant with a petiole");
  return std::make_unique<PetioleViscoelasticityHook>(v, site);
}

}  // namespace plantdem::pull
