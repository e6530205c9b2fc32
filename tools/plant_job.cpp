// Recipe -> model files (see plant_job.hpp).
#include "tools/plant_job.hpp"

#include <chrono>
#include <ctime>

#include "builder/plant.hpp"
#include "builder/plant_export.hpp"
#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/io/sphere_export.hpp"
#include "support/format.hpp"

namespace plantdem::tools {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The model's provenance: its recipe (canonical text), source file and the checksums of its scans.
void set_provenance(Provenance& p, const PlantJob& job, const builder::CormTemplates& corms,
                    const std::string& fingerprint) {
  p.source_file = job.source_file;
  p.source_sha256 = fs::exists(job.source_file) ? io::sha256_file(job.source_file) : "";
  p.plantdem_version = kVersion;
  p.command = "build";
  p.created_utc = utc_now();
  p.parameters = job.extra_parameters;
  p.parameters["recipe"] = builder::canonical_text(job.recipe);
  p.parameters["model_fingerprint"] = fingerprint;
  for (const auto& [file, sha] : corms.source_sha256) p.parameters["sha256:" + file] = sha;
}

/// An export beside the model: MODEL + suffix without the .h5.
fs::path beside(const fs::path& out, const std::string& suffix) {
  const fs::path stem = out.parent_path() / out.stem();
  return fs::path(stem.string() + suffix);
}

/// The build report (without its timing): counts, masses, dimensions, warnings and the files written.
json build_report(const PlantJob& job, const builder::PlantBuild& b, const builder::CormTemplates& corms,
                  const std::string& fingerprint) {
  const fs::path& out = job.output;
  const auto& r = b.report;
  json organs = json::array();
  for (const auto& o : r.organs)
    organs.push_back({{"name", o.name},
                      {"kind", o.kind},
                      {"particles", o.particles},
                      {"volume_m3", o.volume},
                      {"mass_kg", o.mass},
                      {"particle_mass_kg", o.particle_mass},
                      {"particle_density_kg_m3", o.particle_density},
                      {"min_radius_m", o.min_radius},
                      {"max_radius_m", o.max_radius}});
  std::vector<std::string> warnings = corms.warnings;
  warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
  json outputs = {{"model", out.string()}};
  if (job.exports) {
    outputs["xdmf"] = beside(out, ".xdmf").string();
    outputs["particles_csv"] = beside(out, ".particles.csv").string();
    outputs["bonds_csv"] = beside(out, ".bonds.csv").string();
    outputs["corm_multisphere"] = beside(out, ".corm.multisphere.txt").string();
    outputs["liggghts_data"] = beside(out, ".liggghts.data").string();
  }
  json report = {
      {"plantdem_version", kVersion},
      {"recipe", job.source_file},
      {"name", job.recipe.name},
      {"seed", job.recipe.seed},
      {"scale", job.recipe.scale},
      {"model_fingerprint", fingerprint},
      {"particles", {{"count", r.particles}}},
      {"bonds", {{"count", r.bonds}, {"by_kind", r.bonds_by_kind}, {"paper_count", 5876}}},
      {"organs", organs},
      {"total_mass_kg", r.total_mass},
      {"dims_m", vec(r.hi - r.lo)},
      {"bbox_lo_m", vec(r.lo)},
      {"bbox_hi_m", vec(r.hi)},
      {"unbonded_overlaps", r.unbonded_overlaps},
      {"warnings", warnings},
      {"outputs", outputs},
  };
  if (!job.input_hash.empty()) report["input_hash"] = job.input_hash;
  for (const auto& [k, v] : job.extra_parameters) report["parameters"][k] = v;
  for (const auto& [k, v] : job.report_extra.items()) report[k] = v;
  return report;
}

/// The model file and, when asked, its exports (XDMF, particle and bond CSVs, LIGGGHTS files).
void write_model_files(const PlantJob& job, const Model& model) {
  const fs::path& out = job.output;
  io::write_model(out, model);
  if (!job.exports) return;
  io::write_model_xdmf(beside(out, ".xdmf"), out, model);
  builder::write_particles_csv(beside(out, ".particles.csv"), model);
  builder::write_bonds_csv(beside(out, ".bonds.csv"), model);
  io::write_liggghts_multisphere(beside(out, ".corm.multisphere.txt"), model.templates.front());
  builder::write_liggghts_data(beside(out, ".liggghts.data"), model);
}

}  // namespace

std::vector<NamedPath> recipe_inputs(const builder::PlantRecipe& recipe) {
  std::vector<NamedPath> in;
  auto add = [&](const std::string& organ, const builder::CormSource& c) {
    const std::string place = c.where.empty() ? organ : organ + " (" + c.where + ")";
    if (!c.scan.empty()) in.push_back({place, c.scan});
    if (!c.model.empty()) in.push_back({place, c.model});
  };
  add("the mother corm", recipe.mother);
  for (const auto& s : recipe.sisters) add(s.name, s.source);
  return in;
}

std::vector<NamedPath> job_outputs(const PlantJob& job, const std::string& model_option,
                                   const std::string& json_option) {
  std::vector<NamedPath> out = {{model_option, job.output}};
  if (job.exports) {
    const std::string beside_option = model_option + " (export beside it)";
    for (const char* suffix : {".xdmf", ".particles.csv", ".bonds.csv", ".corm.multisphere.txt", ".liggghts.data"})
      out.push_back({beside_option, beside(job.output, suffix)});
  }
  out.push_back({json_option, job.json});
  return out;
}

std::string text_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  return support::hex64(h);
}

json run_plant_job(const PlantJob& job, const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path& out = job.output;
  if (out.extension() != ".h5")
    throw InputError("-o", "model file '" + out.string() + "' must end in .h5", "e.g. -o plant.h5");
  const builder::CormTemplates corms = builder::load_corms(job.recipe, progress);
  if (progress)
    progress("assembling pseudostem, " + std::to_string(job.recipe.petioles.size()) + " petioles and leaves");
  builder::PlantBuild b = builder::assemble_plant(job.recipe, corms);
  const std::string fingerprint = builder::model_fingerprint(b.model);
  set_provenance(b.model.provenance, job, corms, fingerprint);
  json report = build_report(job, b, corms, fingerprint);

  if (progress) progress("writing " + out.string());
  write_model_files(job, b.model);
  report["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The report goes last: in a library, its presence with the right input hash marks the model done.
  if (!job.json.empty()) {
    json stored = report;
    stored.erase("seconds");  // timing is not an input or a result: keep the file reproducible
    write_text_atomically(job.json, stored.dump(2) + "\n");
  }
  return report;
}

}  // namespace plantdem::tools
