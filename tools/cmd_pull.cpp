// `plantdem pull PLANT.h5 --speed 0.3[,0.5,...] [--clamp-force N] [--quick] -o RUN_DIR [--json F]`:
// the simulated clamp-and-pull bench (paper 2.3, 3.2-3.3) on a plant model. The soil bed is settled once
// per set of inputs and reused from the bed cache; several speeds run in parallel on that bed, each in
// its own run folder (RUN_DIR itself for one speed, RUN_DIR/pull_<v>_m_s for several), which holds
// sensors.csv, summary.json, pull.png and run.h5 + run.xdmf (particle snapshots, --snapshot-interval).
// With --clamp-force the speeds share the approach and squeeze, which no pull speed reaches.
// `--set X4=1e4` changes a model parameter for this pull only (as synth-bench's truth does); the plant
// file is not edited, and the summary records the values used.
#include <algorithm>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pull/protocol.hpp"
#include "pull/pull_output.hpp"
#include "pull/soil_bed.hpp"
#include "pull/speed_sweep.hpp"
#include "pull/variant.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/output_paths.hpp"
#include "support/job_pool.hpp"
#include "tools/commands.hpp"
#include "tools/sim_options.hpp"

namespace plantdem::tools {

namespace {

struct Args {
  std::string plant, out, json_path, speeds = "0.3";
  std::vector<std::string> sets;  ///< --set NAME=VALUE: model parameters changed for this pull
  SimFlags sim;
  ClampFlags clamp;
  double plate_height = 0.05;
  double gap = 0.0;
  CLI::Option* gap_option = nullptr;  ///< --gap (absent: the configuration's gap)
  double sample_rate = 1000.0;
  double snapshot_interval = 0.005;
  double checkpoint_interval = 0.0;
  bool resume = false;
  double interrupt_at = 0.0;
  int seed = 1;
  bool no_active_zone = false;
  bool subcycle_bonds = false;
  bool soil_step = false;
  double rayleigh_fraction = 0.0;
  bool no_shared_squeeze = false;
  std::string bonded_contact = "parallel";
  std::string command;
};

/// One spec per speed, each with its run folder (RUN_DIR itself for one speed).
std::vector<pull::PullSpec> pull_specs(const Args& a, const std::vector<double>& speeds) {
  std::vector<pull::PullSpec> specs;
  for (double v : speeds) {
    pull::PullSpec s;
    s.speed = v;
    apply_clamp(a.clamp, s);
    if (a.sim.quick) pull::apply_quick(s);
    s.plates.bottom = a.plate_height;
    if (a.gap_option && a.gap_option->count() > 0) s.plates.gap = a.gap;
    if (!(a.sample_rate > 0.0)) throw InputError("--sample-rate", "must be positive", "e.g. 1000");
    s.sample_interval = 1.0 / a.sample_rate;
    s.snapshot_interval = a.snapshot_interval;
    s.checkpoint_interval = a.checkpoint_interval;
    s.resume = a.resume;
    s.interrupt_at = a.interrupt_at;
    s.run_dir = (speeds.size() == 1 ? std::filesystem::path(a.out)
                                    : std::filesystem::path(a.out) / ("pull_" + speed_label(v) + "_m_s"))
                    .string();
    specs.push_back(s);
  }
  return specs;
}

/// What a failed run threw, in one line.
std::string what_failed(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "an unknown error";
  }
}

/// Writes the folder of each run that ended, prints its line, and writes --json; then throws StageError
/// naming the speeds that failed (`errors`, each with its message) and those at which the plant stayed
/// in the soil, after every output of the runs that ended is written.
void write_results(const Args& a, const std::vector<pull::PullSpec>& specs,
                   const std::vector<pull::PullResult>& results, const std::vector<std::exception_ptr>& errors,
                   const pull::SettledBed& bed, const pull::BinConfig& cfg, const pull::RunInfo& info) {
  nlohmann::json all = nlohmann::json::array();
  std::vector<std::string> not_out, failed;
  for (size_t k = 0; k < specs.size(); ++k) {
    if (k < errors.size() && errors[k]) {
      failed.push_back("at " + speed_label(specs[k].speed) + " m/s: " + what_failed(errors[k]));
      std::cout << "pull " << speed_label(specs[k].speed) << " m/s: FAILED (below); no outputs\n";
      continue;
    }
    const std::filesystem::path dir = specs[k].run_dir;
    const pull::PullResult& r = results[k];
    const bool plotted = pull::write_run(dir, r, bed, cfg, info);
    all.push_back(nlohmann::json::parse(pull::summary_json(r, bed, cfg, info, plotted)));
    all.back()["run_dir"] = dir.string();
    std::cout << "pull " << speed_label(r.spec.speed) << " m/s: F_C " << r.f_c_slip_stop << " N, F_L peak "
              << r.f_l_peak << " N at " << r.t_peak << " s, "
              << (r.detached ? "out at " + std::to_string(r.t_detach) + " s" : std::string("NOT out of the soil"))
              << ", hanging " << r.f_l_hang << " N (plant + carried soil " << r.hanging_weight << " N); "
              << r.steps << " steps in " << r.wall_seconds << " s -> " << dir.string() << "\n";
    if (!r.detached) not_out.push_back(speed_label(r.spec.speed));
  }
  if (!a.json_path.empty() && !all.empty())
    write_text_atomically(a.json_path, (specs.size() == 1 ? all[0] : nlohmann::json{{"runs", all}}).dump(2) + "\n");
  if (!failed.empty()) {
    std::string list;
    for (const auto& s : failed) list += (list.empty() ? "" : "; ") + s;
    throw StageError("pull", std::to_string(failed.size()) + " of " + std::to_string(specs.size()) +
                                 " speeds failed (the outputs of the others are written): " + list);
  }
  if (!not_out.empty()) {
    std::string list;
    for (const auto& s : not_out) list += (list.empty() ? "" : ", ") + s;
    throw StageError("pull", "the plant was not out of the soil within the time limit at " + list +
                                 " m/s (outputs written; see the notes in summary.json)");
  }
}

/// The files each run folder holds (pull/pull_output.hpp, run.h5 and its sidecar, the checkpoint).
const std::vector<std::string> kRunFiles = {"sensors.csv", "summary.json", "pull.png", "run.h5", "run.xdmf",
                                            "checkpoint.bin"};

void run(const Args& a) {
  const std::vector<double> speeds = parse_speeds(a.speeds);
  pull::BinConfig cfg = bin_config(a.sim.quick);
  cfg.soil.seed = static_cast<std::uint64_t>(a.seed);
  if (a.no_active_zone) cfg.zone.enabled = false;
  if (a.subcycle_bonds) cfg.subcycle_bonds = true;
  if (a.soil_step) cfg.soil_step = true;
  cfg.pull_rayleigh_fraction = a.rayleigh_fraction;
  if (a.bonded_contact == "none") cfg.bonded_contact = dem::BondedContact::none;
  const std::vector<pull::PullSpec> specs = pull_specs(a, speeds);
  // The plant is neither the summary nor a file of a run folder, and both can be written: before the
  // plant is read, and long before a bed is settled.
  const std::vector<NamedPath> inputs = {{"PLANT", a.plant}};
  check_outputs(inputs, {{"--json", a.json_path}}, {{"-o", a.out}});
  for (const auto& s : specs) check_not_inputs(inputs, files_in({"-o", s.run_dir}, kRunFiles));
  pull::Variant changed;
  for (const std::string& s : a.sets) pull::add_assignment(changed, s, "--set");
  Model plant = io::read_model(a.plant);
  pull::apply_variant(changed, plant, cfg, "--set");
  // Everything is checked before anything runs.
  for (const auto& s : specs) pull::validate_pull(plant, cfg, s, a.plant);

  const int threads = support::resolve_threads(a.sim.threads);
  std::mutex out_mutex;
  auto say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(out_mutex);
    std::cerr << line << "\n";
  };
  const pull::SettledBed bed = pull::prepare_bed(plant, cfg, bed_cache_dir(a.sim), a.plant, say, threads);
  const pull::RunInfo info{a.plant, io::sha256_file(a.plant), a.command};
  // With a clamp force the speeds share the approach and squeeze (pull/speed_sweep.hpp), in a folder
  // of RUN_DIR that is removed when they are done.
  // One speed's failure is its own error; in a sweep, the speeds that ended are written first.
  std::vector<std::exception_ptr> errors;
  const auto results = pull::run_speed_sweep(plant, bed, cfg, specs, a.plant, threads,
                                             std::filesystem::path(a.out) / ".shared-squeeze", say,
                                             !a.no_shared_squeeze, specs.size() > 1 ? &errors : nullptr);
  write_results(a, specs, results, errors, bed, cfg, info);
}

