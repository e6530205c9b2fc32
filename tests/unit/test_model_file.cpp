// The model file round-trips exactly (schema 3: templates, the plant and its effects), still reads
// schemas 1 and 2 (no effects), refuses
// other schema versions, and a failed write leaves any earlier file untouched.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/io/sphere_export.hpp"

namespace fs = std::filesystem;
using namespace plantdem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("plantdem_model_file_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

Model sample_model() {
  Model m;
  m.materials.push_back({"corm", 1540.0, 5.3e6, 0.25});
  m.materials.push_back({"petiole", 1130.0, 1.67e8, 0.4});
  ClumpTemplate t;
  t.name = "mother_corm";
  t.material = "corm";
  t.spheres = {{Eigen::Vector3d(0.001, -0.002, 0.003), 0.01}, {Eigen::Vector3d(0, 0, -0.02), 0.0125}};
  t.volume = 1.8e-4;
  t.mass = 0.2772;
  t.inertia << 1e-4, 1e-9, 0, 1e-9, 1.1e-4, 0, 0, 0, 0.9e-4;
  t.sphere_volume_sum = 1.2e-5;
  t.sphere_density = t.volume * 1540.0 / t.sphere_volume_sum;
  m.templates.push_back(t);
  ClumpTemplate s = t;
  s.name = "a_sister_corm";  // sorts before "mother": order must come from creation, not names
  m.templates.push_back(s);
  m.provenance = {"scans/x.stl", "abc123", "0.1.0", "mesh-to-model", "2026-01-01T00:00:00Z",
                  {{"spheres", "58"}, {"density_kg_m3", "1540"}}};
  return m;
}

}  // namespace

TEST(ModelFile, RoundTripIsExact) {
  const fs::path f = temp_dir() / "m.h5";
  const Model m = sample_model();
  io::write_model(f, m);
  const Model r = io::read_model(f);
  ASSERT_EQ(r.materials.size(), 2u);
  EXPECT_EQ(r.materials[1].name, "petiole");
  EXPECT_EQ(r.materials[1].youngs_modulus, 1.67e8);  // doubles stored as IEEE doubles: bit-exact
  ASSERT_EQ(r.templates.size(), 2u);
  EXPECT_EQ(r.templates[0].name, "mother_corm");  // creation order kept
  EXPECT_EQ(r.templates[1].name, "a_sister_corm");
  const auto& t = r.templates[0];
  ASSERT_EQ(t.spheres.size(), 2u);
  EXPECT_EQ(t.spheres[0].center, m.templates[0].spheres[0].center);
  EXPECT_EQ(t.spheres[1].radius, 0.0125);
  EXPECT_EQ(t.inertia, m.templates[0].inertia);
  EXPECT_EQ(t.mass, m.templates[0].mass);
  EXPECT_EQ(t.sphere_density, m.templates[0].sphere_density);
  EXPECT_EQ(r.provenance.source_sha256, "abc123");
  EXPECT_EQ(r.provenance.parameters.at("spheres"), "58");
  EXPECT_EQ(r.provenance.parameters.size(), 2u);
}

namespace {

Model sample_plant() {
  Model m = sample_model();
  auto& p = m.plant;
  p.interactions.push_back({"petiole", "corm", 0.0891, 0.6073, 0.4896});
  p.organs.push_back({"mother_corm", "corm", 1.8e-4, 0.2772, 0.2772, 35574.0, 0.7542});
  p.organs.push_back({"petiole_1", "petiole", 2.0e-5, 0.0226, 0.0226, 1500.0, 0.8834});
  p.clumps.push_back({"mother_corm", "mother_corm", Eigen::Vector3d(0, 0, -0.03),
                      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()))});
  p.particles.push_back({Eigen::Vector3d(0.001, -0.002, -0.027), 0.01, 0.0129, 35574.0, 0, 0, 0, 0});
  p.particles.push_back({Eigen::Vector3d(0, 0, -0.05), 0.0125, 0.0162, 35574.0, 0, 0, 0, 1});
  p.particles.push_back({Eigen::Vector3d(0, 0, 0.012), 0.0025, 0.00315, 1500.0, 1, 1, -1, -1});
  p.bond_kinds.push_back({"pseudostem_corm", 8.15e9, 8.0e9, 1.22e9, 1.2e9});
  p.bonds.push_back({0, 2, 0.00315, 0});
  return m;
}

}  // namespace

