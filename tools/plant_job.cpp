// Recipe -> model files (see plant_job.hpp).
#include "tools/plant_job.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "builder/plant.hpp"
#include "builder/plant_export.hpp"
#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/io/sphere_export.hpp"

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

}  // namespace

std::string text_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

json run_plant_job(const PlantJob& job, const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path& out = job.output;
  if (out.extension() != ".h5")
    throw InputError("-o", "model file '" + out.string() + "' must end in .h5", "e.g. -o plant.h5");
  const builder::CormTemplates corms = builder::load_corms(job.recipe, progress);
  if (progress) progress("assembling pseudostem, " + std::to_string(job.recipe.petioles.size()) + " petioles and leaves");
  builder::PlantBuild b = builder::assemble_plant(job.recipe, corms);
  const std::string fingerprint = builder::model_fingerprint(b.model);

  Provenance& p = b.model.provenance;
  p.source_file = job.source_file;
  p.source_sha256 = fs::exists(job.source_file) ? io::sha256_file(job.source_file) : "";
  p.plantdem_version = kVersion;
  p.command = "build";
  p.created_utc = utc_now();
  p.parameters = job.extra_parameters;
  p.parameters["recipe"] = builder::canonical_text(job.recipe);
  p.parameters["model_fingerprint"] = fingerprint;
  for (const auto& [file, sha] : corms.source_sha256) p.parameters["sha256:" + file] = sha;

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
  const fs::path stem = out.parent_path() / out.stem();
  auto beside = [&](const std::string& suffix) { return fs::path(stem.string() + suffix); };
  json outputs = {{"model", out.string()}};
  if (job.exports) {
    outputs["xdmf"] = beside(".xdmf").string();
    outputs["particles_csv"] = beside(".particles.csv").string();
    outputs["bonds_csv"] = beside(".bonds.csv").string();
    outputs["corm_multisphere"] = beside(".corm.multisphere.txt").string();
    outputs["liggghts_data"] = beside(".liggghts.data").string();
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

  if (progress) progress("writing " + out.string());
  io::write_model(out, b.model);
  if (job.exports) {
    io::write_model_xdmf(beside(".xdmf"), out, b.model);
    builder::write_particles_csv(beside(".particles.csv"), b.model);
    builder::write_bonds_csv(beside(".bonds.csv"), b.model);
    io::write_liggghts_multisphere(beside(".corm.multisphere.txt"), b.model.templates.front());
    builder::write_liggghts_data(beside(".liggghts.data"), b.model);
  }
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