/// The equivalent command line, for provenance.
std::string command_line(const Args& a) {
  std::ostringstream c;
  c << "plantdem pull " << a.plant << " --speed " << a.speeds;
  if (a.clamp.fixed()) c << " --clamp-force " << a.clamp.force;
  if (a.sim.quick) c << " --quick";
  if (a.no_active_zone) c << " --no-active-zone";
  if (a.subcycle_bonds) c << " --subcycle-bonds";
  if (a.soil_step) c << " --soil-step";
  if (a.rayleigh_fraction != 0.0) c << " --rayleigh-fraction " << a.rayleigh_fraction;
  if (a.no_shared_squeeze) c << " --no-shared-squeeze";
  if (a.bonded_contact != "parallel") c << " --bonded-contact " << a.bonded_contact;
  for (const std::string& s : a.sets) c << " --set " << s;
  c << " --plate-height " << a.plate_height << " --seed " << a.seed << " --snapshot-interval "
    << a.snapshot_interval;
  if (a.checkpoint_interval > 0.0) c << " --checkpoint-interval " << a.checkpoint_interval;
  c << " -o " << a.out;
  return c.str();
}

}  // namespace

void register_pull(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("pull", "Simulated clamp-and-pull bench test of a plant model (paper 2.3)");
  cmd->add_option("plant", args->plant, "Plant model (HDF5, schema 2: `plantdem build`)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--speed", args->speeds, "Pull speed(s), m/s; a comma list runs in parallel on one bed")
      ->default_str("0.3");
  add_clamp_force_option(*cmd, args->clamp);
  cmd->add_option("--set", args->sets,
                  "Model parameter for this pull (repeat): X1..X5 / PAIR.static_friction / soil_soil.restitution=VALUE "
                  "(SI; X5 as the paper prints it; docs/synth-bench.md lists them with their ranges)");
  add_quick_flag(*cmd, args->sim, kQuickHelp);
  cmd->add_option("-o,--output", args->out, "Run folder")->required();
  cmd->add_option("--json", args->json_path, "Write the summary as JSON to this file");
  add_bed_cache_option(*cmd, args->sim, kBedCacheHelp);
  cmd->add_option("--plate-height", args->plate_height, "Plate bottom edge above the soil, m (paper: 0.05)")->default_val(0.05);
  args->gap_option =
      cmd->add_option("--gap", args->gap, "Initial plate clearance to the petiole on each side, m (default 0.005; quick 0.0005)");
  cmd->add_option("--sample-rate", args->sample_rate, "Rows of sensors.csv per second, Hz")->default_val(1000.0);
  cmd->add_option("--snapshot-interval", args->snapshot_interval,
                  "Simulated time between particle snapshots in run.h5 (run.xdmf for ParaView), s; 0: none")
      ->default_val(0.005);
  cmd->add_option("--checkpoint-interval", args->checkpoint_interval,
                  "Simulated time between checkpoints (checkpoint.bin in each run folder), s; 0: none")
      ->default_val(0.0);
  cmd->add_flag("--resume", args->resume,
                "Continue an interrupted run from its checkpoint.bin (same plant, options and -o)");
  // Stops each run right after its first checkpoint at or after this simulated time, as an interrupted
  // run would: used to test --resume.
  cmd->add_option("--interrupt-at", args->interrupt_at, "")->group("");
  add_threads_option(*cmd, args->sim, "Threads in all (0: every core); split among the speeds");
  cmd->add_option("--seed", args->seed, "Seed of the soil bed (radii, lattice jitter)")->default_val(1);
  cmd->add_flag("--no-active-zone", args->no_active_zone,
                "Integrate every soil sphere (the paper's trough lets soil that nothing moving can reach sleep)");
  cmd->add_flag("--subcycle-bonds", args->subcycle_bonds,
                "Step at the soil's step and give the bonded plant substeps (bench/README.md, Levers)");
  cmd->add_flag("--soil-step", args->soil_step,
                "Step at the share of the soil's Rayleigh step, not the plant's smallest sphere's, with bond "
                "substeps (docs/pull.md, Time step)");
  cmd->add_option("--rayleigh-fraction", args->rayleigh_fraction,
                  "The pull's step as a share of the smallest sphere's Rayleigh step, at most 0.2 and within "
                  "the bonds' limit (default: the configuration's, paper 0.046, quick 0.10; the bed settles at "
                  "the configuration's; docs/pull.md, Time step)");
  cmd->add_option("--bonded-contact", args->bonded_contact,
                  "The contact law between bonded particles: parallel (beside the bond, EDEM's rule) or none "
                  "(off until the bond breaks; docs/pull.md)")
      ->check(CLI::IsMember({"parallel", "none"}))
      ->default_val("parallel");
  cmd->add_flag("--no-shared-squeeze", args->no_shared_squeeze,
                "With --clamp-force and several speeds, run each speed's approach and squeeze itself (the same "
                "curves, bit for bit; docs/pull.md)");
  cmd->callback([args]() {
    args->command = command_line(*args);
    run(*args);
  });
}

}  // namespace plantdem::tools