TEST(ModelFile, PlantRoundTripIsExact) {
  const fs::path f = temp_dir() / "plant.h5";
  const Model m = sample_plant();
  io::write_model(f, m);
  const Model r = io::read_model(f);
  const auto &a = m.plant, &b = r.plant;
  ASSERT_EQ(b.particles.size(), 3u);
  ASSERT_EQ(b.bonds.size(), 1u);
  ASSERT_EQ(b.organs.size(), 2u);
  ASSERT_EQ(b.clumps.size(), 1u);
  ASSERT_EQ(b.interactions.size(), 1u);
  ASSERT_EQ(b.bond_kinds.size(), 1u);
  // Doubles are stored as IEEE doubles: every value comes back bit-exact.
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(b.particles[k].position, a.particles[k].position);
    EXPECT_EQ(b.particles[k].radius, a.particles[k].radius);
    EXPECT_EQ(b.particles[k].contact_radius, a.particles[k].contact_radius);
    EXPECT_EQ(b.particles[k].density, a.particles[k].density);
    EXPECT_EQ(b.particles[k].material, a.particles[k].material);
    EXPECT_EQ(b.particles[k].organ, a.particles[k].organ);
    EXPECT_EQ(b.particles[k].clump, a.particles[k].clump);
    EXPECT_EQ(b.particles[k].clump_sphere, a.particles[k].clump_sphere);
  }
  EXPECT_EQ(b.bonds[0].i, 0);
  EXPECT_EQ(b.bonds[0].j, 2);
  EXPECT_EQ(b.bonds[0].radius, 0.00315);
  EXPECT_EQ(b.bond_kinds[0].shear_stiffness, 8.0e9);
  EXPECT_EQ(b.bond_kinds[0].shear_strength, 1.2e9);
  EXPECT_EQ(b.organs[1].name, "petiole_1");
  EXPECT_EQ(b.organs[1].particle_density, 1500.0);
  EXPECT_EQ(b.organs[0].moisture, 0.7542);
  EXPECT_EQ(b.clumps[0].orientation.coeffs(), a.clumps[0].orientation.coeffs());
  EXPECT_EQ(b.clumps[0].position, a.clumps[0].position);
  EXPECT_EQ(b.interactions[0].rolling_friction, 0.4896);
}

TEST(ModelFile, SchemaOneFileIsStillRead) {
  const fs::path f = temp_dir() / "v1.h5";
  io::write_model(f, sample_model());
  {
    // Turn it into what a schema-1 writer produced: no plant groups, version 1.
    H5::H5File h(f.string(), H5F_ACC_RDWR);
    for (const char* g : {"interactions", "organs", "particles", "clumps", "bond_kinds", "bonds"})
      H5Ldelete(h.getId(), g, H5P_DEFAULT);
    const int v = 1;
    h.openGroup("/").openAttribute("schema_version").write(H5::PredType::NATIVE_INT, &v);
  }
  const Model r = io::read_model(f);
  EXPECT_EQ(r.templates.size(), 2u);
  EXPECT_TRUE(r.plant.particles.empty());
}

TEST(ModelFile, EffectsRoundTripInOrderWithExactValues) {
  const fs::path f = temp_dir() / "effects.h5";
  Model a = sample_plant();
  // Out of alphabetical order on purpose: the file keeps the order they were switched on in.
  a.effects = {{"viscous_drag", {{"coefficient", 12.5}}},
               {"root_anchorage", {{"fibres", 40.0}, {"strain_scale", 1.0 / 3.0}}},
               {"measurement_chain", {}}};
  io::write_model(f, a);
  const Model b = io::read_model(f);
  ASSERT_EQ(b.effects.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(b.effects[k].name, a.effects[k].name);
    EXPECT_EQ(b.effects[k].params, a.effects[k].params);  // doubles bit-exact: HDF5 stores them as written
  }
}

TEST(ModelFile, SchemaTwoFileIsReadWithNoEffects) {
  const fs::path f = temp_dir() / "v2.h5";
  Model a = sample_plant();
  a.effects = {{"viscous_drag", {{"coefficient", 12.5}}}};
  io::write_model(f, a);
  {
    // What a schema-2 writer produced: no /effects group, version 2.
    H5::H5File h(f.string(), H5F_ACC_RDWR);
    H5Ldelete(h.getId(), "effects", H5P_DEFAULT);
    const int v = 2;
    h.openGroup("/").openAttribute("schema_version").write(H5::PredType::NATIVE_INT, &v);
  }
  const Model b = io::read_model(f);
  EXPECT_TRUE(b.effects.empty());
  EXPECT_EQ(b.plant.particles.size(), a.plant.particles.size());
}

