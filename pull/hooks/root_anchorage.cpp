// root_anchorage in a pull: the fibrous roots as a fibre bundle (effects/root_anchorage.hpp) between the
// corm and the soil bed.
//
// Rationale.
// - The roots run from the corm to anchor points in the bed beyond the modelled soil (the root zone
//   reaches past the trough's few centimetres of soil around the corm); the anchors are fixed, so the
//   roots' reaction goes to the ground, not to soil spheres. Their extension is the corm's rise: the
//   mass-weighted mean height of the corm particles minus its value when the pull starts (vertical
//   only: the pull is vertical; a sinking corm leaves the roots slack).
// - Every step the bundle is stretched to that extension (stretch(): fibres whose breaking extension is
//   reached break and stay broken) and its tension acts downward on the corm, shared among the corm
//   particles by mass, so a vertical clump of spheres gets no torque from it.
// - The roots' breaking strains are drawn from the bed's seed (HookSite::seed): the same bed, the same
//   roots; the broken flags are hook state (checkpointed).
#include <cmath>
#include <numeric>

#include "effects/root_anchorage.hpp"
#include "pull/hooks/hook_io.hpp"
#include "pull/hooks/hook_table.hpp"

namespace plantdem::pull {

namespace {

effects::RootAnchorageParams params(const EffectValues& v) {
  effects::RootAnchorageParams p;
  p.fibres = static_cast<int>(std::lround(v.at("fibres")));
  p.modulus = v.at("modulus");
  p.diameter = v.at("diameter");
  p.length = v.at("length");
  p.strain_shape = v.at("strain_shape");
  p.strain_scale = v.at("strain_scale");
  return p;
}

class RootAnchorageHook : public EffectHook {
 public:
  RootAnchorageHook(const EffectValues& v, const HookSite& site, const dem::World& w)
      : bundle_(effects::make_fibre_bundle(params(v), site.seed)), corm_(site.corm) {
    const dem::Particles& p = w.particles();
    double m = 0.0;
    for (int i : corm_) m += p.m[i];
    for (int i : corm_) share_.push_back(p.m[i] / m);
    z0_ = height(w);
  }

  void before_step(dem::World& w, HookLoads& loads) override {
    const effects::BundleResponse r = effects::stretch(bundle_, height(w) - z0_);
    for (size_t k = 0; k < corm_.size(); ++k) loads.particle[corm_[k]].z() -= r.force * share_[k];
  }

  void save_state(std::ostream& out) const override {
    support::BinaryWriter w(out);
    w.pod(z0_);
    w.vec(bundle_.broken);
  }
  void load_state(std::istream& in, const std::string& where) override {
    auto rd = hook_io::reader(in, where);
    z0_ = rd.pod<double>();
    hook_io::get_vec(rd, bundle_.broken, where, static_cast<long long>(bundle_.breaking_extension.size()));
  }

 private:
  double height(const dem::World& w) const {
    const dem::Particles& p = w.particles();
    double z = 0.0;
    for (size_t k = 0; k < corm_.size(); ++k) z += share_[k] * p.x[corm_[k]].z();
    return z;
  }

  effects::FibreBundle bundle_;
  std::vector<int> corm_;
  std::vector<double> share_;
  double z0_ = 0.0;
};

}  // namespace

void check_root_anchorage(const EffectValues& v, double, const std::string& where) {
  const double n = v.at("fibres");
  if (n != std::round(n))
    throw InputError(where, "root_anchorage.fibres = " + std::to_string(n) + " is not a whole number of roots",
                     "give a whole number, e.g. root_anchorage.fibres=20");
}

std::unique_ptr<EffectHook> make_root_anchorage_hook(const EffectValues& v, const HookSite& site, const dem::World& w) {
  if (site.corm.empty()) throw InputError("root_anchorage", "the plant has no corm particles", "pull a plant with a corm");
  return std::make_unique<RootAnchorageHook>(v, site, w);
}

}  // namespace plantdem::pull
