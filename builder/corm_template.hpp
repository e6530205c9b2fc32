#pragma once
// Corm templates that do not come from a scan: an analytic ellipsoid of three measured dimensions (the
// paper gives the sister corms only as sizes), geometric scaling of any template, and the height of a
// template's sphere envelope on its vertical axis (where the pseudostem sits).
#include <Eigen/Core>
#include <string>

#include "solver/model.hpp"

namespace plantdem::builder {

/// An ellipsoid with axes `dims` (m, length x width x height, height along z) filled with `spheres`
/// spheres on its vertical axis, each the largest inscribed sphere about its centre. Volume,
/// mass and inertia are the ellipsoid's (m/5 (b^2 + c^2), ...); sphere_density corrects the spheres to
/// carry the ellipsoid's mass (paper eq 11).
ClumpTemplate ellipsoid_corm(const std::string& name, const std::string& material, const Eigen::Vector3d& dims,
                             double density, int spheres);

/// The template scaled by `s` in every length: volume and mass go with s^3, inertia with s^5; the
/// corrected sphere density is unchanged.
ClumpTemplate scaled(const ClumpTemplate& t, double s);

/// The template at another bulk density: mass and inertia in proportion, the sphere density corrected.
ClumpTemplate with_density(const ClumpTemplate& t, double density);

/// m, highest point of the union of spheres on the body z axis (x = y = 0); if no sphere crosses the
/// axis, the highest sphere top.
double top_on_axis(const ClumpTemplate& t);

}  // namespace plantdem::builder
