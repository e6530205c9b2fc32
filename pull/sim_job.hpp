#pragma once
// A job of a batch of pulls: one variant at one condition, and the job as simulate() runs it.
//
// Rationale.
// - A condition is a PullSpec (speed, clamp mode, clamp force, sample interval); the run folder and
//   the checkpoint and resume switches are not part of a batch job (a finished job is kept in the
//   result cache instead).
// - Beds. A bed is settled for the plant with only the bed-shaping parameters of the variant applied
//   (ModelParam::shapes_bed: soil contacts), so a variant that changes bonds, cohesion or the plate
//   friction pulls on the bed of the plant as given (same bed key), and one that changes a soil contact
//   settles its own.
// - Effects. A pull runs with the plant's effects and the variant's (merged_effects); the plant copy
//   handed to run_pull has its own list cleared, so the spec carries every effect exactly once.
#include <filesystem>
#include <string>

#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"
#include "pull/variant.hpp"

namespace plantdem::pull {

struct SimJob {
  Variant variant;
  PullSpec spec;  ///< condition (speed, mode, clamp_force) and sample interval; run_dir is ignored
};

struct SimOptions {
  bool quick = true;                ///< quick_bin() and apply_quick(), or the paper's bin
  int threads = 0;                  ///< cores for the batch (0: all); one pull per core
  std::filesystem::path cache_dir;  ///< finished pulls (empty: no cache)
  std::filesystem::path bed_cache;  ///< settled beds (empty: default_bed_cache())
  Progress progress;                ///< progress lines (may be empty)
};

/// One job as simulate() runs it: the changed plant (effects cleared), bin, the plant for the bed,
/// and the spec with the merged effects; its cache key and bed key.
struct PreparedJob {
  Model plant, bed_plant;
  BinConfig cfg;
  PullSpec spec;
  std::string key, bed;
};

/// The job made ready to run: variant applied, spec as simulate() runs it (after apply_quick when
/// quick; no run folder, snapshots or checkpoints), everything validated (InputError naming `where`),
/// the bed key set. The cache key is left empty (job_key()).
PreparedJob prepare_job(const Model& plant, const std::string& where, const SimJob& job,
                        const SimOptions& opt);

}  // namespace plantdem::pull
