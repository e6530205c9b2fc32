// HDF5 adapter for the model file (docs/model-format.md). Groups are created with link creation order
// tracked so materials and templates come back in the order they were written.
//
// Schema 2 adds the plant (organs, particles, clumps, bond kinds, bonds, interactions). Per-particle
// and per-bond quantities are stored as one dataset per field (structure of arrays) rather than a
// compound type: each array is directly usable by ParaView through the XDMF sidecar and by h5py, and a
// later field is one more dataset that an older reader simply ignores.
//
// Schema 3 adds /effects: the candidate effects the model carries, one group per effect with one double
// attribute per parameter (names are checked against the effects table where they are applied).
#include "solver/io/model_file.hpp"

#include <H5Cpp.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/io/h5_attributes.hpp"
#include "solver/error.hpp"
#include "solver/model_check.hpp"

namespace plantdem::io {

namespace {

using h5::make_group;
using h5::put;

void put_matrix(H5::Group& g, const std::string& name, const std::vector<double>& rowmajor, hsize_t rows,
                hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
  if (rows * cols > 0) d.write(rowmajor.data(), H5::PredType::NATIVE_DOUBLE);
}

void put(H5::H5Object& obj, const std::string& key, const std::vector<double>& value) {
  const hsize_t n = value.size();
  H5::Attribute a = obj.createAttribute(key, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  a.write(H5::PredType::NATIVE_DOUBLE, value.data());
}

void put_column(H5::Group& g, const std::string& name, const std::vector<double>& v) {
  const hsize_t n = v.size();
  H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  if (n > 0) d.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}
void put_column(H5::Group& g, const std::string& name, const std::vector<int>& v, hsize_t cols = 1) {
  hsize_t dims[2] = {cols > 1 ? v.size() / cols : v.size(), cols};
  H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_INT, H5::DataSpace(cols > 1 ? 2 : 1, dims));
  if (!v.empty()) d.write(v.data(), H5::PredType::NATIVE_INT);
}

struct Reader {
  std::string file;

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw InputError(file, "field '" + field + "': " + problem,
                     "rebuild the model with this plantdem (" + std::string(kVersion) + ")");
  }
  std::string str(const H5::H5Object& obj, const std::string& key, const std::string& path) const {
    if (!obj.attrExists(key)) fail(path + "/" + key, "missing");
    H5::Attribute a = obj.openAttribute(key);
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  }
  double num(const H5::H5Object& obj, const std::string& key, const std::string& path) const {
    if (!obj.attrExists(key)) fail(path + "/" + key, "missing");
    double v = 0;
    obj.openAttribute(key).read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  }
  int integer(const H5::H5Object& obj, const std::string& key, const std::string& path) const {
    if (!obj.attrExists(key)) fail(path + "/" + key, "missing");
    int v = 0;
    obj.openAttribute(key).read(H5::PredType::NATIVE_INT, &v);
    return v;
  }
  std::vector<double> matrix(const H5::Group& g, const std::string& name, hsize_t cols, hsize_t& rows,
                             const std::string& path) const {
    if (!g.nameExists(name)) fail(path + "/" + name, "missing");
    H5::DataSet d = g.openDataSet(name);
    H5::DataSpace s = d.getSpace();
    hsize_t dims[2] = {0, 0};
    if (s.getSimpleExtentNdims() != 2) fail(path + "/" + name, "expected a 2-D dataset");
    s.getSimpleExtentDims(dims);
    if (dims[1] != cols) fail(path + "/" + name, "expected " + std::to_string(cols) + " columns");
    rows = dims[0];
    std::vector<double> v(dims[0] * dims[1]);
    if (!v.empty()) d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    return v;
  }
  std::vector<double> vec(const H5::H5Object& obj, const std::string& key, hsize_t n, const std::string& path) const {
    if (!obj.attrExists(key)) fail(path + "/" + key, "missing");
    H5::Attribute a = obj.openAttribute(key);
    if (a.getSpace().getSimpleExtentNpoints() != static_cast<hssize_t>(n))
      fail(path + "/" + key, "expected " + std::to_string(n) + " values");
    std::vector<double> v(n);
    a.read(H5::PredType::NATIVE_DOUBLE, v.data());
    return v;
  }
  /// A dataset of `rows` x `cols` values (1-D when cols == 1) of the given native type.
  template <typename T>
  std::vector<T> column(const H5::Group& g, const std::string& name, hsize_t rows, hsize_t cols,
                        const H5::PredType& type, const std::string& path) const {
    if (!g.nameExists(name)) fail(path + "/" + name, "missing");
    H5::DataSet d = g.openDataSet(name);
    if (d.getSpace().getSimpleExtentNpoints() != static_cast<hssize_t>(rows * cols))
      fail(path + "/" + name, "expected " + std::to_string(rows * cols) + " values");
    std::vector<T> v(rows * cols);
    if (!v.empty()) d.read(v.data(), type);
    return v;
  }
  hsize_t rows_of(const H5::Group& g, const std::string& name, const std::string& path) const {
    if (!g.nameExists(name)) fail(path + "/" + name, "missing");
    H5::DataSpace sp = g.openDataSet(name).getSpace();
    hsize_t dims[2] = {0, 0};
    sp.getSimpleExtentDims(dims);
    return dims[0];
  }
};

void write_plant(H5::Group& root, const PlantData& p) {
  H5::Group inter = make_group(root, "interactions");
  for (const auto& x : p.interactions) {
    H5::Group g = make_group(inter, x.material_a + "__" + x.material_b);
    put(g, "material_a", x.material_a);
    put(g, "material_b", x.material_b);
    put(g, "restitution", x.restitution);
    put(g, "static_friction", x.static_friction);
    put(g, "rolling_friction", x.rolling_friction);
  }
  H5::Group organs = make_group(root, "organs");
  for (const auto& o : p.organs) {
    H5::Group g = make_group(organs, o.name);
    put(g, "material", o.material);
    put(g, "volume_m3", o.volume);
    put(g, "mass_kg", o.mass);
    put(g, "particle_mass_kg", o.particle_mass);
    put(g, "particle_density_kg_m3", o.particle_density);
    put(g, "moisture_fraction", o.moisture);
  }
  H5::Group parts = make_group(root, "particles");
  {
    std::vector<double> pos, r, rc, rho;
    std::vector<int> mat, organ, clump, member;
    for (const auto& q : p.particles) {
      pos.insert(pos.end(), {q.position.x(), q.position.y(), q.position.z()});
      r.push_back(q.radius);
      rc.push_back(q.contact_radius);
      rho.push_back(q.density);
      mat.push_back(q.material);
      organ.push_back(q.organ);
      clump.push_back(q.clump);
      member.push_back(q.clump_sphere);
    }
    put_matrix(parts, "position_m", pos, p.particles.size(), 3);
    put_column(parts, "radius_m", r);
    put_column(parts, "contact_radius_m", rc);
    put_column(parts, "density_kg_m3", rho);
    put_column(parts, "material", mat);
    put_column(parts, "organ", organ);
    put_column(parts, "clump", clump);
    put_column(parts, "clump_sphere", member);
  }
  H5::Group clumps = make_group(root, "clumps");
  for (std::size_t k = 0; k < p.clumps.size(); ++k) {
    const auto& c = p.clumps[k];
    char name[32];
    std::snprintf(name, sizeof name, "clump_%04zu", k);
    H5::Group g = make_group(clumps, name);
    put(g, "template", c.template_name);
    put(g, "organ", c.organ);
    put(g, "position_m", std::vector<double>{c.position.x(), c.position.y(), c.position.z()});
    put(g, "orientation_wxyz",
        std::vector<double>{c.orientation.w(), c.orientation.x(), c.orientation.y(), c.orientation.z()});
  }
  H5::Group kinds = make_group(root, "bond_kinds");
  for (const auto& k : p.bond_kinds) {
    H5::Group g = make_group(kinds, k.name);
    put(g, "normal_stiffness_n_m3", k.normal_stiffness);
    put(g, "shear_stiffness_n_m3", k.shear_stiffness);
    put(g, "normal_strength_pa", k.normal_strength);
    put(g, "shear_strength_pa", k.shear_strength);
  }
  H5::Group bonds = make_group(root, "bonds");
  std::vector<int> pair, kind;
  std::vector<double> radius;
  for (const auto& b : p.bonds) {
    pair.insert(pair.end(), {b.i, b.j});
    kind.push_back(b.kind);
    radius.push_back(b.radius);
  }
  put_column(bonds, "pair", pair, 2);
  put_column(bonds, "radius_m", radius);
  put_column(bonds, "kind", kind);
}

/// /effects/<name>/: one group per effect in creation order, one double attribute per parameter.
void write_effects(H5::Group& root, const std::vector<EffectSetting>& effects) {
  H5::Group all = make_group(root, "effects");
  for (const auto& e : effects) {
    H5::Group g = make_group(all, e.name);
    for (const auto& [k, v] : e.params) put(g, k, v);
  }
}

/// Index checks: a model that names a particle, organ or kind it does not hold is refused on read.
void check_index(const Reader& r, int v, std::size_t n, bool allow_none, const std::string& path) {
  if ((allow_none && v == -1) || (v >= 0 && static_cast<std::size_t>(v) < n)) return;
  r.fail(path, "index " + std::to_string(v) + " outside 0.." + std::to_string(n) + " (exclusive)");
}

std::vector<std::string> children(const H5::Group& g);

void read_plant(const Reader& r, const H5::Group& root, Model& model) {
  PlantData& p = model.plant;
  if (!root.nameExists("particles")) return;  // a corm-only model
  H5::Group inter = root.openGroup("interactions");
  for (const auto& name : children(inter)) {
    H5::Group g = inter.openGroup(name);
    const std::string path = "/interactions/" + name;
    Interaction x{r.str(g, "material_a", path), r.str(g, "material_b", path), r.num(g, "restitution", path),
                  r.num(g, "static_friction", path), r.num(g, "rolling_friction", path)};
    if (!model.find_material(x.material_a) || !model.find_material(x.material_b))
      r.fail(path, "names a material the file does not define");
    p.interactions.push_back(x);
  }
  H5::Group organs = root.openGroup("organs");
  for (const auto& name : children(organs)) {
    H5::Group g = organs.openGroup(name);
    const std::string path = "/organs/" + name;
    Organ o{name,
            r.str(g, "material", path),
            r.num(g, "volume_m3", path),
            r.num(g, "mass_kg", path),
            r.num(g, "particle_mass_kg", path),
            r.num(g, "particle_density_kg_m3", path),
            r.num(g, "moisture_fraction", path)};
    if (!model.find_material(o.material)) r.fail(path + "/material", "names a material the file does not define");
    p.organs.push_back(o);
  }
  H5::Group parts = root.openGroup("particles");
  const hsize_t n = r.rows_of(parts, "position_m", "/particles");
  const auto pos = r.column<double>(parts, "position_m", n, 3, H5::PredType::NATIVE_DOUBLE, "/particles");
  const auto rad = r.column<double>(parts, "radius_m", n, 1, H5::PredType::NATIVE_DOUBLE, "/particles");
  const auto rc = r.column<double>(parts, "contact_radius_m", n, 1, H5::PredType::NATIVE_DOUBLE, "/particles");
  const auto rho = r.column<double>(parts, "density_kg_m3", n, 1, H5::PredType::NATIVE_DOUBLE, "/particles");
  const auto mat = r.column<int>(parts, "material", n, 1, H5::PredType::NATIVE_INT, "/particles");
  const auto org = r.column<int>(parts, "organ", n, 1, H5::PredType::NATIVE_INT, "/particles");
  const auto clu = r.column<int>(parts, "clump", n, 1, H5::PredType::NATIVE_INT, "/particles");
  const auto mem = r.column<int>(parts, "clump_sphere", n, 1, H5::PredType::NATIVE_INT, "/particles");

  H5::Group clumps = root.openGroup("clumps");
  for (const auto& name : children(clumps)) {
    H5::Group g = clumps.openGroup(name);
    const std::string path = "/clumps/" + name;
    ClumpInstance c;
    c.template_name = r.str(g, "template", path);
    c.organ = r.str(g, "organ", path);
    const auto x = r.vec(g, "position_m", 3, path);
    const auto q = r.vec(g, "orientation_wxyz", 4, path);
    c.position = Eigen::Vector3d(x[0], x[1], x[2]);
    c.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    bool found = false;
    for (const auto& t : model.templates) found = found || t.name == c.template_name;
    if (!found) r.fail(path + "/template", "names template '" + c.template_name + "' that the file does not define");
    p.clumps.push_back(c);
  }
  for (hsize_t i = 0; i < n; ++i) {
    PlantParticle q;
    q.position = Eigen::Vector3d(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    q.radius = rad[i];
    q.contact_radius = rc[i];
    q.density = rho[i];
    q.material = mat[i];
    q.organ = org[i];
    q.clump = clu[i];
    q.clump_sphere = mem[i];
    const std::string path = "/particles[" + std::to_string(i) + "]";
    check_index(r, q.material, model.materials.size(), false, path + "/material");
    check_index(r, q.organ, p.organs.size(), false, path + "/organ");
    check_index(r, q.clump, p.clumps.size(), true, path + "/clump");
    p.particles.push_back(q);
  }
  H5::Group kinds = root.openGroup("bond_kinds");
  for (const auto& name : children(kinds)) {
    H5::Group g = kinds.openGroup(name);
    const std::string path = "/bond_kinds/" + name;
    p.bond_kinds.push_back({name, r.num(g, "normal_stiffness_n_m3", path), r.num(g, "shear_stiffness_n_m3", path),
                            r.num(g, "normal_strength_pa", path), r.num(g, "shear_strength_pa", path)});
  }
  H5::Group bonds = root.openGroup("bonds");
  const hsize_t m = r.rows_of(bonds, "pair", "/bonds");
  const auto pair = r.column<int>(bonds, "pair", m, 2, H5::PredType::NATIVE_INT, "/bonds");
  const auto brad = r.column<double>(bonds, "radius_m", m, 1, H5::PredType::NATIVE_DOUBLE, "/bonds");
  const auto kind = r.column<int>(bonds, "kind", m, 1, H5::PredType::NATIVE_INT, "/bonds");
  for (hsize_t k = 0; k < m; ++k) {
    Bond b{pair[2 * k], pair[2 * k + 1], brad[k], kind[k]};
    const std::string path = "/bonds[" + std::to_string(k) + "]";
    check_index(r, b.i, p.particles.size(), false, path + "/pair");
    check_index(r, b.j, p.particles.size(), false, path + "/pair");
    check_index(r, b.kind, p.bond_kinds.size(), false, path + "/kind");
    p.bonds.push_back(b);
  }
}

/// Effects of a schema-3 file; a file without the group (schema 1-2) carries none.
void read_effects(const Reader& r, const H5::Group& root, Model& model) {
  if (!root.nameExists("effects")) return;
  H5::Group all = root.openGroup("effects");
  for (const auto& name : children(all)) {
    H5::Group g = all.openGroup(name);
    const std::string path = "/effects/" + name;
    EffectSetting e{name, {}};
    for (int i = 0, n = g.getNumAttrs(); i < n; ++i) {
      H5::Attribute a = g.openAttribute(static_cast<unsigned>(i));
      if (a.getTypeClass() != H5T_FLOAT) r.fail(path + "/" + a.getName(), "is not a number");
      double v = 0.0;
      a.read(H5::PredType::NATIVE_DOUBLE, &v);
      e.params[a.getName()] = v;
    }
    model.effects.push_back(std::move(e));
  }
}

/// Child names of a group in creation order.
std::vector<std::string> children(const H5::Group& g) {
  std::vector<std::string> names;
  H5Literate(
      g.getId(), H5_INDEX_CRT_ORDER, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
        static_cast<std::vector<std::string>*>(op)->emplace_back(name);
        return 0;
      },
      &names);
  return names;
}

}  // namespace