TEST(ModelFile, BondNamingAMissingParticleIsRefused) {
  const fs::path f = temp_dir() / "badbond.h5";
  Model m = sample_plant();
  m.plant.bonds[0].j = 7;  // only 3 particles
  io::write_model(f, m);
  try {
    io::read_model(f);
    FAIL() << "a bond to particle 7 of 3 was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/bonds[0]/pair"), std::string::npos) << e.what();
  }
}

TEST(ModelFile, XdmfSidecarReferencesTheArraysOfTheModel) {
  const fs::path d = temp_dir();
  const Model m = sample_plant();
  io::write_model(d / "p.h5", m);
  io::write_model_xdmf(d / "p.xdmf", d / "p.h5", m);
  std::ifstream in(d / "p.xdmf");
  const std::string x((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(x.find("p.h5:/particles/position_m"), std::string::npos);
  EXPECT_NE(x.find("TopologyType=\"Polyline\" NumberOfElements=\"1\" NodesPerElement=\"2\""), std::string::npos);
  EXPECT_NE(x.find("p.h5:/bonds/pair"), std::string::npos);
  EXPECT_NE(x.find("Dimensions=\"3 3\""), std::string::npos);  // 3 particles x 3 coordinates
}

TEST(ModelFile, OtherSchemaVersionIsRefusedNamingTheField) {
  const fs::path f = temp_dir() / "old.h5";
  io::write_model(f, sample_model());
  {
    H5::H5File h(f.string(), H5F_ACC_RDWR);
    H5::Attribute a = h.openGroup("/").openAttribute("schema_version");
    const int v = 99;
    a.write(H5::PredType::NATIVE_INT, &v);
  }
  try {
    io::read_model(f);
    FAIL() << "a schema 99 file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("schema_version"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
  }
}

TEST(ModelFile, NonHdf5FileIsRefused) {
  const fs::path f = temp_dir() / "not.h5";
  std::ofstream(f) << "hello";
  EXPECT_THROW(io::read_model(f), InputError);
}

TEST(ModelFile, FailedWriteLeavesEarlierFileAndNoTemporary) {
  const fs::path d = temp_dir() / "atomic";
  fs::create_directories(d);
  const fs::path f = d / "m.h5";
  io::write_model(f, sample_model());
  const std::string before = io::sha256_file(f);
  Model bad = sample_model();
  bad.materials.push_back(bad.materials[0]);  // duplicate group name: HDF5 refuses mid-write
  EXPECT_THROW(io::write_model(f, bad), InputError);
  EXPECT_EQ(io::sha256_file(f), before);  // the earlier model is untouched
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++files;
  EXPECT_EQ(files, 1);  // no temporary left behind
}

TEST(ModelFile, Sha256OfKnownBytes) {
  const fs::path f = temp_dir() / "abc.txt";
  std::ofstream(f, std::ios::binary) << "abc";
  // FIPS 180-2 test vector for "abc".
  EXPECT_EQ(io::sha256_file(f), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(SphereExport, LiggghtsAndCsvListEverySphereInMetres) {
  const fs::path d = temp_dir();
  const Model m = sample_model();
  io::write_liggghts_multisphere(d / "t.txt", m.templates[0]);
  io::write_sphere_csv(d / "t.csv", m.templates[0]);
  std::ifstream lig(d / "t.txt");
  std::string line;
  std::getline(lig, line);
  EXPECT_EQ(line.rfind("#", 0), 0u);  // comment header
  double x, y, z, r;
  lig >> x >> y >> z >> r;
  EXPECT_DOUBLE_EQ(x, 0.001);
  EXPECT_DOUBLE_EQ(r, 0.01);
  std::ifstream csv(d / "t.csv");
  std::getline(csv, line);
  EXPECT_EQ(line, "x_m,y_m,z_m,r_m");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
}

TEST(ModelFile, WriterLeavesNoObjectOpen) {
  // A leaked HDF5 handle keeps the file open and locked, so another process cannot read the model.
  const fs::path f = temp_dir() / "closed.h5";
  io::write_model(f, sample_model());
  const unsigned kinds = H5F_OBJ_FILE | H5F_OBJ_GROUP | H5F_OBJ_DATASET | H5F_OBJ_ATTR;
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, kinds), 0);
}
