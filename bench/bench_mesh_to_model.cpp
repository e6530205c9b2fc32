// Benchmark of the geometry stage on a 200k-triangle synthetic corm scan (SYNTHETIC DATA, made by
// synthetic/synth_scan): wall time and peak resident memory per stage, printed as a table.
// Target: under 15 s and 1 GiB in all on a 2-core machine, so a scan is a model while its user waits.
//   build/release/bench/bench_mesh_to_model [faces=200000] [spheres=58]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "builder/mesh_to_model.hpp"
#include "synthetic/synth_scan.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const long faces = argc > 1 ? std::stol(argv[1]) : 200000;
  const int spheres = argc > 2 ? std::stoi(argv[2]) : 58;

  plantdem::synthetic::SynthScanOptions so;
  // The cube-sphere base mesh has about 3 res^2 faces (synthetic/synth_scan.hpp).
  so.resolution = static_cast<int>(std::lround(std::sqrt(static_cast<double>(faces) / 3.0)));
  const auto scan = plantdem::synthetic::make_synthetic_corm(so);
  const fs::path dir = fs::temp_directory_path() / ("plantdem_bench_m2m_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "corm.stl";
  plantdem::synthetic::write_synthetic_scan(file, scan, so);

  plantdem::builder::MeshToModelOptions opt;
  opt.fill.max_spheres = spheres;
  const auto t0 = std::chrono::steady_clock::now();
  const auto res = plantdem::builder::mesh_to_model(file, opt);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf("mesh-to-model on a synthetic corm scan: %ld triangles in, %zu out, %d spheres asked\n",
              static_cast<long>(scan.mesh.F.rows()), res.report.clean_faces, spheres);
  std::printf("%-14s %10s %16s\n", "stage", "wall_s", "peak_rss_MiB");
  for (const auto& s : res.report.timings) std::printf("%-14s %10.3f %16.1f\n", s.stage.c_str(), s.seconds, s.peak_rss_mib);
  std::printf("%-14s %10.3f %16.1f\n", "total", total, res.report.timings.back().peak_rss_mib);
  std::printf("volume error vs truth: %+.3f %%, coverage %.3f, outside %.4f\n",
              100.0 * (res.report.volume * 1e9 / scan.true_volume_mm3 - 1.0), res.report.fill.coverage,
              res.report.fill.outside_fraction);
  fs::remove_all(dir);
  return 0;
}