void write_model(const std::filesystem::path& file, const Model& model) {
  write_atomically(file, [&](const std::filesystem::path& tmp) {
    H5::Exception::dontPrint();
    try {
      H5::H5File f(tmp.string(), H5F_ACC_TRUNC);
      H5::Group root = f.openGroup("/");
      put(root, "format", std::string(kModelFormatName));
      put(root, "schema_version", kModelSchemaVersion);
      put(root, "plantdem_version", std::string(kVersion));

      H5::Group mats = make_group(root, "materials");
      for (const auto& m : model.materials) {
        H5::Group g = make_group(mats, m.name);
        put(g, "density_kg_m3", m.density);
        put(g, "youngs_modulus_pa", m.youngs_modulus);
        put(g, "poisson_ratio", m.poisson_ratio);
      }

      H5::Group tpls = make_group(root, "templates");
      for (const auto& t : model.templates) {
        H5::Group g = make_group(tpls, t.name);
        put(g, "material", t.material);
        put(g, "volume_m3", t.volume);
        put(g, "mass_kg", t.mass);
        put(g, "sphere_density_kg_m3", t.sphere_density);
        put(g, "sphere_volume_sum_m3", t.sphere_volume_sum);
        std::vector<double> sp;
        for (const auto& s : t.spheres) sp.insert(sp.end(), {s.center.x(), s.center.y(), s.center.z(), s.radius});
        put_matrix(g, "spheres_xyzr_m", sp, t.spheres.size(), 4);
        std::vector<double> in(9);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) in[static_cast<std::size_t>(3 * i + j)] = t.inertia(i, j);
        put_matrix(g, "inertia_kg_m2", in, 3, 3);
      }

      write_plant(root, model.plant);
      write_effects(root, model.effects);

      H5::Group prov = make_group(root, "provenance");
      const auto& p = model.provenance;
      put(prov, "source_file", p.source_file);
      put(prov, "source_sha256", p.source_sha256);
      put(prov, "plantdem_version", p.plantdem_version);
      put(prov, "command", p.command);
      put(prov, "created_utc", p.created_utc);
      H5::Group params = make_group(prov, "parameters");
      for (const auto& [k, v] : p.parameters) put(params, k, v);
      f.close();
    } catch (const H5::Exception& e) {
      throw InputError(file.string(), "HDF5 write failed: " + e.getDetailMsg(),
                       "check free disk space and permissions");
    }
  });
}

