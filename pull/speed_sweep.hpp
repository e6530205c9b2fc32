#pragma once
// Several pull speeds of one plant on one settled bed (plantdem pull --speed 0.1,0.2,...), the runs in
// parallel with the threads split among them.
//
// Rationale.
// - With a clamp force (paper 3.3) nothing before the rise depends on the pull speed: the plates close,
//   servo-driven, until they hold the force, and only then rise at the pull speed. For the paper's plant
//   that approach and squeeze are 2.0 of the 2.3 s simulated at 0.3 m/s. A sweep therefore runs them
//   once, on every thread, stops at the end of the step that starts the rise with a checkpoint there
//   (PullSpec::stop_at_rise), and continues each speed from a copy of that checkpoint and of its
//   run.h5.tmp (PullSpec::from_shared_squeeze). The engine gives the same bits at any thread count, so
//   each speed's curves are those of its own pull from the start; the validation tests compare them.
// - If the shared part ends before the rise (the force is never reached, the time limit), every speed
//   runs on its own as it would have without sharing, so each gets its own result and its own report.
// - Until no slip (paper 3.2) the plates rise while they close: nothing is shared.
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"

namespace plantdem::pull {

/// Runs every spec (validated, each with its run folder) on the one bed with `threads` threads in all;
/// results in spec order. With a clamp force, more than one spec, no checkpoint or resume asked for
/// and `share`, the approach and squeeze run once in `shared_dir` (made, and removed at the end).
/// Without `errors`, the first failure is rethrown once every run has ended. With it, each run that
/// failed leaves its exception there (null for the runs that ended, whose results stand), so the speeds
/// that ended can still be written; a failure of the shared squeeze, which every speed needs, is thrown.
std::vector<PullResult> run_speed_sweep(const Model& plant, const SettledBed& bed, const BinConfig& cfg,
                                        const std::vector<PullSpec>& specs, const std::string& model_where,
                                        int threads, const std::filesystem::path& shared_dir,
                                        const Progress& progress = {}, bool share = true,
                                        std::vector<std::exception_ptr>* errors = nullptr);

/// True when run_speed_sweep shares the approach and squeeze of these specs.
bool shares_squeeze(const std::vector<PullSpec>& specs);

}  // namespace plantdem::pull
