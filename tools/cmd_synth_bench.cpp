// `plantdem synth-bench --model PLANT.h5 [--quick] --speed 0.1,0.3,0.5 [--effect NAME]...
// [--set NAME=VALUE]... [--clamp-force N] --noise N --offset N --rate HZ --shift S --seed K -o DIR
// [--json F]`: SYNTHETIC bench curves from a truth model, for testing the diagnosis loop on data whose
// hidden effect is known. Not measurements: every file says so in its header (`# synthetic = true`).
//
// Rationale.
// - The truth is a variant (pull/simulate.hpp): the model as given, the effects named by --effect
//   switched on (table defaults unless --set EFFECT.PARAM=VALUE), model parameters changed by
//   --set X3=VALUE or --set soil_soil.static_friction=VALUE (model_params()). It runs through
//   simulate(), so its pulls are cached and reused like every other pull of the loop.
// - Sensor artefacts, as a bench's data acquisition adds them: the file's clock starts `shift` s before
//   the simulated pull (file time = simulated time + shift; the bench idles, all forces 0, before the
//   simulation starts), rows at `rate` Hz from file time 0 by linear interpolation of the simulated
//   samples, then every force sensor (F_L1, F_L2, F_C) reads its value + `offset` + Gaussian noise of sd
//   `noise`. F_L is not written: the reader sums the two load cells (F_L = F_L1 + F_L2, so its offset is
//   2 x offset and its noise sd sqrt(2) x noise). eta is written without noise (derived, not a load cell).
// - The truth may be pulled on another realisation of the soil bed (--bed-seed), as a real bench's trough
//   is never the model's grains, and may carry terms no library effect has (--stick-slip, --rise-force);
//   the zero may drift and carry mains hum (--drift, --hum). The header names all of it.
// - Noise is reproducible on every machine: a splitmix64 stream per file (seed, file index) and
//   Box-Muller, not std::normal_distribution (whose algorithm the standard leaves to the library).
// - Everything is checked before anything runs; files are written atomically, and only once every
//   pull has finished.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "effects/effect_table.hpp"
#include "plantdem/version.hpp"
#include "pull/simulate.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "tools/commands.hpp"
#include "tools/sim_options.hpp"