Model read_model(const std::filesystem::path& file) {
  H5::Exception::dontPrint();
  Reader r{file.string()};
  if (!std::filesystem::exists(file)) throw InputError(file.string(), "no such file", "check the path");
  if (H5Fis_hdf5(file.string().c_str()) <= 0)
    throw InputError(file.string(), "not an HDF5 file", "give a model written by plantdem mesh-to-model or build");
  Model model;
  try {
    H5::H5File f(file.string(), H5F_ACC_RDONLY);
    H5::Group root = f.openGroup("/");
    if (!root.attrExists("format") || r.str(root, "format", "") != kModelFormatName)
      throw InputError(file.string(), "field '/format' is not '" + std::string(kModelFormatName) + "'",
                       "give a model written by plantdem");
    const int version = r.integer(root, "schema_version", "");
    if (version < kOldestReadableModelSchemaVersion || version > kModelSchemaVersion)
      throw InputError(file.string(),
                       "field '/schema_version' is " + std::to_string(version) + ", this plantdem reads " +
                           std::to_string(kOldestReadableModelSchemaVersion) + " to " +
                           std::to_string(kModelSchemaVersion),
                       "rebuild the model with this plantdem (" + std::string(kVersion) + ")");

    H5::Group mats = root.openGroup("materials");
    for (const auto& name : children(mats)) {
      H5::Group g = mats.openGroup(name);
      const std::string path = "/materials/" + name;
      model.materials.push_back({name, r.num(g, "density_kg_m3", path), r.num(g, "youngs_modulus_pa", path),
                                 r.num(g, "poisson_ratio", path)});
    }
    H5::Group tpls = root.openGroup("templates");
    for (const auto& name : children(tpls)) {
      H5::Group g = tpls.openGroup(name);
      const std::string path = "/templates/" + name;
      ClumpTemplate t;
      t.name = name;
      t.material = r.str(g, "material", path);
      t.volume = r.num(g, "volume_m3", path);
      t.mass = r.num(g, "mass_kg", path);
      t.sphere_density = r.num(g, "sphere_density_kg_m3", path);
      t.sphere_volume_sum = r.num(g, "sphere_volume_sum_m3", path);
      hsize_t rows = 0;
      const auto sp = r.matrix(g, "spheres_xyzr_m", 4, rows, path);
      for (hsize_t i = 0; i < rows; ++i)
        t.spheres.push_back({Eigen::Vector3d(sp[4 * i], sp[4 * i + 1], sp[4 * i + 2]), sp[4 * i + 3]});
      const auto in = r.matrix(g, "inertia_kg_m2", 3, rows, path);
      if (rows != 3) r.fail(path + "/inertia_kg_m2", "expected 3 x 3");
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) t.inertia(i, j) = in[static_cast<std::size_t>(3 * i + j)];
      if (!model.find_material(t.material))
        r.fail(path + "/material", "names material '" + t.material + "' that the file does not define");
      model.templates.push_back(std::move(t));
    }
    if (version >= 2) read_plant(r, root, model);
    if (version >= 3) read_effects(r, root, model);
    H5::Group prov = root.openGroup("provenance");
    auto& p = model.provenance;
    p.source_file = r.str(prov, "source_file", "/provenance");
    p.source_sha256 = r.str(prov, "source_sha256", "/provenance");
    p.plantdem_version = r.str(prov, "plantdem_version", "/provenance");
    p.command = r.str(prov, "command", "/provenance");
    p.created_utc = r.str(prov, "created_utc", "/provenance");
    H5::Group params = prov.openGroup("parameters");
    for (int i = 0, n = params.getNumAttrs(); i < n; ++i) {
      H5::Attribute a = params.openAttribute(static_cast<unsigned>(i));
      std::string v;
      a.read(a.getStrType(), v);
      p.parameters[a.getName()] = v;
    }
  } catch (const H5::Exception& e) {
    throw InputError(file.string(), "unreadable model file: " + e.getDetailMsg(),
                     "rebuild the model with plantdem");
  }
  check_model_values(model, file.string());
  return model;
}

