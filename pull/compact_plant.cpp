// The compact test plant; see compact_plant.hpp for the rationale.
#include "pull/compact_plant.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pull/taro_defaults.hpp"
#include "solver/error.hpp"

namespace plantdem::pull {

namespace {
constexpr double kCormMoisture = 0.7542;     // fraction, paper 2.2.2
constexpr double kPetioleMoisture = 0.8834;  // fraction, paper 2.2.2
constexpr double kX1 = 8.15e9;               // N/m^3, petiole bond stiffness (paper 3.1.2)
constexpr double kX2 = 1.22e9;               // Pa, petiole bond critical stress (paper 3.1.2)
}  // namespace

namespace {

void check_spec(const CompactPlantSpec& s) {
  auto need = [](bool ok, const char* field, const char* range) {
    if (!ok)
      throw InputError(std::string("compact_plant.") + field, std::string("out of range ") + range, "");
  };
  need(s.corm_length > 0 && s.corm_width > 0 && s.corm_height > 0, "corm dimensions", "(0, inf) m");
  need(s.corm_spheres >= 3, "corm_spheres", "[3, inf)");
  need(s.cover >= 0, "cover", "[0, inf) m");
  need(s.petiole_top > 0, "petiole_top", "(0, inf) m");
  need(s.ring_spheres >= 3, "ring_spheres", "[3, inf)");
  need(s.petiole_radius > 0, "petiole_radius", "(0, inf) m");
  need(s.petiole_wall > 0, "petiole_wall", "(0, inf) m");
}

// Mother corm: an ellipsoid of semi-axes a, b, c; spheres along z at equal spacing, radius of the
// section's inscribed circle so no sphere sticks out of the ellipsoid.
void add_corm(Model& m, const CompactPlantSpec& s) {
  const double a = 0.5 * s.corm_length, b = 0.5 * s.corm_width, c = 0.5 * s.corm_height;
  const double rho_corm = m.materials[0].density;
  ClumpTemplate corm;
  corm.name = "mother_corm";
  corm.material = "corm";
  corm.volume = 4.0 / 3.0 * M_PI * a * b * c;
  corm.mass = corm.volume * rho_corm;
  corm.inertia = Eigen::Matrix3d::Zero();
  corm.inertia(0, 0) = corm.mass / 5.0 * (b * b + c * c);
  corm.inertia(1, 1) = corm.mass / 5.0 * (a * a + c * c);
  corm.inertia(2, 2) = corm.mass / 5.0 * (a * a + b * b);
  const int k = s.corm_spheres;
  const double half_span = c * (1.0 - 1.0 / k);  // outermost centres, leaving room for their radius
  for (int q = 0; q < k; ++q) {
    const double z = -half_span + 2.0 * half_span * q / (k - 1);
    const double section = std::min(a, b) * std::sqrt(std::max(1.0 - (z * z) / (c * c), 0.0));
    const double r = std::max(section, 0.5 * (c - std::abs(z)));
    corm.spheres.push_back({Eigen::Vector3d(0, 0, z), std::min(r, c - std::abs(z))});
  }
  for (const auto& sp : corm.spheres) corm.sphere_volume_sum += 4.0 / 3.0 * M_PI * std::pow(sp.radius, 3);
  corm.sphere_density = corm.mass / corm.sphere_volume_sum;
  m.templates.push_back(corm);

  const double corm_centre_z = -s.cover - c;
  Organ corm_organ{"mother_corm",       "corm",       corm.volume, corm.mass, corm.mass,
                   corm.sphere_density, kCormMoisture};
  m.plant.organs.push_back(corm_organ);
  m.plant.clumps.push_back(
      {"mother_corm", "mother_corm", Eigen::Vector3d(0, 0, corm_centre_z), Eigen::Quaterniond::Identity()});
  for (int q = 0; q < k; ++q) {
    PlantParticle p;
    p.position = Eigen::Vector3d(0, 0, corm_centre_z) + corm.spheres[q].center;
    p.radius = corm.spheres[q].radius;
    p.contact_radius = moisture_contact_radius(p.radius, kCormMoisture, rho_corm);
    p.density = corm.sphere_density;
    p.material = 0;
    p.organ = 0;
    p.clump = 0;
    p.clump_sphere = q;
    m.plant.particles.push_back(p);
  }
}

// Petiole bundle: rings of touching spheres on a circle, pitch one diameter, from one radius above
// the corm top (clear of the corm's spheres, within reach of their contact radii, so the first ring
// bonds to the corm) up to petiole_top.
void add_petiole(Model& m, const CompactPlantSpec& s) {
  const double r = s.petiole_radius;
  const int n = s.ring_spheres;
  const double ring = r / std::sin(M_PI / n);  // neighbours in a ring touch
  const double z0 = -s.cover + r;              // first ring's centres one radius above the corm top
  const int rings = static_cast<int>(std::floor((s.petiole_top - z0) / (2.0 * r))) + 1;
  const double outer = 2.0 * (ring + r);
  const double wall = std::min(s.petiole_wall, 0.5 * outer);
  const double tube_volume =
      M_PI / 4.0 * (outer * outer - (outer - 2 * wall) * (outer - 2 * wall)) * (2.0 * r * rings);
  const double sphere_sum = rings * n * 4.0 / 3.0 * M_PI * r * r * r;
  const double rho_pet = m.materials[1].density;
  Organ pet{"petiole",
            "petiole",
            tube_volume,
            tube_volume * rho_pet,
            tube_volume * rho_pet,
            tube_volume * rho_pet / sphere_sum,
            kPetioleMoisture};
  m.plant.organs.push_back(pet);
  for (int q = 0; q < rings; ++q)
    for (int j = 0; j < n; ++j) {
      const double phi = 2.0 * M_PI * (j + 0.5 * (q % 2)) / n;
      PlantParticle p;
      p.position = Eigen::Vector3d(ring * std::cos(phi), ring * std::sin(phi), z0 + 2.0 * r * q);
      p.radius = r;
      p.contact_radius = moisture_contact_radius(r, kPetioleMoisture, rho_pet);
      p.density = pet.particle_density;
      p.material = 1;
      p.organ = 1;
      m.plant.particles.push_back(p);
    }
}

// Bonds where contact radii overlap, each pair with a petiole particle once (the corm's own spheres are
// one clump): petiole_petiole between petiole particles, pseudostem_corm from the corm.
void add_bonds(Model& m, int first_petiole) {
  m.plant.bond_kinds = {{"petiole_petiole", kX1, kX1, kX2, kX2}, {"pseudostem_corm", kX1, kX1, kX2, kX2}};
  const auto& P = m.plant.particles;
  for (int i = 0; i < static_cast<int>(P.size()); ++i)
    for (int j = std::max(i + 1, first_petiole); j < static_cast<int>(P.size()); ++j) {
      if (P[i].clump >= 0 && P[i].clump == P[j].clump) continue;
      const double d = (P[i].position - P[j].position).norm();
      if (d >= P[i].contact_radius + P[j].contact_radius) continue;
      const int kind = P[i].organ == 0 ? 1 : 0;
      m.plant.bonds.push_back({i, j, std::min(P[i].contact_radius, P[j].contact_radius), kind});
    }
}

}  // namespace

Model compact_plant(const CompactPlantSpec& s) {
  check_spec(s);
  Model m;
  m.materials = {{"corm", 1540.0, 5.30e6, 0.25},
                 {"petiole", 1.13e3, 1.67e8, 0.4},
                 paper_soil_material(),
                 paper_steel_material()};
  m.plant.interactions = paper_interactions();
  m.provenance.command = "compact_plant";
  m.provenance.source_file = "(built in code: pull/compact_plant.cpp)";
  add_corm(m, s);
  const int first_petiole = static_cast<int>(m.plant.particles.size());
  add_petiole(m, s);
  add_bonds(m, first_petiole);
  return m;
}

}  // namespace plantdem::pull
