plantdem_add_test(NAME test_sample_scans LABELS e2e SOURCES test_sample_scans.cpp LIBS plantdem_tools)
plantdem_add_test(NAME test_mesh_to_model_cli LABELS e2e SOURCES test_mesh_to_model_cli.cpp LIBS plantdem_tools)
add_dependencies(test_mesh_to_model_cli plantdem)
plantdem_add_test(NAME test_compare_cli LABELS e2e SOURCES test_compare_cli.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_compare_cli plantdem)
plantdem_add_test(NAME test_build_cli LABELS e2e SOURCES test_build_cli.cpp LIBS plantdem_io)
add_dependencies(test_build_cli plantdem)
# Pull experiment (issue 5): the quick configuration end to end; one settled bed shared by the tests.
plantdem_add_test(NAME test_pull_quick LABELS e2e slow SOURCES test_pull_quick.cpp LIBS plantdem_pull plantdem_analysis
  TIMEOUT 1800)
target_compile_definitions(test_pull_quick PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
plantdem_add_test(NAME test_pull_cli LABELS e2e slow SOURCES test_pull_cli.cpp
  LIBS plantdem_pull plantdem_io nlohmann_json::nlohmann_json TIMEOUT 1800)
target_compile_definitions(test_pull_cli PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
add_dependencies(test_pull_cli plantdem)
# Virtual three-point bending and the bond calibration (issue 4).
plantdem_add_test(NAME test_bend_cli LABELS e2e SOURCES test_bend_cli.cpp LIBS plantdem_io nlohmann_json::nlohmann_json)
add_dependencies(test_bend_cli plantdem)
# Pull-out force cross-check against LIGGGHTS (issue 5); skips the comparison without `liggghts`.
plantdem_add_test(NAME test_pull_liggghts LABELS e2e SOURCES test_pull_liggghts.cpp LIBS plantdem_crosscheck TIMEOUT 900)
target_compile_definitions(test_pull_liggghts PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
# Effects library (issue 6): `plantdem effects --json` lists every effect of the table.
plantdem_add_test(NAME test_effects_cli LABELS e2e SOURCES test_effects_cli.cpp LIBS plantdem_effects)
add_dependencies(test_effects_cli plantdem)
# Pull run file (issue 5 "Output"): run.h5 snapshots with organs and the run.xdmf sidecar.
plantdem_add_test(NAME test_pull_snapshots LABELS e2e slow SOURCES test_pull_snapshots.cpp
  LIBS plantdem_pull plantdem_io HDF5::HDF5 TIMEOUT 1800)
target_compile_definitions(test_pull_snapshots PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
