#pragma once
// The diagnosis loop's Simulator on the real engine: each request becomes a pull::SimJob (the measured
// condition's speed, clamp mode and clamp force on a template spec) and the whole batch goes to
// pull::simulate() (parallel, cached); results come back as Recordings named after the variant.
#include <string>

#include "diagnosis/candidates.hpp"
#include "pull/simulate.hpp"

namespace plantdem::diagnosis {

/// A Simulator over pull::simulate(). `plant` must outlive the returned function. `spec` supplies
/// everything but the condition (sample interval, plates, ...).
Simulator make_simulator(const Model& plant, const std::string& plant_where, const pull::PullSpec& spec,
                         const pull::SimOptions& opt);

/// The spec of one request: `spec` with the condition's speed, mode and clamp force.
pull::PullSpec spec_for(const pull::PullSpec& spec, const analysis::PullCondition& c);

}  // namespace plantdem::diagnosis
