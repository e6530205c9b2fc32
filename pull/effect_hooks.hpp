#pragma once
// Candidate physical effects (effects/effect_table.hpp) switched on in a pull: which ones, with which
// parameter values, and the hooks through which run_pull applies them (pull/protocol.cpp).
//
// Rationale.
// - The effects library holds pure kernels; how each one acts in a pull (on which particles, from which
//   state, with what reaction) is its hook: one file per effect in pull/hooks/, one row per effect in
//   pull/hooks/hook_table.hpp, keyed by the effect's name. run_pull knows hooks only through
//   EffectHooks below, so adding an effect is its kernel file, its effects-table row, its hook file and
//   its hook-table row.
// - A hook sees the world between steps. It adds forces (per particle, and the reactions the plates'
//   sensors feel) computed from the state after the last step, or changes an interaction parameter;
//   the forces act in the next step's force pass. The lag of one step is far below the time scales the
//   effects describe (relaxation, breaking, drag: ms and more; the step: ~1e-6 s).
// - The forces go through the engine's per-particle external force (Particle f_ext: EffectHooks
//   writes it every step as its value at the start plus the hooks' loads) and World::set_geometry_load;
//   clump members pass their share on to the clump, forces and torques, as every member force does.
// - With no effect switched on EffectHooks holds nothing and touches nothing: the pull is the same,
//   bit for bit, as one without the effects machinery.
// - Hook state (broken roots, Maxwell arms, the raw sensor history, the capillary list's build
//   positions) goes into the pull's checkpoint, so a pull with effects resumes bit-identically.
#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solver/world.hpp"

namespace plantdem::pull {

/// One effect switched on, with parameter values by name (SI, as in the effects table); a parameter
/// not named takes its table default. The type a plant model carries its effects in (solver/model.hpp).
using EffectSetting = plantdem::EffectSetting;

/// The effects a pull of `plant` runs with: the plant's own (Model::effects), then `extra`; an effect
/// of `extra` with the name of a plant effect replaces it.
std::vector<EffectSetting> pull_effects(const Model& plant, const std::vector<EffectSetting>& extra);

/// Every parameter of one effect with its value (the setting's, else the table default).
using EffectValues = std::map<std::string, double, std::less<>>;

/// Who is who in the world of a pull, as hooks need it (world indices).
struct HookSite {
  std::vector<int> corm;               ///< particles of the corm (clump members)
  std::vector<int> petiole;            ///< particles of the petiole-like organs
  std::vector<int> clamp;              ///< petiole particles between the plates (the V_plant monitors)
  std::vector<unsigned char> is_soil;  ///< per world particle: 1 for a soil sphere
  std::vector<int> plates;             ///< geometry indices of the clamp plates
  std::vector<dem::Vec3> plate_normals;  ///< per plate: unit normal of its face towards the petiole
  std::vector<int> petiole_materials;  ///< world materials of the petiole-like organs
  int plate_material = -1;             ///< world material of the plates
  double surface = 0.0;                ///< m, soil surface height (world z)
  double sample_interval = 0.0;        ///< s, between recorded samples
  std::uint64_t seed = 1;              ///< random draws of an effect (the bed's seed)
};

/// Loads a hook adds for the coming step.
struct HookLoads {
  std::vector<dem::Vec3> particle;  ///< N, per world particle, added to its external force
  std::vector<dem::Vec3> geometry;  ///< N, per geometry, added to the force its sensor reads
};

/// The recorded forces of one sample (raw in, as recorded out).
struct ForceReading {
  double f_l1 = 0.0, f_l2 = 0.0, f_c = 0.0;  ///< N
};

/// How one effect acts in a pull.
class EffectHook {
 public:
  virtual ~EffectHook() = default;
  /// Before every step, from the state after the last one: add forces to `loads`, or set interaction
  /// parameters of `w`.
  virtual void before_step(dem::World& w, HookLoads& loads) {
    (void)w;
    (void)loads;
  }
  /// A sensor effect: turns the sample just taken into what the sensor records.
  virtual void on_sample(ForceReading& r) { (void)r; }
  virtual void save_state(std::ostream& out) const { (void)out; }
  virtual void load_state(std::istream& in, const std::string& where) {
    (void)in;
    (void)where;
  }
};

/// Every parameter of `s` resolved (table defaults for the missing ones); InputError naming `where` for an
/// unknown effect or parameter or a value outside its range.
EffectValues resolve_effect(const EffectSetting& s, const std::string& where);

/// Throws InputError naming `where` (e.g. "effects") for an unknown effect, an effect with no pull hook,
/// an effect named twice, an unknown parameter, a value outside its range or one the pull cannot use
/// (e.g. a platform frequency above the Nyquist frequency of `sample_interval`).
void validate_effects(const std::vector<EffectSetting>& effects, double sample_interval, const std::string& where);

/// The effects of a pull, applied through their hooks.
class EffectHooks {
 public:
  EffectHooks() = default;
  /// `w` initialised; `effects` validated (validate_effects).
  EffectHooks(const std::vector<EffectSetting>& effects, const HookSite& site, dem::World& w);
  EffectHooks(EffectHooks&&) noexcept;
  EffectHooks& operator=(EffectHooks&&) noexcept;
  ~EffectHooks();

  bool empty() const { return hooks_.empty(); }
  /// Call right before every w.step().
  void before_step(dem::World& w);
  /// Call on every sample as it is taken.
  void on_sample(ForceReading& r);
  /// Names and values of the effects, in order (checkpoint identity).
  const std::string& key() const { return key_; }
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in, const std::string& where);

 private:
  std::vector<std::unique_ptr<EffectHook>> hooks_;
  std::string key_;
  std::vector<dem::Vec3> base_force_;  ///< external forces of the world before any hook
  HookLoads loads_;
};

}  // namespace plantdem::pull
