#pragma once
// The diagnosis loop's curve model on the real engine: each job becomes a pull::SimJob (the measured
// condition's speed, clamp mode and clamp force on a template spec) and the whole batch goes to
// pull::simulate() (parallel, cached); results come back as Recordings named after the variant.
#include <string>

#include "analysis/curve_model.hpp"
#include "pull/simulate.hpp"

namespace plantdem::diagnosis {

/// The curve model over pull::simulate(). `plant` must outlive it; `spec` supplies everything but the
/// condition (sample interval, plates, ...).
class PullSimulator : public analysis::CurveModel {
 public:
  PullSimulator(const Model& plant, std::string plant_where, pull::PullSpec spec, pull::SimOptions opt)
      : plant_(&plant), where_(std::move(plant_where)), spec_(std::move(spec)), opt_(std::move(opt)) {}
  std::vector<analysis::Recording> run(const std::vector<Job>& jobs) const override;

 private:
  const Model* plant_;
  std::string where_;
  pull::PullSpec spec_;
  pull::SimOptions opt_;
};

/// The curve model over pull::simulate() for `plant` (which must outlive it).
PullSimulator make_simulator(const Model& plant, const std::string& plant_where, const pull::PullSpec& spec,
                             const pull::SimOptions& opt);

/// The spec of one job: `spec` with the condition's speed, mode and clamp force.
pull::PullSpec spec_for(const pull::PullSpec& spec, const analysis::PullCondition& c);

}  // namespace plantdem::diagnosis