void write_model_xdmf(const std::filesystem::path& xdmf_file, const std::filesystem::path& h5_file,
                      const Model& model) {
  const auto& p = model.plant;
  const std::size_t n = p.particles.size(), m = p.bonds.size();
  // The sidecar lives beside the model; a relative reference keeps the pair movable.
  const std::string h5 = h5_file.filename().string();
  auto item = [&](const std::string& path, const std::string& dims, const std::string& type, int precision) {
    std::ostringstream o;
    o << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << precision
      << "\" Format=\"HDF\">" << h5 << ":" << path << "</DataItem>";
    return o.str();
  };
  auto attr = [&](const std::string& name, const std::string& path, const std::string& type, int precision,
                  std::size_t count, const std::string& center) {
    return "      <Attribute Name=\"" + name + "\" AttributeType=\"Scalar\" Center=\"" + center + "\">\n        " +
           item(path, std::to_string(count), type, precision) + "\n      </Attribute>\n";
  };
  const std::string geometry = "      <Geometry GeometryType=\"XYZ\">\n        " +
                               item("/particles/position_m", std::to_string(n) + " 3", "Float", 8) +
                               "\n      </Geometry>\n";
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<!-- plantdem model view: particles as points (use a Glyph filter scaled by radius_m), bonds as\n"
    << "     two-point lines. Arrays live in " << h5 << " (docs/model-format.md). -->\n"
    << "<Xdmf Version=\"3.0\">\n  <Domain>\n    <Grid Name=\"plant\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
  x << "    <Grid Name=\"particles\" GridType=\"Uniform\">\n"
    << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
    << geometry << attr("radius_m", "/particles/radius_m", "Float", 8, n, "Node")
    << attr("contact_radius_m", "/particles/contact_radius_m", "Float", 8, n, "Node")
    << attr("density_kg_m3", "/particles/density_kg_m3", "Float", 8, n, "Node")
    << attr("organ", "/particles/organ", "Int", 4, n, "Node")
    << attr("material", "/particles/material", "Int", 4, n, "Node")
    << attr("clump", "/particles/clump", "Int", 4, n, "Node") << "    </Grid>\n";
  if (m > 0) {
    x << "    <Grid Name=\"bonds\" GridType=\"Uniform\">\n"
      << "      <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << m << "\" NodesPerElement=\"2\">\n        "
      << item("/bonds/pair", std::to_string(m) + " 2", "Int", 4) << "\n      </Topology>\n"
      << geometry << attr("bond_radius_m", "/bonds/radius_m", "Float", 8, m, "Cell")
      << attr("kind", "/bonds/kind", "Int", 4, m, "Cell") << "    </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_text_atomically(xdmf_file, x.str());
}

}  // namespace plantdem::io
