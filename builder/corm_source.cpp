// Loading the corms a recipe names: mesh-to-model for a scan, the first template of a model file, or an
// analytic ellipsoid of measured dimensions. Kept apart from the assembly (plant.cpp) so that the
// assembly needs no scan, and tests can hand it analytic templates.
//
// A library builds many plants from the same few scans: the cleaned and filled template of a scan is
// kept for the life of the process, keyed by the scan's path and checksum and every option that
// changes it, so each scan goes through mesh-to-model once per distinct option set. One mutex per key
// lets other threads wait for a scan being filled instead of filling it again.
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <tuple>

#include "builder/corm_template.hpp"
#include "builder/mesh_to_model.hpp"
#include "builder/plant.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"

namespace plantdem::builder {

namespace {

struct CachedScan {
  std::mutex busy;
  bool ready = false;
  ClumpTemplate tmpl;
  std::vector<std::string> warnings;
};

std::shared_ptr<CachedScan> cache_slot(const std::string& key) {
  static std::mutex m;
  static std::map<std::string, std::shared_ptr<CachedScan>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& slot = cache[key];
  if (!slot) slot = std::make_shared<CachedScan>();
  return slot;
}

}  // namespace

CormTemplates load_corms(const PlantRecipe& recipe, const std::function<void(const std::string&)>& progress) {
  CormTemplates out;
  const Material& corm = recipe.material("corm");
  auto load = [&](const CormSource& src, const std::string& name) -> ClumpTemplate {
    if (!src.scan.empty()) {
      MeshToModelOptions opt;
      opt.unit = parse_length_unit(src.units, src.where);
      opt.unit_given = true;
      opt.density = corm.density;
      opt.youngs_modulus = corm.youngs_modulus;
      opt.poisson_ratio = corm.poisson_ratio;
      opt.template_name = name;
      opt.material_name = "corm";
      opt.fill.max_spheres = src.spheres;
      opt.fill.min_radius = src.min_radius;
      validate(opt);
      const std::string sha = io::sha256_file(src.scan);
      out.source_sha256[src.scan.string()] = sha;
      std::ostringstream key;
      key.precision(17);
      key << src.scan.string() << '|' << sha << '|' << src.units << '|' << src.spheres << '|' << src.min_radius << '|'
          << corm.density << '|' << corm.youngs_modulus << '|' << corm.poisson_ratio;
      const auto slot = cache_slot(key.str());
      std::lock_guard<std::mutex> lock(slot->busy);
      if (!slot->ready) {
        if (progress) progress(name + ": mesh-to-model " + src.scan.string());
        auto res = mesh_to_model(src.scan, opt, [&](const std::string& stage) {
          if (progress) progress(name + ":   " + stage);
        });
        slot->tmpl = res.model.templates.front();
        slot->warnings = res.report.warnings;
        slot->ready = true;
      }
      for (const auto& w : slot->warnings) out.warnings.push_back(name + ": " + w);
      ClumpTemplate t = slot->tmpl;
      t.name = name;
      return t;
    }
    if (!src.model.empty()) {
      if (progress) progress(name + ": reading " + src.model.string());
      const Model m = io::read_model(src.model);
      if (m.templates.empty())
        throw InputError(src.where, "model '" + src.model.string() + "' holds no corm template",
                         "give a model written by plantdem mesh-to-model");
      out.source_sha256[src.model.string()] = io::sha256_file(src.model);
      ClumpTemplate t = m.templates.front();
      t.name = name;
      t.material = "corm";
      return t;
    }
    if (progress) {
      std::ostringstream o;
      o << name << ": analytic ellipsoid " << src.dims.x() * 1e3 << " x " << src.dims.y() * 1e3 << " x "
        << src.dims.z() * 1e3 << " mm, " << src.spheres << " spheres";
      progress(o.str());
    }
    return ellipsoid_corm(name, "corm", src.dims, corm.density, src.spheres);
  };
  out.mother = load(recipe.mother, "mother_corm");
  for (const auto& s : recipe.sisters) out.sisters.push_back(load(s.source, s.name));
  return out;
}

}  // namespace plantdem::builder
