// Plant assembly: the closed forms (eq 17 contact radius, eq 11 density correction) against hand-computed
// values, organ masses against volume x density, the tube discretisation, bond formation, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "builder/bonds.hpp"
#include "builder/corm_template.hpp"
#include "builder/petiole_bundle.hpp"
#include "builder/plant.hpp"
#include "builder/plant_physics.hpp"
#include "solver/error.hpp"

using namespace plantdem;
using namespace plantdem::builder;

namespace {

/// The paper's plant with analytic corms (no scan needed): mother + the two measured sister sizes.
PlantRecipe analytic_paper_plant() {
  PlantRecipe r = paper_recipe();
  SisterCorm s1;
  s1.name = "sister_corm_1";
  s1.source.dims = Eigen::Vector3d(32.06e-3, 29.01e-3, 40.85e-3);
  s1.source.spheres = 12;
  s1.azimuth = 200.0 * M_PI / 180.0;
  s1.tilt = 25.0 * M_PI / 180.0;
  s1.height_offset = -0.015;
  SisterCorm s2 = s1;
  s2.name = "sister_corm_2";
  s2.source.dims = Eigen::Vector3d(27.44e-3, 25.62e-3, 31.74e-3);
  s2.azimuth = 320.0 * M_PI / 180.0;
  r.sisters = {s1, s2};
  return r;
}

PlantBuild build(const PlantRecipe& r) { return assemble_plant(r, load_corms(r)); }

}  // namespace

TEST(PlantPhysics, ContactRadiusMatchesHandComputedEq17) {
  // Petiole, r = 2.5 mm, w = 88.34 %, rho = 1130: 2.5 mm * cbrt((1000 + 0.8834 * 1130) / 1000)
  // = 2.5 mm * cbrt(1.998242) = 3.148879 mm (computed by hand to 7 digits: tolerance 1e-9 m).
  EXPECT_NEAR(contact_radius(2.5e-3, 0.8834, 1130.0), 3.148879e-3, 1e-9);
  // Corm, r = 10 mm, w = 75.42 %, rho = 1540: 10 mm * cbrt(2.161468) = 12.929536 mm.
  EXPECT_NEAR(contact_radius(10e-3, 0.7542, 1540.0), 12.929536e-3, 1e-9);
  // Dry material: the film vanishes, R_B = R exactly.
  EXPECT_DOUBLE_EQ(contact_radius(4e-3, 0.0, 1540.0), 4e-3);
}

TEST(PlantPhysics, DensityCorrectionMatchesHandComputedEq11) {
  // V = 1e-4 m^3 of corm (1540 kg/m^3) carried by spheres of 8e-5 m^3: 1e-4 * 1540 / 8e-5 = 1925 kg/m^3.
  EXPECT_NEAR(corrected_density(1e-4, 1540.0, 8e-5), 1925.0, 1e-9);
  // Eq 9 form: k = 10 spheres of R = 5 mm in V = 1e-5 m^3: rho = 3 V rho_i / (4 pi k R^3).
  const double r = 5e-3, v = 1e-5;
  EXPECT_NEAR(corrected_density(v, 1130.0, 10 * sphere_volume(r)), 3 * v * 1130.0 / (4 * M_PI * 10 * r * r * r), 1e-9);
}

TEST(PetioleBundle, TubeVolumeIsTheWallVolumeAndTheSectionHoldsARing) {
  SeededUniform u(7);
  const double d = 0.025, h = 0.005, L = 0.2, r = 0.0025;
  const Bundle b = hollow_tube(Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d::UnitZ(), L, [&](double) { return d; }, h, r, u);
  // Constant section: V = pi/4 (d^2 - (d - 2h)^2) L exactly; Simpson is exact for a constant (1e-12 relative).
  EXPECT_NEAR(b.volume, M_PI / 4 * (d * d - (d - 2 * h) * (d - 2 * h)) * L, 1e-12 * b.volume);
  ASSERT_EQ(b.rings, 41);  // floor(0.2 / 0.005) + 1 rings, one particle diameter apart
  const std::size_t per_ring = b.spheres.size() / static_cast<std::size_t>(b.rings);
  // Several particles across the section: ceil(2 pi 10 mm / 5 mm) = 13 on the mid-wall circle.
  EXPECT_EQ(per_ring, 13u);
  for (const auto& s : b.spheres) {
    const double rho = std::hypot(s.center.x(), s.center.y());
    EXPECT_NEAR(rho, 0.5 * (d - h), 1e-12);  // mid-wall: the sphere spans the 5 mm wall
  }
  // Linear taper 20 -> 30 mm over L: V = integral pi/4 (d^2 - (d-2h)^2) = pi h integral (d - h) ds
  // = pi h L (mean d - h), exact for a linear d.
  SeededUniform u2(7);
  auto taper = [&](double z) { return 0.020 + (z - 0.03) / L * 0.010; };
  const Bundle t = hollow_tube(Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d::UnitZ(), L, taper, h, r, u2);
  EXPECT_NEAR(t.volume, M_PI * h * L * (0.025 - h), 1e-9 * t.volume);
}

