#pragma once
// Model variants and batches of pulls: the one entry point through which synth-bench, diagnose,
// add-effect and calibrate run simulations.
//
// Rationale.
// - A variant (pull/variant.hpp) is the plant as given plus candidate effects switched on and model
//   parameters changed by name (pull/model_params.hpp: X1-X5 of paper 3.1.2 and the contact
//   parameters). The model file itself is never edited by a variant.
// - A job (pull/sim_job.hpp) is one variant at one condition (PullSpec: speed, clamp mode, clamp
//   force). simulate() runs a batch of jobs on the machine's cores (one pull per thread,
//   support/job_pool.hpp), settles each distinct bed once, and keeps every finished pull in a cache
//   folder (pull/result_cache.hpp) keyed by everything that shapes it (pull/cache_key.hpp: plant
//   content, variant, spec, configuration, engine version and build), so an interrupted loop resumes
//   from the pulls already done and the same variant is never simulated twice.
// - Beds are prepared before the pool starts, each on all the batch's threads.
// - This header includes the pieces, so a caller includes it alone.
#include <string>
#include <vector>

#include "pull/cache_key.hpp"
#include "pull/effect_hooks.hpp"
#include "pull/model_params.hpp"
#include "pull/protocol.hpp"
#include "pull/result_cache.hpp"
#include "pull/sim_job.hpp"
#include "pull/soil_bed.hpp"
#include "pull/variant.hpp"
#include "support/recorded_series.hpp"

namespace plantdem::pull {

/// Runs every job (cached ones are read back), in parallel; results in job order. Throws InputError for
/// a bad variant or spec before any job runs.
std::vector<PullResult> simulate(const Model& plant, const std::string& plant_where,
                                 const std::vector<SimJob>& jobs, const SimOptions& opt);

/// The pull's sensor series as a Recording (t, F_L, F_L1, F_L2, F_C, eta in SI; condition from the spec),
/// what analysis/compare and the loop's fits read; `source` names it in messages.
support::Recording to_recording(const PullResult& r, const std::string& source);

}  // namespace plantdem::pull
