// HDF5 adapter for the model file (docs/model-format.md). Groups are created with link creation order
// tracked so materials and templates come back in the order they were written.
#include "solver/io/model_file.hpp"

#include <H5Cpp.h>

#include <string>
#include <vector>

#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"

namespace plantdem::io {

namespace {

H5::Group make_group(H5::Group& parent, const std::string& name) {
  H5::PropList gcpl(H5Pcreate(H5P_GROUP_CREATE));
  H5Pset_link_creation_order(gcpl.getId(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  return H5::Group(H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl.getId(), H5P_DEFAULT));
}

void put(H5::H5Object& obj, const std::string& key, const std::string& value) {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  H5::Attribute a = obj.createAttribute(key, t, H5::DataSpace(H5S_SCALAR));
  a.write(t, value);
}
void put(H5::H5Object& obj, const std::string& key, double value) {
  H5::Attribute a = obj.createAttribute(key, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}
void put(H5::H5Object& obj, const std::string& key, int value) {
  H5::Attribute a = obj.createAttribute(key, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT, &value);
}

void put_matrix(H5::Group& g, const std::string& name, const std::vector<double>& rowmajor, hsize_t rows,
                hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
  if (rows * cols > 0) d.write(rowmajor.data(), H5::PredType::NATIVE_DOUBLE);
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
};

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
    if (version != kModelSchemaVersion)
      throw InputError(file.string(),
                       "field '/schema_version' is " + std::to_string(version) + ", this plantdem reads " +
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
  return model;
}

}  // namespace plantdem::io
