// `plantdem run SCENARIO.toml -o RUN_DIR [--json F] [--checkpoint-interval S] [--resume]`: the general
// scenario runner. Reads and validates the scenario (nothing is written when it is bad), runs it, writes
// RUN_DIR/sensors.csv (one row per save interval), RUN_DIR/run.h5 (the same time series and particle
// snapshots) with its ParaView sidecar RUN_DIR/run.xdmf, and RUN_DIR/summary.json (final time, steps,
// particles, energies, each sensor's last and peak values); --json writes the summary to F as well ("-"
// for standard output). --checkpoint-interval writes RUN_DIR/checkpoint.bin; --resume continues from it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "solver/scenario/scenario.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

struct RunArgs {
  std::string scenario;
  std::string run_dir;
  std::string json;
  int threads = 0;
  double checkpoint_interval = 0.0;
  bool resume = false;
};

void write_text(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    return;
  }
  write_text_atomically(path, text);
}

/// The files a run folder holds (see the header).
const std::vector<std::string> kRunFiles = {"sensors.csv", "summary.json", "run.h5", "run.xdmf", "checkpoint.bin"};

/// No output may be the scenario or a file it reads (model files, particle files, meshes), and the
/// run folder and --json must be writable: checked once the scenario is read, before the world is built.
void check_run_outputs(const scenario::ScenarioSpec& spec, const RunArgs& args) {
  std::vector<NamedPath> inputs = {{"SCENARIO", args.scenario}};
  for (const auto& m : spec.model_files) inputs.push_back({"the scenario's model_files", m});
  for (const auto& f : spec.particle_files) inputs.push_back({"the scenario's particle_file", f.path});
  for (const auto& g : spec.geometries)
    if (g.mesh && !g.mesh->file.empty()) inputs.push_back({"the scenario's mesh file", g.mesh->file});
  const NamedPath folder{"-o", args.run_dir};
  check_outputs(inputs, {{"--json", args.json == "-" ? std::string() : args.json}}, {folder});
  check_not_inputs(inputs, files_in(folder, kRunFiles));
}

void run(const RunArgs& args) {
  scenario::ScenarioSpec spec = scenario::parse_scenario_file(args.scenario);
  check_run_outputs(spec, args);
  if (args.threads > 0) spec.simulation.threads = args.threads;
  scenario::RunOptions options;
  options.checkpoint_interval = args.checkpoint_interval;
  options.resume = args.resume;
  const scenario::RunSummary s = scenario::run_scenario(spec, args.run_dir, options);
  const std::string json = scenario::summary_json(s);
  write_text((std::filesystem::path(args.run_dir) / "summary.json").string(), json);
  if (!args.json.empty()) write_text(args.json, json);
  std::fprintf(stderr, "plantdem run: %s%ld steps of %.4g s to t = %.6g s, %d particles, %.2f s wall -> %s\n",
               s.resumed ? "resumed, " : "", s.steps, s.time_step, s.final_time, s.particles, s.wall_seconds, args.run_dir.c_str());
}

}  // namespace

void register_run(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run a DEM scenario (docs/scenario-format.md): sensors to RUN_DIR/sensors.csv and run.h5, "
             "snapshots to run.h5 (ParaView: run.xdmf), summary to RUN_DIR/summary.json");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML)")->required();
  sub->add_option("-o,--output", args->run_dir, "Run folder (created)")->required();
  sub->add_option("--json", args->json, "Also write the JSON summary here ('-': standard output)");
  sub->add_option("--threads", args->threads, "OpenMP threads (default: the scenario's, else all)");
  sub->add_option("--checkpoint-interval", args->checkpoint_interval,
                  "Write RUN_DIR/checkpoint.bin every S seconds of simulated time, and at the end (0: never)");
  sub->add_flag("--resume", args->resume,
                "Continue from RUN_DIR/checkpoint.bin (same scenario and thread count: bit-identical)");
  sub->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
