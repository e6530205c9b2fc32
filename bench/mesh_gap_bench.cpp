// Micro-benchmarks of the sphere-geometry gap (ns per query): the box primitive against the same box as a
// 12-triangle mesh, and a tessellated plate of ~1000 triangles, for query points near the surface as
// the force loop sees them. Synthetic geometry.
#include <benchmark/benchmark.h>

#include "solver/geometry.hpp"

using namespace plantdem::dem;

namespace {

Geometry box_primitive() {
  Geometry g;
  g.def.kind = GeometryKind::box;
  g.def.half_extents = Vec3(0.01, 0.01, 0.001);
  return g;
}

/// n x n cells of a 2 cm x 2 cm plate 2 mm thick: top and bottom tessellated, sides as two triangles.
Geometry mesh_plate(int n) {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  const double a = 0.01, h = 0.001;
  for (int s = 0; s < 2; ++s) {
    const double z = s ? h : -h;
    const int base = static_cast<int>(v.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) v.push_back(Vec3(-a + 2 * a * i / n, -a + 2 * a * j / n, z));
    auto id = [&](int i, int j) { return base + j * (n + 1) + i; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        std::array<int, 3> t1{id(i, j), id(i + 1, j), id(i + 1, j + 1)}, t2{id(i, j), id(i + 1, j + 1), id(i, j + 1)};
        if (!s) {
          std::swap(t1[1], t1[2]);
          std::swap(t2[1], t2[2]);
        }
        t.push_back(t1);
        t.push_back(t2);
      }
  }
  // Side walls as strips along the boundary (keeps the mesh closed).
  const int top = (n + 1) * (n + 1);
  auto ring = [&](int k) {  // boundary vertex k of the bottom grid, counter-clockwise
    if (k < n) return k;
    if (k < 2 * n) return (k - n) * (n + 1) + n;
    if (k < 3 * n) return n * (n + 1) + (3 * n - k);
    return (4 * n - k) * (n + 1);
  };
  for (int k = 0; k < 4 * n; ++k) {
    const int b0 = ring(k), b1 = ring((k + 1) % (4 * n));
    t.push_back({b0, b1, b1 + top});
    t.push_back({b0, b1 + top, b0 + top});
  }
  Geometry g;
  g.def.kind = GeometryKind::mesh;
  g.def.mesh = std::make_shared<const TriangleMesh>(TriangleMesh::build(v, t, "bench", [](int) { return std::string("bench"); }));
  return g;
}

void run(benchmark::State& state, const Geometry& g) {
  // Points 0.5 mm under the plate, sweeping across it (a bed of spheres pressed by the plate).
  Vec3 x(-0.012, -0.009, -0.0015);
  double sum = 0.0;
  for (auto _ : state) {
    const WallGap gap = wall_gap(g, x);
    sum += gap.distance;
    x.x() += 1.37e-5;
    if (x.x() > 0.012) x.x() -= 0.024, x.y() += 3.1e-4;
    if (x.y() > 0.009) x.y() -= 0.018;
    benchmark::DoNotOptimize(sum);
  }
}

}  // namespace

static void BM_GapBoxPrimitive(benchmark::State& state) { run(state, box_primitive()); }
BENCHMARK(BM_GapBoxPrimitive);

static void BM_GapMesh(benchmark::State& state) {
  const Geometry g = mesh_plate(static_cast<int>(state.range(0)));
  state.counters["triangles"] = static_cast<double>(g.def.mesh->triangles().size());
  state.counters["closed"] = g.def.mesh->closed() ? 1 : 0;
  run(state, g);
}
BENCHMARK(BM_GapMesh)->Arg(1)->Arg(4)->Arg(15);
