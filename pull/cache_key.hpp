#pragma once
// The cache key of a batch job: SHA-256 of everything that shapes its sensor series, so a finished pull
// is found again by what it is, never by where or when it ran.
//
// Rationale.
// - The key text holds the cache format, the engine version and the engine build (SHA-256 of the
//   running executable: the version string alone does not change when the engine's code does, and a
//   pull cached by another build may differ from what this one computes), the plant's content
//   (provenance excluded), its effects, the variant key, the spec's fields that shape the series, the
//   bin configuration as the job runs it, and the bed key. Doubles are written to 17 digits.
#include <string>

#include "pull/sim_job.hpp"

namespace plantdem::pull {

/// The cache key of one job (64 hex digits): SHA-256 of the plant's content (provenance excluded), the
/// variant key, the merged effects, the spec and the bin configuration as simulate() runs them (after
/// apply_quick when quick), the engine version and the engine build (SHA-256 of the running executable).
std::string job_key(const Model& plant, const SimJob& job, const SimOptions& opt);

/// The same key of a job already prepared (prepare_job) from `plant` and variant `v`.
std::string job_key(const Model& plant, const PreparedJob& p, const Variant& v);

}  // namespace plantdem::pull