namespace plantdem::tools {

namespace {

struct Args {
  std::string model, out, json_path, speeds;
  std::vector<std::string> effects, sets;
  SimFlags sim;
  ClampFlags clamp;
  double noise = 0.0, offset = 0.0, rate = 1000.0, shift = 0.0;
  std::uint64_t seed = 1;
  std::uint64_t bed_seed = 0;       ///< truth's bed realisation (0: the model's own)
  double drift = 0.0;               ///< N, each sensor's zero moves linearly by this over the file
  double hum = 0.0, hum_hz = 50.0;  ///< N amplitude and Hz of mains hum on each sensor
  std::vector<double> stick_slip;   ///< {N, Hz}: an oscillation of F_L while the plant is pulled
  double rise_force = 0.0;          ///< N/m: a force growing with plate rise, on F_L
};

/// Nine significant digits: the bench CSV's columns.
std::string g(double v) { return support::format_number("%.9g", v); }

/// The shortest text that reads back as exactly `v` (truth values in the header: exact, and legible).
std::string shortest_exact(double v) {
  char buf[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// splitmix64 (Steele, Lea, Flood 2014): the same stream on every machine.
struct Stream {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in (0, 1): 53 random bits, never 0 (log below).
  double uniform() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  /// Standard normal by Box-Muller (one of the pair used: simpler to reproduce than caching the other).
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

/// Linear interpolation of the simulated samples at simulated time tau; the bench idles (0) before the
/// simulation starts, so the series starts from a zero sample at tau = 0.
struct Channel {
  const std::vector<double>& t;
  std::vector<double> v;
  double at(double tau) const {
    if (tau <= 0.0 || t.empty()) return 0.0;
    if (tau <= t.front()) return v.front() * tau / t.front();
    const auto it = std::upper_bound(t.begin(), t.end(), tau);
    if (it == t.end()) return v.back();
    const std::size_t j = static_cast<std::size_t>(it - t.begin());
    const double w = (tau - t[j - 1]) / (t[j] - t[j - 1]);
    return v[j - 1] + w * (v[j] - v[j - 1]);
  }
};

/// The truth's effects with every parameter (table defaults filled in), for the header and the JSON.
std::vector<pull::EffectSetting> complete(const std::vector<pull::EffectSetting>& list) {
  std::vector<pull::EffectSetting> out = list;
  for (auto& e : out)
    for (const auto& p : effects::find_effect(e.name).params)
      e.params.emplace(std::string(p.name), p.default_value);
  return out;
}

/// Every input but the model checked, and the truth variant: --effect and --set as given.
pull::Variant checked_truth(const Args& a) {
  if (!(a.rate > 0.0) || !std::isfinite(a.rate))
    throw InputError("--rate", "sample rate " + support::format_number("%g", a.rate) + " Hz is not positive",
                     "e.g. --rate 1000");
  if (!(a.noise >= 0.0) || !std::isfinite(a.noise))
    throw InputError("--noise",
                     "noise sd " + support::format_number("%g", a.noise) + " N is negative or not finite",
                     "e.g. --noise 0.5");
  if (!std::isfinite(a.offset)) throw InputError("--offset", "offset is not finite", "e.g. --offset 1.5");
  if (!(a.shift >= 0.0) || !std::isfinite(a.shift))
    throw InputError("--shift",
                     "shift " + support::format_number("%g", a.shift) + " s is negative or not finite",
                     "give how long the bench recorded before the pull started, s (>= 0)");
  if (!std::isfinite(a.drift)) throw InputError("--drift", "drift is not finite", "e.g. --drift 0.5 (N over the file)");
  if (!(a.hum >= 0.0) || !std::isfinite(a.hum))
    throw InputError("--hum", "hum amplitude " + support::format_number("%g", a.hum) + " N is negative or not finite",
                     "e.g. --hum 0.5");
  if (!(a.hum_hz > 0.0) || !std::isfinite(a.hum_hz) || !(a.hum_hz < 0.5 * a.rate))
    throw InputError("--hum-frequency",
                     "hum frequency " + support::format_number("%g", a.hum_hz) + " Hz is not in (0, rate / 2)",
                     "e.g. --hum-frequency 50 (a bench sampled at 1000 Hz resolves up to 500 Hz)");
  if (!a.stick_slip.empty() &&
      (a.stick_slip.size() != 2 || !(a.stick_slip[0] >= 0.0) || !std::isfinite(a.stick_slip[0]) ||
       !(a.stick_slip[1] > 0.0) || !(a.stick_slip[1] < 0.5 * a.rate)))
    throw InputError("--stick-slip", "expects AMPLITUDE_N,FREQUENCY_Hz with amplitude >= 0 and 0 < frequency < rate / 2",
                     "e.g. --stick-slip 3,35");
  if (!std::isfinite(a.rise_force))
    throw InputError("--rise-force", "is not finite", "e.g. --rise-force 200 (N per m of plate rise)");
  if (a.clamp.fixed() && !(a.clamp.force > 0.0))
    throw InputError("--clamp-force", "clamp force must be positive", "paper 3.3: 300");
  pull::Variant truth;
  for (const std::string& name : a.effects) {
    effects::find_effect(name, "--effect");
    for (const auto& e : truth.effects)
      if (e.name == name) throw InputError("--effect", "effect '" + name + "' given twice", "name each effect once");
    truth.effects.push_back({name, {}});
  }
  for (const std::string& s : a.sets) pull::add_assignment(truth, s, "--set");
  truth.bed_seed = a.bed_seed == 1 ? 0 : a.bed_seed;  // 1 is the configuration's own seed
  return truth;
}

/// One truth pull per speed, sampled at 1 kHz (the pull's default) or finer when the bench rate is
/// higher: never upsampled.
std::vector<pull::SimJob> truth_jobs(const Args& a, const pull::Variant& truth,
                                     const std::vector<double>& speeds) {
  std::vector<pull::SimJob> jobs;
  for (double v : speeds) {
    pull::SimJob j;
    j.variant = truth;
    j.spec.speed = v;
    apply_clamp(a.clamp, j.spec);
    j.spec.sample_interval = std::min(0.001, 1.0 / a.rate);
    jobs.push_back(j);
  }
  return jobs;
}

/// The truth as every file's header states it: plant, effects with every parameter, the values of the
/// model parameters, and the sensor artefacts.
std::string truth_header(const Args& a, const std::string& plant_sha, const pull::Variant& truth,
                         const std::vector<pull::EffectSetting>& truth_effects, const Model& truth_plant,
                         const pull::BinConfig& truth_cfg) {
  std::ostringstream th;
  th << "# synthetic = true\n";
  th << "# plant = " << a.model << "\n# plant_sha256 = " << plant_sha << "\n";
  th << "# quick = " << (a.sim.quick ? "true" : "false") << "\n";
  std::string names;
  for (const auto& e : truth_effects) names += (names.empty() ? "" : ",") + e.name;
  th << "# truth_effects = " << (names.empty() ? "none" : names) << "\n";
  for (const auto& e : truth_effects)
    for (const auto& [k, v] : e.params)
      th << "# truth." << e.name << "." << k << " = " << shortest_exact(v) << "\n";
  std::string set_names;
  for (const auto& [k, v] : truth.params) set_names += (set_names.empty() ? "" : ",") + k;
  for (const auto& e : truth.effects)
    for (const auto& [k, v] : e.params) set_names += (set_names.empty() ? "" : ",") + e.name + "." + k;
  th << "# truth_set = " << (set_names.empty() ? "none" : set_names) << "\n";
  for (const pull::ModelParam& p : pull::model_params())
    th << "# truth." << p.name << " = "
       << shortest_exact(pull::model_param_value(truth_plant, truth_cfg, p.name)) << "  (" << p.unit << ")\n";
  th << "# noise_sd_N = " << shortest_exact(a.noise)
     << "  (each of F_L1, F_L2, F_C; F_L = F_L1 + F_L2 has sqrt(2) x)\n";
  th << "# offset_N = " << shortest_exact(a.offset) << "  (each of F_L1, F_L2, F_C; F_L has 2 x)\n";
  th << "# shift_s = " << shortest_exact(a.shift) << "  (file time = simulated time + shift)\n";
  th << "# truth_bed_seed = " << (a.bed_seed == 0 ? std::string("model") : std::to_string(a.bed_seed))
     << "  (the soil bed's realisation: model = the one the model is pulled on)\n";
  if (a.drift != 0.0) th << "# drift_N = " << shortest_exact(a.drift) << "  (each sensor's zero, linearly over the file)\n";
  if (a.hum != 0.0)
    th << "# hum_N = " << shortest_exact(a.hum) << "\n# hum_Hz = " << shortest_exact(a.hum_hz) << "  (each sensor)\n";
  std::string outside;
  if (!a.stick_slip.empty() && a.stick_slip[0] != 0.0) {
    outside += "stick_slip";
    th << "# truth_term.stick_slip_N = " << shortest_exact(a.stick_slip[0])
       << "\n# truth_term.stick_slip_Hz = " << shortest_exact(a.stick_slip[1])
       << "  (F_L, while the plates rise and the plant is not out)\n";
  }
  if (a.rise_force != 0.0) {
    outside += outside.empty() ? "rise_force" : ",rise_force";
    th << "# truth_term.rise_force_N_per_m = " << shortest_exact(a.rise_force) << "  (F_L += this x plate rise)\n";
  }
  th << "# truth_outside_library = " << (outside.empty() ? "none" : outside) << "\n";
  th << "# seed = " << a.seed << "\n";
  th << "# plantdem_version = " << kVersion << "\n";
  return th.str();
}

/// One bench file: the pull `r` (file index `k`) resampled at the bench rate from file time 0, with
/// the offset and the noise of its own stream. `rows` is set to the rows written.
std::string bench_csv(const Args& a, const pull::PullResult& r, std::size_t k, const std::string& header,
                      std::size_t& rows) {
  std::vector<double> t;
  Channel l1{t, {}}, l2{t, {}}, fc{t, {}}, eta{t, {}};
  for (const pull::Sample& s : r.samples) {
    t.push_back(s.t);
    // Terms outside the library, half on each load cell: a stick-slip while the plates rise and the
    // plant is not out, and a force growing with the rise.
    const bool pulling = s.rise > 0.0 && (!r.detached || s.t < r.t_detach);
    double extra = a.rise_force * std::max(s.rise, 0.0);
    if (!a.stick_slip.empty() && pulling) extra += a.stick_slip[0] * std::sin(2.0 * M_PI * a.stick_slip[1] * s.t);
    l1.v.push_back(s.f_l1 + 0.5 * extra);
    l2.v.push_back(s.f_l2 + 0.5 * extra);
    fc.v.push_back(s.f_c);
    eta.v.push_back(s.eta);
  }
  if (t.empty())
    throw StageError("synth-bench", "the pull at " + speed_label(r.spec.speed) + " m/s has no samples");
  Stream rng{a.seed * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull * (k + 1)};
  std::ostringstream o;
  o << "# plantdem synth-bench: SYNTHETIC bench curves from a truth model, not measurements\n";
  o << "# pull_speed_m_s = " << shortest_exact(r.spec.speed) << "\n";
  o << "# clamp_mode = " << pull::clamp_mode_name(r.spec.mode) << "\n";
  if (r.spec.mode == pull::ClampMode::fixed_force)
    o << "# clamp_force_N = " << shortest_exact(r.spec.clamp_force) << "\n";
  o << "# sample_rate_Hz = " << shortest_exact(a.rate) << "\n";
  o << header;
  o << "# truth_detached = " << (r.detached ? "true" : "false") << "\n";
  o << "time_s,F_L1_N,F_L2_N,F_C_N,eta\n";
  const double t_end = t.back() + a.shift;
  rows = 0;
  for (std::size_t i = 0;; ++i) {
    const double ft = static_cast<double>(i) / a.rate;
    if (ft > t_end + 1e-12) break;
    const double tau = ft - a.shift;
    // The zero: offset, drifting linearly over the file, and mains hum (its phase from file time 0).
    const double zero = a.offset + a.drift * (t_end > 0 ? ft / t_end : 0.0) + a.hum * std::sin(2.0 * M_PI * a.hum_hz * ft);
    const double f1 = l1.at(tau) + zero + a.noise * rng.normal();
    const double f2 = l2.at(tau) + zero + a.noise * rng.normal();
    const double c = fc.at(tau) + zero + a.noise * rng.normal();
    o << g(ft) << ',' << g(f1) << ',' << g(f2) << ',' << g(c) << ',' << g(eta.at(tau)) << '\n';
    ++rows;
  }
  return o.str();
}

nlohmann::json truth_json(const Args& a, const std::vector<pull::EffectSetting>& truth_effects,
                          const Model& truth_plant, const pull::BinConfig& truth_cfg,
                          const nlohmann::json& files) {
  nlohmann::json j;
  j["synthetic"] = true;
  j["model"] = a.model;
  j["quick"] = a.sim.quick;
  nlohmann::json je = nlohmann::json::array();
  for (const auto& e : truth_effects) je.push_back({{"name", e.name}, {"params", e.params}});
  j["truth_effects"] = je;
  nlohmann::json jp = nlohmann::json::object();
  for (const pull::ModelParam& p : pull::model_params())
    jp[p.name] = pull::model_param_value(truth_plant, truth_cfg, p.name);
  j["truth_params"] = jp;
  j["noise_N"] = a.noise;
  j["offset_N"] = a.offset;
  j["rate_Hz"] = a.rate;
  j["shift_s"] = a.shift;
  j["seed"] = a.seed;
  j["truth_bed_seed"] = a.bed_seed;
  j["drift_N"] = a.drift;
  j["hum_N"] = a.hum;
  j["hum_Hz"] = a.hum_hz;
  j["truth_terms"] = {{"stick_slip_N", a.stick_slip.empty() ? 0.0 : a.stick_slip[0]},
                      {"stick_slip_Hz", a.stick_slip.empty() ? 0.0 : a.stick_slip[1]},
                      {"rise_force_N_per_m", a.rise_force}};
  j["files"] = files;
  return j;
}

void run(const Args& a) {
  // ---- everything checked before anything runs ----
  const std::vector<double> speeds = parse_speeds(a.speeds);
  const pull::Variant truth = checked_truth(a);
  // The model is neither the JSON nor a bench file, and both can be written, before any pull runs.
  const std::vector<NamedPath> inputs = {{"--model", a.model}};
  check_outputs(inputs, {{"--json", a.json_path}}, {{"-o", a.out}});
  std::vector<std::string> names;
  for (double v : speeds) names.push_back("bench_" + speed_label(v) + "_m_s.csv");
  check_not_inputs(inputs, files_in({"-o", a.out}, names));
  const Model plant = io::read_model(a.model);
  const std::string plant_sha = io::sha256_file(a.model);
  // Validates the variant and every spec (InputError) before any pull runs.
  const std::vector<pull::PullResult> results =
      pull::simulate(plant, a.model, truth_jobs(a, truth, speeds), sim_options(a.sim));

  // ---- the truth, once, for every header ----
  Model truth_plant = plant;
  pull::BinConfig truth_cfg = bin_config(a.sim.quick);
  pull::apply_variant(truth, truth_plant, truth_cfg, "--set");
  const auto truth_effects = complete(pull::merged_effects(plant, truth));
  const std::string header = truth_header(a, plant_sha, truth, truth_effects, truth_plant, truth_cfg);

  // ---- one file per speed, all composed before any is written ----
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  nlohmann::json jfiles = nlohmann::json::array();
  for (std::size_t k = 0; k < results.size(); ++k) {
    const pull::PullResult& r = results[k];
    std::size_t rows = 0;
    std::string text = bench_csv(a, r, k, header, rows);
    const std::filesystem::path f =
        std::filesystem::path(a.out) / ("bench_" + speed_label(r.spec.speed) + "_m_s.csv");
    files.emplace_back(f, std::move(text));
    jfiles.push_back({{"pull_speed_m_s", r.spec.speed},
                      {"file", f.string()},
                      {"rows", rows},
                      {"truth_F_L_peak_N", r.f_l_peak},
                      {"truth_detached", r.detached}});
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw InputError(a.out, "cannot create the output folder: " + ec.message(), "give a writable folder");
  for (const auto& [f, text] : files) {
    write_text_atomically(f, text);
    std::cout << "synth-bench: " << f.string() << "\n";
  }
  if (!a.json_path.empty())
    write_text_atomically(a.json_path,
                          truth_json(a, truth_effects, truth_plant, truth_cfg, jfiles).dump(2) + "\n");
}

}  // namespace

void register_synth_bench(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "synth-bench", "SYNTHETIC bench curves from a truth model with hidden effects, noise, offset and time shift");
  cmd->add_option("--model", args->model, "Plant model (HDF5, `plantdem build`)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--speed", args->speeds, "Pull speed(s), m/s, comma list: one bench CSV each")->required();
  cmd->add_option("--effect", args->effects, "Effect switched on in the truth (repeat; `plantdem effects` lists them)");
  cmd->add_option("--set", args->sets,
                  "Truth value (repeat): EFFECT.PARAM=VALUE for an effect given by --effect, or a model parameter "
                  "X1..X5 / PAIR.static_friction / soil_soil.restitution=VALUE (SI; X5 as the paper prints it)");
  add_clamp_force_option(*cmd, args->clamp);
  add_quick_flag(*cmd, args->sim, kQuickHelp);
  cmd->add_option("--noise", args->noise, "Gaussian noise sd on each force sensor, N")->default_val(0.0);
  cmd->add_option("--offset", args->offset, "Zero offset of each force sensor, N")->default_val(0.0);
  cmd->add_option("--rate", args->rate, "Bench sample rate, Hz")->default_val(1000.0);
  cmd->add_option("--shift", args->shift, "Bench recording starts this long before the pull, s (>= 0)")->default_val(0.0);
  cmd->add_option("--seed", args->seed, "Seed of the noise")->default_val(1);
  cmd->add_option("--bed-seed", args->bed_seed,
                  "Pull the truth on another realisation of the soil bed (seed K >= 2; 0 or 1: the model's own)")
      ->default_val(0);
  cmd->add_option("--drift", args->drift, "Each sensor's zero drifts linearly by this over the file, N")->default_val(0.0);
  cmd->add_option("--hum", args->hum, "Mains hum amplitude on each sensor, N")->default_val(0.0);
  cmd->add_option("--hum-frequency", args->hum_hz, "Mains hum frequency, Hz")->default_val(50.0);
  cmd->add_option("--stick-slip", args->stick_slip,
                  "A term outside the effects library: AMPLITUDE_N,FREQUENCY_Hz of an F_L oscillation while pulling")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--rise-force", args->rise_force,
                  "A term outside the effects library: F_L grows by this per m of plate rise, N/m")
      ->default_val(0.0);
  cmd->add_option("-o,--output", args->out, "Folder of the bench CSVs (bench_<speed>_m_s.csv)")->required();
  cmd->add_option("--json", args->json_path, "Write the truth and the files as JSON to this file");
  add_cache_option(*cmd, args->sim, "Folder of finished pulls (default: pulls/ in the bed cache)");
  add_bed_cache_option(*cmd, args->sim, kBedCacheHelp);
  add_threads_option(*cmd, args->sim, "Threads in all (0: every core); one pull per thread");
  cmd->callback([args]() { run(*args); });
}

}  // namespace plantdem::tools
