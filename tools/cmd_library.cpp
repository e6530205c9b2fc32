// `plantdem library LIBRARY.toml -o DIR`: every combination of scans and recipe variations as one plant
// model each, in parallel, with a catalog (CSV and JSON) a user can filter.
//
// Rationale.
// - The whole plan (every recipe of every combination) is parsed and validated before any work: a bad
//   value stops the command with its line before a single model is built.
// - Each model has an input hash (plantdem version, the recipe's canonical text, the checksums of the
//   scans or models it reads, the export switch). A model whose report exists with the same hash is up to
//   date and skipped. Model files are written atomically and the report last, so an interrupted run
//   leaves only complete models behind and the next run resumes where it stopped.
// - Parallel over models: threads on one machine; under `mpirun -np N` (detected from Open MPI's
//   OMPI_COMM_WORLD_SIZE or PMI_SIZE) rank r takes models r, r + N, ... (a static task farm: the same
//   model always lands on the same rank) and runs them on its threads; after a barrier, rank 0 writes
//   the catalog. Seeds come from the plan, never from the rank or the thread, and the catalog is
//   assembled from the reports in model order with no timing, so it is byte-identical to a serial run.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "builder/recipe.hpp"
#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/sha256.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "support/job_pool.hpp"
#include "support/task_farm.hpp"
#include "tools/commands.hpp"
#include "tools/plant_job.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct LibraryArgs {
  std::string library, output;
  int threads = -1;
  bool force = false, no_exports = false, quiet = false;
};

