// capillary_cohesion in a pull: pendular liquid bridges (effects/capillary_cohesion.hpp) between soil
// spheres, and between soil spheres and plant spheres.
//
// Rationale.
// - The water sits in the soil: a soil sphere of radius r holds w = S n / (1 - n) (4/3 pi r^3), shared
//   over its Z bridges, and a bridge gets its share from both ends, V = (w_i + w_j) / Z; a plant sphere
//   brings none (the bridge to the plant is half that of two soil spheres of the same size). Two soil
//   spheres of one radius get bridge_volume(r), the kernel's V.
// - A pair feels capillary_force(r_i, r_j, gap, V) (attractive, along the centre line, equal and
//   opposite) while its surface gap is below the rupture distance, in contact or apart; the bridge
//   acts in addition to the contact law (and to the soil's JKR cohesion, which stands for the
//   calibrated bed's cohesion: this is the moisture the model lacks). Plant-plant pairs have none.
// - Pairs come from the hook's own half list (solver/neighbor.hpp, same-body pairs skipped) with a
//   margin of the largest rupture distance plus a skin of the same size, rebuilt when a particle has
//   moved half the skin since the last build: every pair within the rupture distance is on it. Serial
//   and in list order, so the sums do not depend on threads. The list's build positions are hook state
//   (checkpointed): a resumed pull rebuilds the same list.
#include <algorithm>
#include <cmath>

#include "effects/capillary_cohesion.hpp"
#include "pull/hooks/hook_io.hpp"
#include "pull/hooks/hook_table.hpp"
#include "solver/neighbor.hpp"

namespace plantdem::pull {

namespace {

class CapillaryCohesionHook : public EffectHook {
 public:
  CapillaryCohesionHook(const EffectValues& v, const HookSite& site, const dem::World& w) : soil_(site.is_soil) {
    p_.saturation = v.at("saturation");
    p_.porosity = v.at("porosity");
    p_.coordination = v.at("coordination");
    p_.surface_tension = v.at("surface_tension");
    p_.contact_angle = v.at("contact_angle");
    const dem::Particles& p = w.particles();
    water_.assign(static_cast<size_t>(p.size()), 0.0);
    double vmax = 0.0;
    for (int i = 0; i < p.size(); ++i)
      if (soil_[i]) {
        water_[i] = effects::bridge_volume(p_, p.r[i]);
        vmax = std::max(vmax, water_[i]);
      }
    reach_ = vmax > 0.0 ? effects::rupture_distance(vmax, p_.contact_angle) : 0.0;
  }

  void before_step(dem::World& w, HookLoads& loads) override {
    if (!(reach_ > 0.0)) return;  // dry soil: no bridges
    const dem::Particles& p = w.particles();
    if (x_build_.empty() || moved_too_far(p)) build(p.x, p);
    for (int i = 0; i < list_.rows(); ++i)
      for (int k = list_.start[i]; k < list_.start[i + 1]; ++k) {
        const int j = list_.nbr[k];
        if (!soil_[i] && !soil_[j]) continue;
        const dem::Vec3 d = p.x[i] - p.x[j];
        const double reach = p.r[i] + p.r[j] + reach_;
        const double dist2 = d.squaredNorm();
        if (dist2 >= reach * reach) continue;
        const double dist = std::sqrt(dist2);
        const double volume = 0.5 * (water_[i] + water_[j]);
        const double f = effects::capillary_force(p.r[i], p.r[j], dist - p.r[i] - p.r[j], volume, p_.surface_tension,
                                                  p_.contact_angle);
        if (f == 0.0) continue;
        const dem::Vec3 pull = (f / dist) * d;  // on j towards i
        loads.particle[i] -= pull;
        loads.particle[j] += pull;
      }
  }

  void save_state(std::ostream& out) const override {
    std::vector<double> flat;
    for (const dem::Vec3& x : x_build_) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
    support::BinaryWriter(out).vec(flat);
  }
  void load_state(std::istream& in, const std::string& where) override {
    std::vector<double> flat;
    auto rd = hook_io::reader(in, where);
    hook_io::get_vec(rd, flat, where);
    std::vector<dem::Vec3> x;
    for (size_t k = 0; k + 2 < flat.size(); k += 3) x.emplace_back(flat[k], flat[k + 1], flat[k + 2]);
    if (x.empty()) {
      x_build_.clear();
      list_ = {};
      return;
    }
    if (x.size() != water_.size())
      throw InputError(where, "has capillary state for " + std::to_string(x.size()) + " particles, the pull has " +
                       std::to_string(water_.size()), "resume with the plant, options and bed that wrote it");
    pending_ = std::move(x);
  }

 private:
  bool moved_too_far(const dem::Particles& p) const {
    const double half = 0.5 * reach_;
    for (int i = 0; i < p.size(); ++i)
      if ((p.x[i] - x_build_[i]).squaredNorm() > half * half) return true;
    return false;
  }
  void build(const std::vector<dem::Vec3>& x, const dem::Particles& p) {
    if (!pending_.empty()) {  // resumed: the list of the saved build positions
      x_build_ = std::move(pending_);
      pending_.clear();
      dem::build_half_list(x_build_, p.r, p.body, 2.0 * reach_, list_);
      if (!moved_too_far(p)) return;
    }
    x_build_ = x;
    dem::build_half_list(x_build_, p.r, p.body, 2.0 * reach_, list_);
  }

  effects::CapillaryCohesionParams p_;
  std::vector<unsigned char> soil_;
  std::vector<double> water_;  ///< m^3, per particle: its share w / Z of a bridge, times 2
  double reach_ = 0.0;         ///< m, largest rupture distance (also the list's skin)
  dem::PairList list_;
  std::vector<dem::Vec3> x_build_, pending_;
};

}  // namespace

std::unique_ptr<EffectHook> make_capillary_cohesion_hook(const EffectValues& v, const HookSite& site,
                                                         const dem::World& w) {
  if (site.is_soil.size() != static_cast<size_t>(w.particles().size()))
    throw InputError("capillary_cohesion", "the pull's soil flags do not cover its particles", "");
  return std::make_unique<CapillaryCohesionHook>(v, site, w);
}

}  // namespace plantdem::pull
