#pragma once
// The single dispatch site of the contact laws, so a new law is one case here: given a pair's constants, its
// geometry and its history, returns whether the pair is in contact and the normal and tangential force
// on body i. Sphere-sphere and sphere-wall contacts both come through here.
#include "solver/contact/hertz_mindlin.hpp"
#include "solver/contact/jkr.hpp"

namespace plantdem::dem {

struct ContactForce {
  NormalForce normal;
  Vec3 tangential = Vec3::Zero();  ///< N, on body i
};

/// @param vt tangential relative velocity at the contact point, m/s. @return false when not in contact
/// (history cleared).
[[gnu::always_inline]] inline bool contact_force(const PairParams& p, const ContactGeometry& g, const Vec3& vt, double dt,
                          ContactHistory& h, ContactForce& out) {
  switch (p.law) {
    case ContactLaw::hertz_mindlin:
      if (g.overlap <= 0.0) {
        h = ContactHistory{};
        return false;
      }
      out.normal = hertz_mindlin_normal(p, g);
      h.active = 1;
      break;
    case ContactLaw::hertz_mindlin_jkr:
      if (!jkr_normal(p, g, h, out.normal)) {
        h = ContactHistory{};
        return false;
      }
      break;
  }
  out.tangential = mindlin_tangential_damped(p, out.normal.st, out.normal.damp_t(p), vt, out.normal.load, dt, h.xi);
  return true;
}

}  // namespace plantdem::dem
