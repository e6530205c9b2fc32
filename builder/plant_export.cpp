// CSV and LIGGGHTS exports of an assembled plant (see plant_export.hpp). Written atomically.
#include "builder/plant_export.hpp"

#include <algorithm>
#include <sstream>

#include "builder/plant_physics.hpp"
#include "solver/atomic_file.hpp"
#include "support/format.hpp"

namespace plantdem::builder {

namespace {
// %.9e: sub-micrometre precision on metre-scale coordinates, as in the sphere exports.
std::string f(double v) { return support::format_number("%.9e", v); }
}  // namespace

void write_particles_csv(const std::filesystem::path& file, const Model& m) {
  std::ostringstream o;
  o << "index,x_m,y_m,z_m,radius_m,contact_radius_m,density_kg_m3,mass_kg,material,organ,clump\n";
  const auto& p = m.plant;
  for (std::size_t k = 0; k < p.particles.size(); ++k) {
    const auto& q = p.particles[k];
    o << k << ',' << f(q.position.x()) << ',' << f(q.position.y()) << ',' << f(q.position.z()) << ',' << f(q.radius)
      << ',' << f(q.contact_radius) << ',' << f(q.density) << ',' << f(q.density * sphere_volume(q.radius)) << ','
      << m.materials.at(static_cast<std::size_t>(q.material)).name << ','
      << p.organs.at(static_cast<std::size_t>(q.organ)).name << ',' << q.clump << '\n';
  }
  write_text_atomically(file, o.str());
}

void write_bonds_csv(const std::filesystem::path& file, const Model& m) {
  std::ostringstream o;
  o << "index,i,j,radius_m,kind,normal_stiffness_n_m3,shear_stiffness_n_m3,normal_strength_pa,shear_strength_pa\n";
  const auto& p = m.plant;
  for (std::size_t k = 0; k < p.bonds.size(); ++k) {
    const auto& b = p.bonds[k];
    const auto& kind = p.bond_kinds.at(static_cast<std::size_t>(b.kind));
    o << k << ',' << b.i << ',' << b.j << ',' << f(b.radius) << ',' << kind.name << ',' << f(kind.normal_stiffness) << ','
      << f(kind.shear_stiffness) << ',' << f(kind.normal_strength) << ',' << f(kind.shear_strength) << '\n';
  }
  write_text_atomically(file, o.str());
}

void write_liggghts_data(const std::filesystem::path& file, const Model& m) {
  const auto& p = m.plant;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& q : p.particles) {
    lo = lo.cwiseMin(q.position - Eigen::Vector3d::Constant(q.radius));
    hi = hi.cwiseMax(q.position + Eigen::Vector3d::Constant(q.radius));
  }
  if (p.particles.empty()) lo = hi = Eigen::Vector3d::Zero();
  std::ostringstream o;
  o << "LIGGGHTS data file from plantdem: plant spheres (SI); atom type = material:";
  for (std::size_t k = 0; k < m.materials.size(); ++k) o << ' ' << k + 1 << '=' << m.materials[k].name;
  o << "\n\n" << p.particles.size() << " atoms\n" << m.materials.size() << " atom types\n\n";
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) o << f(lo[a]) << ' ' << f(hi[a]) << ' ' << axes[a] << "lo " << axes[a] << "hi\n";
  o << "\nAtoms # sphere: id type diameter density x y z\n\n";
  for (std::size_t k = 0; k < p.particles.size(); ++k) {
    const auto& q = p.particles[k];
    o << k + 1 << ' ' << q.material + 1 << ' ' << f(2.0 * q.radius) << ' ' << f(q.density) << ' ' << f(q.position.x())
      << ' ' << f(q.position.y()) << ' ' << f(q.position.z()) << '\n';
  }
  write_text_atomically(file, o.str());
}

}  // namespace plantdem::builder
