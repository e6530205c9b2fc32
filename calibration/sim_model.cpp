#include "calibration/sim_model.hpp"

#include "pull/soil_bed.hpp"

namespace plantdem::calibration {

std::vector<ParamInfo> pull_params(const Model& plant, bool quick) {
  const pull::BinConfig cfg = quick ? pull::quick_bin() : pull::paper_bin();
  std::vector<ParamInfo> out;
  for (const auto& p : pull::model_params())
    out.push_back({p.name, p.unit, p.min, p.max, pull::model_param_value(plant, cfg, p.name)});
  return out;
}

SimModel::SimModel(const Model& plant, std::string plant_where, std::string plant_key, bool quick,
                   std::filesystem::path cache_dir, int threads, pull::Progress progress,
                   std::filesystem::path bed_cache)
    : plant_(&plant), where_(std::move(plant_where)), plant_key_(std::move(plant_key)), quick_(quick) {
  opt_.quick = quick;
  opt_.threads = threads;
  opt_.cache_dir = std::move(cache_dir);
  opt_.progress = std::move(progress);
  opt_.bed_cache = std::move(bed_cache);
}

std::vector<pull::SimJob> SimModel::sim_jobs(const std::vector<Job>& jobs) const {
  std::vector<pull::SimJob> out;
  for (const auto& j : jobs) {
    pull::SimJob s;
    s.variant.effects = j.effects;
    s.variant.params = j.params;
    s.spec.speed = j.condition.pull_speed;
    if (j.condition.clamp_mode == analysis::ClampMode::fixed_force) {
      s.spec.mode = pull::ClampMode::fixed_force;
      s.spec.clamp_force = j.condition.clamp_force;
    }
    // simulate() applies the quick configuration's protocol change itself (opt_.quick).
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<analysis::Recording> SimModel::run(const std::vector<Job>& jobs) const {
  const auto results = pull::simulate(*plant_, where_, sim_jobs(jobs), opt_);
  std::vector<analysis::Recording> out;
  for (std::size_t k = 0; k < results.size(); ++k)
    out.push_back(pull::to_recording(results[k], "simulated pull " + std::to_string(k + 1)));
  return out;
}

}  // namespace plantdem::calibration
