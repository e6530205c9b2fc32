// A batch job made ready to run (pull/sim_job.hpp).
#include "pull/sim_job.hpp"

namespace plantdem::pull {

PreparedJob prepare_job(const Model& plant, const std::string& where, const SimJob& job,
                        const SimOptions& opt) {
  PreparedJob p;
  p.plant = plant;
  p.cfg = opt.quick ? quick_bin() : paper_bin();
  apply_variant(job.variant, p.plant, p.cfg, where);
  // The bed: the plant as given with only the soil contacts of the variant.
  p.bed_plant = plant;
  BinConfig unused = p.cfg;  // bed-shaping parameters are contact pairs of the plant: the bin is untouched
  for (const auto& [name, v] : job.variant.params)
    if (find_model_param(name, where).shapes_bed) set_model_param(name, v, p.bed_plant, unused, where);
  p.bed_plant.effects.clear();
  p.spec = job.spec;
  if (opt.quick) apply_quick(p.spec);
  p.spec.run_dir.clear();
  p.spec.snapshot_interval = 0.0;
  p.spec.checkpoint_interval = 0.0;
  p.spec.resume = false;
  p.spec.interrupt_at = 0.0;
  p.spec.effects = merged_effects(plant, job.variant);
  p.plant.effects.clear();
  check_effect_list(plant.effects, where);
  validate_pull(p.plant, p.cfg, p.spec, where);
  p.bed = bed_key(p.bed_plant, p.cfg);
  return p;
}

}  // namespace plantdem::pull
