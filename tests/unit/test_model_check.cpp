// A model file read back is checked like any other input (solver/model_check.hpp): a valid plant reads
// back; a NaN radius or position, a negative radius, a bond to a particle that is not there, a bond of a
// particle with itself and an impossible Poisson ratio are each refused with InputError naming the file
// and the field, instead of becoming a plant of NaN particles later.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/model_check.hpp"

namespace fs = std::filesystem;
using namespace plantdem;

namespace {

/// Two bonded spheres of one organ: the smallest plant a model file holds (SYNTHETIC, made here).
Model two_sphere_plant() {
  Model m;
  m.materials.push_back({"petiole", 1000.0, 1.67e8, 0.4});
  ClumpTemplate t;
  t.name = "bead";
  t.material = "petiole";
  t.spheres.push_back({Eigen::Vector3d::Zero(), 0.002});
  t.volume = 4.0 / 3.0 * M_PI * 8e-9;
  t.mass = 1000.0 * t.volume;
  t.sphere_density = 1000.0;
  t.sphere_volume_sum = t.volume;
  t.inertia = Eigen::Matrix3d::Identity() * 0.4 * t.mass * 4e-6;
  m.templates.push_back(t);
  m.plant.organs.push_back({"petiole_1", "petiole", 6.7e-8, 6.7e-5, 6.7e-5, 1000.0, 0.8834});
  m.plant.interactions.push_back({"petiole", "petiole", 0.5, 0.5, 0.01});
  for (int k = 0; k < 2; ++k) {
    PlantParticle p;
    p.position = Eigen::Vector3d(0.0, 0.0, 0.004 * k);
    p.radius = 0.002;
    p.contact_radius = 0.0022;
    p.density = 1000.0;
    p.material = 0;
    p.organ = 0;
    m.plant.particles.push_back(p);
  }
  m.plant.bond_kinds.push_back({"petiole_petiole", 8.15e9, 8.15e9, 1.22e9, 1.22e9});
  m.plant.bonds.push_back({0, 1, 0.001, 0});
  m.provenance.command = "test";
  return m;
}

/// The message read_model gives for the plant after `damage`, written to a file (empty: none).
std::string refusal(const std::function<void(Model&)>& damage) {
  const fs::path file = fs::temp_directory_path() / ("plantdem_model_check_" + std::to_string(::getpid()) + ".h5");
  Model m = two_sphere_plant();
  damage(m);
  io::write_model(file, m);
  std::string msg;
  try {
    io::read_model(file);
  } catch (const InputError& e) {
    msg = e.what();
  }
  fs::remove(file);
  return msg;
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST(ModelCheck, AValidPlantReadsBack) {
  EXPECT_EQ(refusal([](Model&) {}), "");
  EXPECT_NO_THROW(check_model_values(two_sphere_plant(), "in memory"));
}

TEST(ModelCheck, NonFiniteAndNegativeValuesAreRefusedNamingTheField) {
  const std::string nan_radius = refusal([](Model& m) { m.plant.particles[1].radius = kNaN; });
  EXPECT_NE(nan_radius.find("/plant/particles row 1: radius"), std::string::npos) << nan_radius;
  EXPECT_NE(nan_radius.find("not a finite number"), std::string::npos) << nan_radius;
  EXPECT_NE(nan_radius.find("plantdem_model_check_"), std::string::npos) << "names the file: " << nan_radius;
  const std::string neg = refusal([](Model& m) { m.plant.particles[0].radius = -0.002; });
  EXPECT_NE(neg.find("must be positive"), std::string::npos) << neg;
  const std::string pos = refusal([](Model& m) { m.plant.particles[0].position.y() = kNaN; });
  EXPECT_NE(pos.find("/plant/particles row 0: position"), std::string::npos) << pos;
  const std::string tpl = refusal([](Model& m) { m.templates[0].spheres[0].radius = kNaN; });
  EXPECT_NE(tpl.find("/templates/bead/spheres_xyzr_m row 0: radius"), std::string::npos) << tpl;
  const std::string nu = refusal([](Model& m) { m.materials[0].poisson_ratio = 0.7; });
  EXPECT_NE(nu.find("poisson_ratio"), std::string::npos) << nu;
}

// A value with an interval: not finite, or outside it, each in its own words and with the interval.
TEST(ModelCheck, IntervalValuesNameTheFieldAndTheInterval) {
  const std::string nu = refusal([](Model& m) { m.materials[0].poisson_ratio = 0.7; });
  EXPECT_NE(nu.find("/materials/petiole/poisson_ratio: is 0.7, outside (-1, 0.5]"), std::string::npos) << nu;
  const std::string nu_nan = refusal([](Model& m) { m.materials[0].poisson_ratio = kNaN; });
  EXPECT_NE(nu_nan.find("poisson_ratio: is nan, not a finite number"), std::string::npos) << nu_nan;
  const std::string e = refusal([](Model& m) { m.plant.interactions[0].restitution = 0.0; });
  EXPECT_NE(e.find("/plant/interactions row 0: restitution: is 0, outside (0, 1]"), std::string::npos) << e;
  const std::string e_inf =
      refusal([](Model& m) { m.plant.interactions[0].restitution = std::numeric_limits<double>::infinity(); });
  EXPECT_NE(e_inf.find("restitution: is inf, not a finite number"), std::string::npos) << e_inf;
}

TEST(ModelCheck, BondsToMissingParticlesOrToThemselvesAreRefused) {
  // The file reader refuses an index out of range itself; the check covers models made in memory too.
  Model far = two_sphere_plant();
  far.plant.bonds[0].j = 7;
  EXPECT_THROW(check_model_values(far, "in memory"), InputError);
  const std::string self = refusal([](Model& m) { m.plant.bonds[0].j = 0; });
  EXPECT_NE(self.find("to itself"), std::string::npos) << self;
  const std::string radius = refusal([](Model& m) { m.plant.bonds[0].radius = 0.0; });
  EXPECT_NE(radius.find("/plant/bonds row 0: radius"), std::string::npos) << radius;
}
