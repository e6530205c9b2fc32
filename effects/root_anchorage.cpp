#include "effects/root_anchorage.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "solver/error.hpp"

namespace plantdem::effects {

namespace {

void check(const RootAnchorageParams& p) {
  auto bad = [](const char* field, const std::string& fix) {
    throw InputError(std::string("root_anchorage.") + field, "must be positive and finite", fix);
  };
  if (p.fibres < 1) bad("fibres", "give at least one root");
  if (!(p.modulus > 0) || !std::isfinite(p.modulus)) bad("modulus", "give the root Young's modulus in Pa");
  if (!(p.diameter > 0) || !std::isfinite(p.diameter)) bad("diameter", "give the root diameter in m");
  if (!(p.length > 0) || !std::isfinite(p.length)) bad("length", "give the free root length in m");
  if (!(p.strain_shape > 0) || !std::isfinite(p.strain_shape)) bad("strain_shape", "give the Weibull shape");
  if (!(p.strain_scale > 0) || !std::isfinite(p.strain_scale)) bad("strain_scale", "give the Weibull scale");
}

}  // namespace

double root_stiffness(const RootAnchorageParams& p) {
  check(p);
  return p.modulus * std::numbers::pi * p.diameter * p.diameter / (4.0 * p.length);
}

FibreBundle make_fibre_bundle(const RootAnchorageParams& p, std::uint64_t seed) {
  FibreBundle b;
  b.stiffness = root_stiffness(p);
  std::mt19937_64 rng(seed);
  const auto n = static_cast<std::size_t>(p.fibres);
  b.breaking_extension.resize(n);
  b.broken.assign(n, 0);
  for (auto& x : b.breaking_extension) {
    // u in (0, 1): 53 random bits, offset by half a step so neither end is reached.
    const double u = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
    const double strain = p.strain_scale * std::pow(-std::log1p(-u), 1.0 / p.strain_shape);
    x = strain * p.length;
  }
  return b;
}

BundleResponse stretch(FibreBundle& bundle, double extension) {
  BundleResponse r;
  const double x = extension > 0.0 ? extension : 0.0;
  for (std::size_t i = 0; i < bundle.broken.size(); ++i) {
    if (bundle.broken[i]) continue;
    if (x >= bundle.breaking_extension[i]) {
      bundle.broken[i] = 1;
      r.breaking.push_back(i);
      continue;
    }
    ++r.intact;
  }
  r.force = bundle.stiffness * x * static_cast<double>(r.intact);
  return r;
}

double mean_field_force(const RootAnchorageParams& p, double extension) {
  const double k = root_stiffness(p);
  if (extension <= 0.0) return 0.0;
  const double survive = std::exp(-std::pow(extension / (p.length * p.strain_scale), p.strain_shape));
  return static_cast<double>(p.fibres) * k * extension * survive;
}

double mean_field_peak_extension(const RootAnchorageParams& p) {
  check(p);
  return p.length * p.strain_scale * std::pow(p.strain_shape, -1.0 / p.strain_shape);
}

}  // namespace plantdem::effects
