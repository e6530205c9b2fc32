#pragma once
// A closed-form stand-in for the pull simulation, for the diagnosis tests: force curves built from
// named shapes whose sizes follow the model parameters X1 and X3 and the effects' parameters, so a
// hidden effect, a parameter change and pure noise have known answers without running the engine.
//
// F_L(u) for plate rise u = v (t - t0):
//   weight 4 N (1 - e^{-u/2 mm}); corm-soil anchorage 30 N (X3 / 6.65e6) (u/30 mm) e^{1 - u/30 mm};
//   petiole 10 N (X1 / 8.15e9) (1 - e^{-u/10 mm}) e^{-u/0.2 m}, relaxed by petiole_viscoelasticity;
//   viscous_drag c v over the extraction (u < 120 mm); root_anchorage N 10 N (u/L) e^{-((u/L)/s)^k};
//   capillary_cohesion 100 N S e^{-u/10 mm}; velocity_friction -(0.6135 - mu_k) 20 N;
//   measurement_chain: a first-order low-pass at its cut-off. F_C: 300 N reached over 0.1 s.
// Linear in X1, X3, c, N and S, so the probe amplitude maps exactly onto those parameters.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "analysis/compare.hpp"
#include "diagnosis/candidates.hpp"
#include "effects/effect_table.hpp"

namespace plantdem::diagnosis::testing {

inline const std::vector<pull::ModelParam>& fake_params() {
  static const std::vector<pull::ModelParam> p = {
      {"X1", "N/m^3", 1e8, 1e11, "petiole bond stiffness", false},
      {"X3", "N/m^3", 1e5, 1e8, "corm-soil bond stiffness", false},
  };
  return p;
}
inline std::map<std::string, double> fake_values() { return {{"X1", 8.15e9}, {"X3", 6.65e6}}; }

inline double effect_value(const pull::Variant& v, const std::string& eff, const std::string& prm, bool* on) {
  for (const auto& e : v.effects)
    if (e.name == eff) {
      *on = true;
      if (auto it = e.params.find(prm); it != e.params.end()) return it->second;
      return effects::find_param(effects::find_effect(eff), prm).default_value;
    }
  *on = false;
  return 0.0;
}

/// Two bumps of the breakout (at 30 and 70 mm of rise) whose sizes, within +-2 N, depend on the bed's
/// realisation: what another bed does to a pull, in the closed form (seed 0 is the model's own bed, 1).
inline double bed_term(std::uint64_t seed, double u) {
  std::uint64_t z = (seed == 0 ? 1 : seed) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const double b1 = 4.0 * (static_cast<double>(z & 0xFFFF) / 65535.0 - 0.5);
  const double b2 = 4.0 * (static_cast<double>((z >> 16) & 0xFFFF) / 65535.0 - 0.5);
  return b1 * std::exp(-std::pow((u - 0.03) / 0.01, 2)) + b2 * std::exp(-std::pow((u - 0.07) / 0.015, 2));
}

/// The closed form; `beds`: with the bed's realisation term (bed_term) of v.bed_seed; `fibre_draws`: the
/// roots as a bundle of fibres, each carrying 10 N x its strain until its own Weibull breaking strain
/// drawn from the bed's seed (the engine too draws each fibre's strain from the bed's seed), whose mean
/// over draws is the smooth form.
inline analysis::Recording fake_run(const pull::Variant& v, const analysis::PullCondition& c, bool beds = false,
                                    bool fibre_draws = false) {
  const auto vals = fake_values();
  auto param = [&](const char* n) { return v.params.count(n) ? v.params.at(n) : vals.at(n); };
  const double x1 = param("X1") / 8.15e9, x3 = param("X3") / 6.65e6;
  bool drag, roots, cap, visco, fric, chain;
  const double c_drag = effect_value(v, "viscous_drag", "coefficient", &drag);
  const double n_fib = effect_value(v, "root_anchorage", "fibres", &roots);
  const double len = effect_value(v, "root_anchorage", "length", &roots);
  const double shape = effect_value(v, "root_anchorage", "strain_shape", &roots);
  const double scale = effect_value(v, "root_anchorage", "strain_scale", &roots);
  const double sat = effect_value(v, "capillary_cohesion", "saturation", &cap);
  const double ratio = effect_value(v, "petiole_viscoelasticity", "relaxed_ratio", &visco);
  const double tau = effect_value(v, "petiole_viscoelasticity", "relaxation_time", &visco);
  const double mu_k = effect_value(v, "velocity_friction", "kinetic_friction", &fric);
  const double cutoff = effect_value(v, "measurement_chain", "cutoff", &chain);
  analysis::Recording r;
  r.source = "fake " + c.label(false);
  r.condition = c;
  const double dt = 1e-3, t0 = 0.2, t_end = 0.2 + 0.2 / c.pull_speed + 0.2;
  std::vector<double> fl, fc;
  double y = 0.0;
  for (double t = 0.0; t <= t_end + 1e-12; t += dt) {
    const double u = std::max(0.0, c.pull_speed * (t - t0));
    double f = 4.0 * (1 - std::exp(-u / 0.002)) + 30.0 * x3 * (u / 0.03) * std::exp(1 - u / 0.03);
    double pet = 10.0 * x1 * (1 - std::exp(-u / 0.01)) * std::exp(-u / 0.2);
    if (visco && t > t0) pet *= ratio + (1 - ratio) * std::exp(-(t - t0) / tau);
    f += pet;
    const double on = 1 - std::exp(-u / 0.003);
    if (drag) f += c_drag * c.pull_speed * on / (1 + std::exp((u - 0.12) / 0.005));
    if (roots) {
      const double x = u / len;
      if (fibre_draws) {
        // Weibull by its inverse CDF from the generator's raw bits: the same draws on every standard library.
        std::mt19937_64 rng(v.bed_seed == 0 ? 1 : v.bed_seed);
        for (int i = 0; i < static_cast<int>(std::lround(n_fib)); ++i) {
          const double p = static_cast<double>(rng() >> 11) * 0x1.0p-53;
          if (x < scale * std::pow(-std::log1p(-p), 1.0 / shape)) f += 10.0 * x;
        }
      } else {
        f += n_fib * 10.0 * x * std::exp(-std::pow(x / scale, shape));
      }
    }
    if (cap) f += 100.0 * sat * on * std::exp(-u / 0.01);
    if (fric) f -= (0.6135 - mu_k) * 20.0 * on;
    if (beds) f += bed_term(v.bed_seed, u);
    if (chain) {
      y += (1 - std::exp(-2 * std::numbers::pi * cutoff * dt)) * (f - y);
      f = y;
    }
    r.t.push_back(t);
    fl.push_back(f);
    fc.push_back(300.0 * std::min(1.0, t / 0.1));
  }
  r.channels["F_L"] = fl;
  r.channels["F_C"] = fc;
  r.units = {{"time", "s"}, {"F_L", "N"}, {"F_C", "N"}};
  return r;
}

/// The closed form as the loop's curve model; counts the simulations in `calls` where given.
class FakeSimulator : public analysis::CurveModel {
 public:
  explicit FakeSimulator(int* calls, bool beds = false, bool fibre_draws = false)
      : calls_(calls), beds_(beds), fibre_draws_(fibre_draws) {}
  std::vector<analysis::Recording> run(const std::vector<Job>& req) const override {
    std::vector<analysis::Recording> out;
    for (const auto& q : req)
      out.push_back(fake_run(pull::Variant{q.effects, q.params, q.bed_seed}, q.condition, beds_, fibre_draws_));
    if (calls_) *calls_ += static_cast<int>(req.size());
    return out;
  }