TEST(PetioleBundle, BandDiameterInterpolatesBetweenBandCentres) {
  const double bands[4] = {0.020, 0.022, 0.024, 0.026};
  EXPECT_DOUBLE_EQ(band_diameter(bands, 0.0, 1.0), 0.020);    // below the first centre: constant
  EXPECT_NEAR(band_diameter(bands, 0.05, 1.0), 0.021, 1e-15); // halfway between 2.5 and 7.5 cm
  EXPECT_DOUBLE_EQ(band_diameter(bands, 0.40, 1.0), 0.026);   // above the last centre: constant
  EXPECT_NEAR(band_diameter(bands, 0.10, 2.0), 0.021, 1e-15); // scaled plant: band centres scale too
}

TEST(Bonds, FormOnlyWhereContactRadiiOverlapAndNeverInsideAClump) {
  std::vector<PlantParticle> p(5);
  for (int k = 0; k < 3; ++k) p[static_cast<std::size_t>(k)] = {Eigen::Vector3d(0.005 * k, 0, 0), 0.0025, 0.00315, 1000, 0, 0, -1, -1};
  // Two members of one clump, touching each other and particle 2's film.
  p[3] = {Eigen::Vector3d(0.015, 0, 0), 0.0025, 0.00315, 1000, 0, 1, 0, 0};
  p[4] = {Eigen::Vector3d(0.020, 0, 0), 0.0025, 0.00315, 1000, 0, 1, 0, 1};
  const auto f = form_bonds(p, [](int, int) { return 0; });
  // 0-1, 1-2, 2-3 at 5 mm < 6.3 mm; 0-2 at 10 mm apart is not; 3-4 share a clump.
  ASSERT_EQ(f.bonds.size(), 3u);
  EXPECT_EQ(f.bonds[0].i, 0);
  EXPECT_EQ(f.bonds[0].j, 1);
  EXPECT_EQ(f.bonds[2].i, 2);
  EXPECT_EQ(f.bonds[2].j, 3);
  EXPECT_DOUBLE_EQ(f.bonds[0].radius, 0.00315);  // the smaller contact radius
  EXPECT_EQ(f.unbonded_overlaps, 0);
  // A rule that forbids 1-2 leaves them unbonded; they touch but do not overlap, so no overlap counted.
  const auto g = form_bonds(p, [](int i, int j) { return (i == 1 && j == 2) ? -1 : 0; });
  EXPECT_EQ(g.bonds.size(), 2u);
}

TEST(CormTemplate, EllipsoidMassInertiaAndScaling) {
  const Eigen::Vector3d dims(0.06426, 0.06446, 0.08301);
  const ClumpTemplate t = ellipsoid_corm("m", "corm", dims, 1540.0, 9);
  const double v = M_PI / 6 * dims.prod();
  EXPECT_NEAR(t.volume, v, 1e-15);
  EXPECT_NEAR(t.mass, v * 1540.0, 1e-12);
  // The spheres carry the ellipsoid's mass (eq 11), to round-off.
  EXPECT_NEAR(t.sphere_density * t.sphere_volume_sum, t.mass, 1e-12 * t.mass);
  const ClumpTemplate s = scaled(t, 2.0);
  EXPECT_NEAR(s.mass, 8.0 * t.mass, 1e-12 * s.mass);              // s^3
  EXPECT_NEAR(s.inertia(2, 2), 32.0 * t.inertia(2, 2), 1e-12 * s.inertia(2, 2));  // s^5
  EXPECT_DOUBLE_EQ(s.sphere_density, t.sphere_density);
  EXPECT_NEAR(top_on_axis(t), 0.5 * dims.z(), 1e-12);  // the end sphere reaches the pole
}

