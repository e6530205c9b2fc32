// Micro-benchmarks of the pure contact kernels (ns per call), to see what the force loop costs beyond
// its memory traffic.
#include <benchmark/benchmark.h>

#include "solver/contact/hertz_mindlin.hpp"
#include "solver/contact/jkr.hpp"

using namespace plantdem::dem;

namespace {
PairParams soil() {
  PairParams p;
  p.e_star = 5e7;
  p.g_star = 1.6e7;
  p.beta = damping_beta(0.123);
  p.mu_s = 0.3853;
  p.surface_energy = 1.0;
  set_jkr_constants(p);
  return p;
}
}  // namespace

static void BM_HertzMindlin(benchmark::State& state) {
  const PairParams p = soil();
  ContactGeometry g{1e-5, 2e-3, 3e-4, -0.01};
  Vec3 xi(1e-7, 0, 0);
  const Vec3 vt(1e-3, 2e-4, 0);
  for (auto _ : state) {
    const NormalForce n = hertz_mindlin_normal(p, g);
    const Vec3 ft = mindlin_tangential(p, n.st, g.m_eff, vt, n.load, 5.84e-6, xi);
    benchmark::DoNotOptimize(ft);
    g.overlap += 1e-12;
  }
}
BENCHMARK(BM_HertzMindlin);

static void BM_JkrInversion(benchmark::State& state) {
  const PairParams p = soil();
  double a = 0.0;
  double dn = 1e-6;
  for (auto _ : state) {
    a = jkr_contact_radius(dn, p.surface_energy, p.e_star, 2e-3, a);
    benchmark::DoNotOptimize(a);
    dn += 1e-12;
  }
}
BENCHMARK(BM_JkrInversion);
