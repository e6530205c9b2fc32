#include "solver/io/sphere_export.hpp"

#include <sstream>

#include "solver/atomic_file.hpp"
#include "support/format.hpp"

namespace plantdem::io {

namespace {
// %.9e keeps sub-micrometre precision for metre-scale coordinates, well below any scan's resolution.
std::string fmt(double v) { return support::format_number("%.9e", v); }
}  // namespace

void write_liggghts_multisphere(const std::filesystem::path& file, const ClumpTemplate& t) {
  std::ostringstream s;
  s << "# LIGGGHTS multisphere template '" << t.name << "': x y z r (m, body frame, origin at the "
    << "centre of mass); " << t.spheres.size() << " spheres, mass " << fmt(t.mass) << " kg\n";
  for (const auto& sp : t.spheres)
    s << fmt(sp.center.x()) << ' ' << fmt(sp.center.y()) << ' ' << fmt(sp.center.z()) << ' '
      << fmt(sp.radius) << '\n';
  write_text_atomically(file, s.str());
}

void write_sphere_csv(const std::filesystem::path& file, const ClumpTemplate& t) {
  std::ostringstream s;
  s << "x_m,y_m,z_m,r_m\n";
  for (const auto& sp : t.spheres)
    s << fmt(sp.center.x()) << ',' << fmt(sp.center.y()) << ',' << fmt(sp.center.z()) << ','
      << fmt(sp.radius) << '\n';
  write_text_atomically(file, s.str());
}

}  // namespace plantdem::io