TEST(Plant, EveryOrganCarriesVolumeTimesDensityWithin0p1Percent) {
  const PlantRecipe r = analytic_paper_plant();
  const PlantBuild b = build(r);
  const auto& P = b.model.plant;
  ASSERT_EQ(P.organs.size(), 1u + 2u + 1u + 3u + 3u);  // mother, 2 sisters, pseudostem, 3 petioles, 3 leaves
  std::vector<double> carried(P.organs.size(), 0.0);
  for (const auto& q : P.particles) carried[static_cast<std::size_t>(q.organ)] += q.density * sphere_volume(q.radius);
  for (std::size_t o = 0; o < P.organs.size(); ++o) {
    const Organ& g = P.organs[o];
    const double rho = b.model.find_material(g.material)->density;
    // The organ's real mass is its volume times the material density (within 0.1 %).
    EXPECT_NEAR(g.mass, g.volume * rho, 1e-3 * g.mass) << g.name;
    // What its particles carry, summed independently from the particle arrays.
    EXPECT_NEAR(carried[o], g.volume * rho, 1e-3 * g.mass) << g.name;
  }
  // Independent check of a volume: the mother is the paper-size ellipsoid, pi/6 l w h.
  EXPECT_NEAR(P.organs[0].volume, M_PI / 6 * 64.26e-3 * 64.46e-3 * 83.01e-3, 1e-12);
  // A leaf's volume is its assumed mass over the petiole density (40 g / 1130 kg/m^3).
  EXPECT_NEAR(P.organs.back().volume, 0.040 / 1130.0, 1e-12);
}

TEST(Plant, BondsOfEveryKindFormOnlyWhereFilmsOverlap) {
  const PlantBuild b = build(analytic_paper_plant());
  const auto& P = b.model.plant;
  for (const auto& [kind, count] : b.report.bonds_by_kind) EXPECT_GT(count, 0) << kind;  // all four kinds present
  for (const auto& bd : P.bonds) {
    const auto& a = P.particles[static_cast<std::size_t>(bd.i)];
    const auto& c = P.particles[static_cast<std::size_t>(bd.j)];
    ASSERT_LT(bd.i, bd.j);
    EXPECT_LT((a.position - c.position).norm(), a.contact_radius + c.contact_radius);
    EXPECT_FALSE(a.clump >= 0 && a.clump == c.clump);
  }
  // Bundles, not chains: each petiole has many more particles than rings (at least 7 per ring at the
  // thinnest petiole, ceil(2 pi 5.5 mm / 5 mm)).
  for (const auto& o : b.report.organs) {
    if (o.kind == "petiole") {
      EXPECT_GT(o.particles, 7 * 40) << o.name;
    }
  }
  // The moisture contact radius of every petiole particle is eq 17's (w = 88.34 %).
  for (const auto& q : P.particles) {
    if (q.clump < 0) {
      EXPECT_NEAR(q.contact_radius, contact_radius(q.radius, 0.8834, 1130.0), 1e-15);
    }
  }
}

TEST(Plant, IdenticalRecipesGiveIdenticalModels) {
  const PlantRecipe r = analytic_paper_plant();
  const PlantBuild a = build(r), b = build(r);
  EXPECT_EQ(a.report.bonds, b.report.bonds);
  EXPECT_EQ(model_fingerprint(a.model), model_fingerprint(b.model));
  // The fingerprint sees the geometry: another seed turns the rings and changes it.
  PlantRecipe other = r;
  other.seed = r.seed + 1;
  EXPECT_NE(model_fingerprint(build(other).model), model_fingerprint(a.model));
}

TEST(Plant, MoreMoistureMeansLargerContactRadiiAndMoreBonds) {
  PlantRecipe dry = paper_recipe(), wet = paper_recipe();
  dry.moisture.petiole = 0.5;
  wet.moisture.petiole = 0.95;
  // Eq 17: the films grow with w, so more neighbour pairs overlap.
  EXPECT_LT(build(dry).report.bonds, build(wet).report.bonds);
}

TEST(Plant, LeafTooSparseToBondIsAnErrorNamingTheLeaf) {
  PlantRecipe r = paper_recipe();
  r.petioles[0].leaf.particles = 2;
  r.petioles[0].leaf.height = r.petioles[0].height + 0.30;  // two particles 30 cm apart cannot bond
  try {
    build(r);
    FAIL() << "a detached leaf was accepted";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("leaf_1"), std::string::npos) << e.what();
  }
}

TEST(Plant, ScaledPlantScalesMassesByTheCube) {
  PlantRecipe r = paper_recipe(), big = paper_recipe();
  big.scale = 1.2;
  const auto a = build(r).report, b = build(big).report;
  EXPECT_EQ(a.particles, b.particles);  // same discretisation, every length scaled
  // Masses go with scale^3 (round-off only: the same particles, scaled).
  EXPECT_NEAR(b.total_mass, 1.728 * a.total_mass, 1e-9 * b.total_mass);
}
