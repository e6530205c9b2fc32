// The diagnosis loop's curve model on pull::simulate() (see simulator.hpp).
#include "diagnosis/simulator.hpp"

#include "solver/error.hpp"

namespace plantdem::diagnosis {

pull::PullSpec spec_for(const pull::PullSpec& spec, const analysis::PullCondition& c) {
  pull::PullSpec s = spec;
  s.speed = c.pull_speed;
  s.mode = c.clamp_mode == analysis::ClampMode::fixed_force ? pull::ClampMode::fixed_force
                                                            : pull::ClampMode::until_no_slip;
  if (c.clamp_mode == analysis::ClampMode::fixed_force) s.clamp_force = c.clamp_force;
  s.run_dir.clear();
  return s;
}

PullSimulator make_simulator(const Model& plant, const std::string& plant_where, const pull::PullSpec& spec,
                             const pull::SimOptions& opt) {
  return PullSimulator(plant, plant_where, spec, opt);
}

std::vector<analysis::Recording> PullSimulator::run(const std::vector<Job>& req) const {
  std::vector<pull::SimJob> jobs;
  jobs.reserve(req.size());
  for (const auto& r : req)
    jobs.push_back({pull::Variant{r.effects, r.params, r.bed_seed}, spec_for(spec_, r.condition)});
  const auto results = pull::simulate(*plant_, where_, jobs, opt_);
  if (results.size() != jobs.size())
    throw StageError("simulate", "returned " + std::to_string(results.size()) + " pulls for " +
                                     std::to_string(jobs.size()) + " jobs");
  std::vector<analysis::Recording> out;
  out.reserve(results.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    const std::string key = pull::variant_key(jobs[i].variant);
    out.push_back(pull::to_recording(
        results[i], "simulated " + req[i].condition.label(true) + (key.empty() ? "" : " [" + key + "]")));
  }
  return out;
}

}  // namespace plantdem::diagnosis
