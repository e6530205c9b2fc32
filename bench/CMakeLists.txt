# Benchmarks: wall time and memory, never asserted in tests.
# plantdem_trough_bench: the peer benchmark's soil trough (bench/solver_vs_liggghts.sh).
add_executable(plantdem_trough_bench trough_bench.cpp)
target_link_libraries(plantdem_trough_bench PRIVATE plantdem_scenario OpenMP::OpenMP_CXX plantdem_warnings)

# Google Benchmark micro-benchmarks of the contact kernels.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(plantdem_kernel_bench kernel_bench.cpp)
  target_link_libraries(plantdem_kernel_bench PRIVATE plantdem_solver benchmark::benchmark_main plantdem_warnings)
  # The sphere-geometry gap: box primitive against triangle meshes of 12 to ~1000 triangles.
  add_executable(plantdem_mesh_gap_bench mesh_gap_bench.cpp)
  target_link_libraries(plantdem_mesh_gap_bench PRIVATE plantdem_solver benchmark::benchmark_main plantdem_warnings)
endif()

# plantdem_pull_quick: the quick-configuration pull of the compact test plant, timed.
add_executable(plantdem_pull_quick pull_quick.cpp)
target_link_libraries(plantdem_pull_quick PRIVATE plantdem_pull plantdem_warnings)

# bench_mesh_to_model: the geometry stage on a 200k-triangle synthetic scan, per-stage time and memory.
add_executable(bench_mesh_to_model bench_mesh_to_model.cpp)
target_link_libraries(bench_mesh_to_model PRIVATE plantdem_tools plantdem_warnings)

# plantdem_pull_vs_liggghts: the pull-out force cross-check against LIGGGHTS (bench/pull_vs_liggghts.sh).
add_executable(plantdem_pull_vs_liggghts pull_vs_liggghts.cpp)
target_link_libraries(plantdem_pull_vs_liggghts PRIVATE plantdem_crosscheck plantdem_scenario plantdem_warnings)

# plantdem_surrogate_curves: bench CSVs of the calibration's closed-form surrogate (bench/calibrate_methods.sh).
add_executable(plantdem_surrogate_curves surrogate_curves.cpp)
target_link_libraries(plantdem_surrogate_curves PRIVATE plantdem_calibration_core plantdem_warnings)