/// Nine significant digits: the catalog's numbers and the progress lines.
std::string num(double v) { return support::format_number("%.9g", v); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::optional<json> read_report(const fs::path& f) {
  std::ifstream in(f);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

/// Input hash of each model: everything its files depend on.
std::vector<std::string> input_hashes(const builder::LibraryPlan& plan, const LibraryArgs& a) {
  const std::size_t n = plan.entries.size();
  std::vector<std::string> hashes(n);
  std::map<std::string, std::string> file_sha;
  auto sha = [&](const fs::path& p) -> std::string {
    if (p.empty()) return "";
    auto it = file_sha.find(p.string());
    if (it == file_sha.end()) it = file_sha.emplace(p.string(), io::sha256_file(p)).first;
    return it->second;
  };
  for (std::size_t k = 0; k < n; ++k) {
    const auto& r = plan.entries[k].recipe;
    std::string text = std::string(kVersion) + "\n" + builder::canonical_text(r) + "exports=" + (a.no_exports ? "0" : "1") + "\n";
    text += "mother " + sha(r.mother.scan) + sha(r.mother.model) + "\n";
    for (const auto& s : r.sisters) text += s.name + " " + sha(s.source.scan) + sha(s.source.model) + "\n";
    hashes[k] = text_hash(text);
  }
  return hashes;
}

/// What one rank's share of the models came to.
struct ShareResult {
  int built = 0, skipped = 0;
  std::vector<std::string> failures;  ///< "id: message"
};

/// Builds the models `mine` (indices into the plan) on `nthreads` threads, skipping those whose report
/// holds the same input hash (unless --force).
ShareResult build_share(const builder::LibraryPlan& plan, const LibraryArgs& a, const fs::path& dir,
                        const std::vector<std::string>& hashes, const std::vector<std::size_t>& mine,
                        int nthreads, int rank) {
  const std::size_t n = plan.entries.size();
  std::atomic<int> built{0}, skipped{0};
  std::mutex io_mutex;
  std::vector<std::string> failures;
  support::run_jobs(mine.size(), nthreads, [&](std::size_t slot) {
    const std::size_t k = mine[slot];
    const auto& e = plan.entries[k];
    const fs::path model = dir / (e.id + ".h5"), report = dir / (e.id + ".json");
    if (!a.force && fs::exists(model)) {
      const auto old = read_report(report);
      if (old && old->value("input_hash", "") == hashes[k]) {
        ++skipped;
        if (!a.quiet) {
          std::lock_guard<std::mutex> lock(io_mutex);
          std::cerr << "library: [" << k + 1 << "/" << n << "] " << e.id << " up to date\n";
        }
        return;
      }
    }
    PlantJob job;
    job.recipe = e.recipe;
    job.output = model;
    job.json = report;
    job.source_file = plan.file.string();
    job.extra_parameters = e.parameters;
    job.exports = !a.no_exports;
    job.input_hash = hashes[k];
    try {
      const json rep = run_plant_job(job, {});
      ++built;
      if (!a.quiet) {
        std::lock_guard<std::mutex> lock(io_mutex);
        std::cerr << "library: [" << k + 1 << "/" << n << "] " << e.id << " " << rep["particles"]["count"]
                  << " particles, " << rep["bonds"]["count"] << " bonds, "
                  << num(rep["seconds"].get<double>()) << " s (rank " << rank << ")\n";
      }
    } catch (const std::exception& ex) {
      std::lock_guard<std::mutex> lock(io_mutex);
      failures.push_back(e.id + ": " + ex.what());
      std::cerr << "library: [" << k + 1 << "/" << n << "] " << e.id << " FAILED: " << ex.what() << "\n";
    }
  });
  return {built.load(), skipped.load(), std::move(failures)};
}

/// The masses of a model's corms, of its petioles and pseudostems, and of its leaves, kg, summed in
/// organ order; `organs` gets each organ's row.
std::array<double, 3> organ_masses(const json& r, json& organs) {
  double corm_mass = 0.0, petiole_mass = 0.0, leaf_mass = 0.0;
  for (const auto& o : r["organs"]) {
    organs.push_back({{"name", o["name"]},
                      {"mass_kg", o["mass_kg"]},
                      {"particle_mass_kg", o["particle_mass_kg"]},
                      {"particles", o["particles"]}});
    const std::string kind = o["kind"];
    const double mass = o["mass_kg"];
    if (kind == "mother_corm" || kind == "sister_corm")
      corm_mass += mass;
    else if (kind == "leaf")
      leaf_mass += mass;
    else
      petiole_mass += mass;
  }
  return {corm_mass, petiole_mass, leaf_mass};
}

/// The catalog: one JSON object and one CSV row per model with an up-to-date report, in model order.
struct Catalog {
  json models = json::array();
  std::ostringstream csv;
  std::vector<std::string> missing;  ///< ids without an up-to-date report
  std::vector<std::string> keys;     ///< the plan's parameter names, in first-use order
  std::vector<std::string> kinds;    ///< bond kinds, from the first report
};

void csv_header(Catalog& c) {
  c.csv << "id,file";
  for (const auto& key : c.keys) c.csv << ',' << csv_field(key);
  c.csv << ",seed,particles,bonds";
  for (const auto& kk : c.kinds) c.csv << ",bonds_" << kk;
  c.csv
      << ",total_mass_kg,corm_mass_kg,petiole_and_pseudostem_mass_kg,leaf_mass_kg,length_m,width_m,height_m,"
         "model_fingerprint,input_hash\n";
}

void add_to_catalog(Catalog& c, const builder::LibraryEntry& e, const json& r, const std::string& hash) {
  if (c.kinds.empty())
    for (const auto& [kk, vv] : r["bonds"]["by_kind"].items()) c.kinds.push_back(kk);
  json organs = json::array();
  const auto [corm_mass, petiole_mass, leaf_mass] = organ_masses(r, organs);
  c.models.push_back({{"id", e.id},
                      {"file", e.id + ".h5"},
                      {"parameters", e.parameters},
                      {"seed", r["seed"]},
                      {"particles", r["particles"]["count"]},
                      {"bonds", r["bonds"]["count"]},
                      {"bonds_by_kind", r["bonds"]["by_kind"]},
                      {"total_mass_kg", r["total_mass_kg"]},
                      {"corm_mass_kg", corm_mass},
                      {"petiole_and_pseudostem_mass_kg", petiole_mass},
                      {"leaf_mass_kg", leaf_mass},
                      {"dims_m", r["dims_m"]},
                      {"organs", organs},
                      {"model_fingerprint", r["model_fingerprint"]},
                      {"input_hash", hash}});
  if (c.csv.tellp() == 0) csv_header(c);
  auto& csv = c.csv;
  csv << e.id << ',' << e.id << ".h5";
  for (const auto& key : c.keys) {
    auto it = e.parameters.find(key);
    csv << ',' << csv_field(it == e.parameters.end() ? "" : it->second);
  }
  csv << ',' << r["seed"].get<std::uint64_t>() << ',' << r["particles"]["count"].get<int>() << ','
      << r["bonds"]["count"].get<int>();
  for (const auto& kk : c.kinds) csv << ',' << r["bonds"]["by_kind"].value(kk, 0);
  csv << ',' << num(r["total_mass_kg"]) << ',' << num(corm_mass) << ',' << num(petiole_mass) << ','
      << num(leaf_mass);
  for (int d = 0; d < 3; ++d) csv << ',' << num(r["dims_m"][static_cast<std::size_t>(d)]);
  csv << ',' << r["model_fingerprint"].get<std::string>() << ',' << hash << '\n';
}

/// The catalog, from the reports in model order: identical however the models were distributed.
void build_catalog(Catalog& c, const builder::LibraryPlan& plan, const fs::path& dir,
                   const std::vector<std::string>& hashes) {
  for (const auto& e : plan.entries)
    for (const auto& [k, v] : e.parameters)
      if (std::find(c.keys.begin(), c.keys.end(), k) == c.keys.end()) c.keys.push_back(k);
  for (std::size_t k = 0; k < plan.entries.size(); ++k) {
    const auto& e = plan.entries[k];
    const auto rep = read_report(dir / (e.id + ".json"));
    if (!rep || rep->value("input_hash", "") != hashes[k]) {
      c.missing.push_back(e.id);
      continue;
    }
    add_to_catalog(c, e, *rep, hashes[k]);
  }
}

/// No file the library writes (models, their exports and reports, the catalog) may be the library file
/// or a scan or model a recipe reads, and the folder must be writable: before any model is built.
void check_library_outputs(const builder::LibraryPlan& plan, const LibraryArgs& a) {
  std::vector<NamedPath> inputs = {{"LIBRARY", a.library}};
  for (const auto& e : plan.entries)
    for (auto& in : recipe_inputs(e.recipe)) {
      bool seen = false;
      for (const auto& have : inputs) seen = seen || have.path == in.path;
      if (!seen) inputs.push_back(std::move(in));
    }
  const NamedPath folder{"-o", a.output};
  check_outputs(inputs, {}, {folder});
  check_not_inputs(inputs, files_in(folder, {"catalog.json", "catalog.csv"}));
  for (const auto& e : plan.entries) {
    PlantJob job;
    job.output = folder.path / (e.id + ".h5");
    job.json = folder.path / (e.id + ".json");
    job.exports = !a.no_exports;
    check_not_inputs(inputs, job_outputs(job, "-o (model " + e.id + ")", "-o (report " + e.id + ")"));
  }
}

void run_library(const LibraryArgs& a) {
  support::TaskFarm world(true, "builds the whole library");
  const builder::LibraryPlan plan = builder::parse_library(a.library);
  const fs::path dir(a.output);
  check_library_outputs(plan, a);
  if (world.rank() == 0) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
      throw InputError("-o", "cannot create folder '" + dir.string() + "'", "check the path and permissions");
  }
  world.barrier();

  const std::size_t n = plan.entries.size();
  const std::vector<std::string> hashes = input_hashes(plan, a);
  const int threads = a.threads >= 0 ? a.threads : plan.threads;
  const int nthreads = support::resolve_threads(threads);

  const std::vector<std::size_t> mine = world.mine(n);
  if (!a.quiet)
    std::cerr << "library: " << n << " models in " << dir.string() << "; rank " << world.rank() << "/"
              << world.size() << " takes " << mine.size() << " on " << nthreads << " threads\n";
  const ShareResult share = build_share(plan, a, dir, hashes, mine, nthreads, world.rank());

  const int total_failed = world.sum(static_cast<int>(share.failures.size()));
  const int total_built = world.sum(share.built), total_skipped = world.sum(share.skipped);
  world.barrier();
  if (world.rank() != 0) {
    if (total_failed > 0)
      throw StageError("library", std::to_string(share.failures.size()) + " models failed on rank " +
                                      std::to_string(world.rank()));
    return;
  }

  Catalog catalog;
  build_catalog(catalog, plan, dir, hashes);
  const json doc = {{"library", plan.name}, {"plantdem_version", kVersion}, {"models", catalog.models}};
  write_text_atomically(dir / "catalog.json", doc.dump(2) + "\n");
  write_text_atomically(dir / "catalog.csv", catalog.csv.str());
  if (!a.quiet)
    std::cerr << "library: " << total_built << " built, " << total_skipped << " up to date, " << total_failed
              << " failed; catalog of " << catalog.models.size() << " models -> "
              << (dir / "catalog.csv").string() << "\n";
  if (total_failed > 0 || !catalog.missing.empty()) {
    std::string ids;
    for (const auto& m : catalog.missing) ids += (ids.empty() ? "" : ", ") + m;
    throw StageError("library", std::to_string(catalog.missing.size()) +
                                    " models have no up-to-date report (" + ids +
                                    "); see the FAILED lines above, fix the library and run again to resume");
  }
}

}  // namespace

void register_library(CLI::App& app) {
  auto args = std::make_shared<LibraryArgs>();
  CLI::App* c = app.add_subcommand("library", "Build every combination of scans and recipe variations, with a catalog");
  c->add_option("library", args->library, "Library file (TOML, docs/recipe-format.md)")->required();
  c->add_option("-o,--output", args->output, "Folder for the models and catalog.csv / catalog.json")->required();
  c->add_option("--threads", args->threads, "Threads per process (default: the library's `threads`, 0 = all cores)");
  c->add_flag("--force", args->force, "Rebuild models that are up to date");
  c->add_flag("--no-exports", args->no_exports, "Models only (no XDMF, CSV, LIGGGHTS files)");
  c->add_flag("-q,--quiet", args->quiet, "No progress lines");
  c->callback([args] { run_library(*args); });
}

}  // namespace plantdem::tools