 private:
  int* calls_;
  bool beds_, fibre_draws_;
};

inline FakeSimulator fake_simulator(int* calls = nullptr) { return FakeSimulator(calls); }
/// The closed form with a bed term: every bed realisation pulls a little differently (bed_term).
inline FakeSimulator fake_simulator_with_beds(int* calls = nullptr) { return FakeSimulator(calls, true); }
/// The closed form with the bed term and the roots' strains drawn from the bed (fake_run's fibre_draws).
inline FakeSimulator fake_simulator_with_fibre_draws(int* calls = nullptr) { return FakeSimulator(calls, true, true); }

/// A bench curve of the truth: 1 kHz, time shift, zero offset and Gaussian noise (seeded).
inline analysis::Recording bench_curve(const pull::Variant& truth, double speed, double noise, unsigned seed,
                                       double shift = 0.0123, double offset = 0.7, bool beds = false,
                                       bool fibre_draws = false) {
  analysis::PullCondition c;
  c.pull_speed = speed;
  const auto sim = fake_run(truth, c, beds, fibre_draws);
  analysis::Recording m;
  m.source = "bench_" + std::to_string(speed) + "_" + std::to_string(seed) + ".csv";
  m.condition = c;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  std::vector<double> tm;
  for (double t = 0.0; t <= sim.t.back() + shift; t += 1e-3) tm.push_back(t);
  std::vector<double> ts = tm;
  for (auto& t : ts) t -= shift;
  for (const char* q : {"F_L", "F_C"}) {
    auto y = analysis::resample(sim.series(q), ts);
    for (auto& v : y) v += offset + g(rng);
    m.channels[q] = y;
  }
  m.t = tm;
  m.units = {{"time", "s"}, {"F_L", "N"}, {"F_C", "N"}};
  return m;
}

}  // namespace plantdem::diagnosis::testing
