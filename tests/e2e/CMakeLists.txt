plantdem_add_test(NAME test_sample_scans LABELS e2e SOURCES test_sample_scans.cpp LIBS plantdem_tools)
plantdem_add_test(NAME test_mesh_to_model_cli LABELS e2e SOURCES test_mesh_to_model_cli.cpp LIBS plantdem_tools)
add_dependencies(test_mesh_to_model_cli plantdem)
plantdem_add_test(NAME test_compare_cli LABELS e2e SOURCES test_compare_cli.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_compare_cli plantdem)
plantdem_add_test(NAME test_build_cli LABELS e2e SOURCES test_build_cli.cpp LIBS plantdem_io)
add_dependencies(test_build_cli plantdem)
# The pull's bad --speed lists refused before anything runs (no bed settled).
plantdem_add_test(NAME test_pull_speeds_cli LABELS e2e SOURCES test_pull_speeds_cli.cpp LIBS plantdem_pull plantdem_io)
add_dependencies(test_pull_speeds_cli plantdem)
# Pull experiment: the quick configuration end to end; one settled bed shared by the tests.
plantdem_add_test(NAME test_pull_quick LABELS e2e slow SOURCES test_pull_quick.cpp LIBS plantdem_pull plantdem_analysis
  TIMEOUT 1800)
target_compile_definitions(test_pull_quick PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
# The levers of a faster pull (active zone, bond substeps) against the spread of two beds, on the quick
# trough (about five minutes of one core).
plantdem_add_test(NAME test_pull_levers LABELS e2e slow SOURCES test_pull_levers.cpp LIBS plantdem_pull
  TIMEOUT 1800)
target_compile_definitions(test_pull_levers PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
plantdem_add_test(NAME test_pull_cli LABELS e2e slow SOURCES test_pull_cli.cpp
  LIBS plantdem_pull plantdem_io nlohmann_json::nlohmann_json TIMEOUT 1800)
target_compile_definitions(test_pull_cli PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
add_dependencies(test_pull_cli plantdem)
# The README's pipeline on the quick configuration: `plantdem build models/taro-quick.toml`, `plantdem pull --quick`.
plantdem_add_test(NAME test_pull_built_plant LABELS e2e slow SOURCES test_pull_built_plant.cpp
  LIBS nlohmann_json::nlohmann_json TIMEOUT 1800)
target_compile_definitions(test_pull_built_plant PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
add_dependencies(test_pull_built_plant plantdem)
# Virtual three-point bending and the bond calibration.
plantdem_add_test(NAME test_bend_cli LABELS e2e SOURCES test_bend_cli.cpp LIBS plantdem_io nlohmann_json::nlohmann_json)
add_dependencies(test_bend_cli plantdem)
# Pull-out force cross-check against LIGGGHTS; skips the comparison without `liggghts`.
plantdem_add_test(NAME test_pull_liggghts LABELS e2e SOURCES test_pull_liggghts.cpp LIBS plantdem_crosscheck TIMEOUT 900)
target_compile_definitions(test_pull_liggghts PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
# Effects library: `plantdem effects --json` lists every effect of the table.
plantdem_add_test(NAME test_effects_cli LABELS e2e SOURCES test_effects_cli.cpp LIBS plantdem_effects)
add_dependencies(test_effects_cli plantdem)
# Effects in the quick pull: root anchorage raises the peak; the measurement chain filters only.
plantdem_add_test(NAME test_pull_effects LABELS e2e slow SOURCES test_pull_effects.cpp LIBS plantdem_pull TIMEOUT 1800)
target_compile_definitions(test_pull_effects PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
# Pull run file: run.h5 snapshots with organs and the run.xdmf sidecar.
plantdem_add_test(NAME test_pull_snapshots LABELS e2e slow SOURCES test_pull_snapshots.cpp
  LIBS plantdem_pull plantdem_io HDF5::HDF5 TIMEOUT 1800)
target_compile_definitions(test_pull_snapshots PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
# Calibration plans end to end on the closed-form surrogate: resume, MPI farm = serial, bad plans.
plantdem_add_test(NAME test_calibrate_cli LABELS e2e SOURCES test_calibrate_cli.cpp
  LIBS plantdem_calibration_core nlohmann_json::nlohmann_json)
add_dependencies(test_calibrate_cli plantdem)
# Known answers of a calibration on the DEM pull: BOBYQA on synthetic bench curves of the compact plant (slow).
plantdem_add_test(NAME test_calibrate_pull LABELS e2e slow SOURCES test_calibrate_pull.cpp LIBS plantdem_calibration
  TIMEOUT 3600)
target_compile_definitions(test_calibrate_pull PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
# Synthetic bench data with a hidden effect: bad input refused before anything runs, and the
# bench CSVs end to end (noise, offset, shift, seed) on one quick truth pull.
plantdem_add_test(NAME test_synth_bench_errors LABELS e2e SOURCES test_synth_bench_errors.cpp LIBS plantdem_pull)
add_dependencies(test_synth_bench_errors plantdem)
plantdem_add_test(NAME test_synth_bench_cli LABELS e2e slow SOURCES test_synth_bench_cli.cpp
  LIBS plantdem_pull plantdem_analysis TIMEOUT 1800)
target_compile_definitions(test_synth_bench_cli PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
add_dependencies(test_synth_bench_cli plantdem)
# Diagnose, add-effect and history: bad input before any pull; the ledger printed and plotted.
plantdem_add_test(NAME test_diagnose_cli LABELS e2e SOURCES test_diagnose_cli.cpp
  LIBS plantdem_diagnosis plantdem_pull plantdem_io nlohmann_json::nlohmann_json)
add_dependencies(test_diagnose_cli plantdem)
# Data with a hidden effect: synth-bench, diagnose and add-effect end to end on the quick
# configuration; one pull cache shared by every case.
plantdem_add_test(NAME test_hidden_effect LABELS e2e slow SOURCES test_hidden_effect.cpp
  LIBS plantdem_pull plantdem_io nlohmann_json::nlohmann_json TIMEOUT 7200)
target_compile_definitions(test_hidden_effect PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds"
  PLANTDEM_TEST_PULL_CACHE="${CMAKE_BINARY_DIR}/test-pulls")
add_dependencies(test_hidden_effect plantdem)
# The same loop against a bench that is not the model: truths on other bed realisations, strengths far
# from the probes, two effects, terms outside the library, drift and hum (docs/diagnose.md).
plantdem_add_test(NAME test_hidden_effect_other_bed LABELS e2e slow SOURCES test_hidden_effect_other_bed.cpp
  LIBS plantdem_pull plantdem_io nlohmann_json::nlohmann_json TIMEOUT 14400)
target_compile_definitions(test_hidden_effect_other_bed PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds"
  PLANTDEM_TEST_PULL_CACHE="${CMAKE_BINARY_DIR}/test-pulls")
add_dependencies(test_hidden_effect_other_bed plantdem)
# Damaged scans from ../shared/data/bad-inputs: one line and exit 2 or 3 each, never a signal or a hang.
plantdem_add_test(NAME test_bad_inputs LABELS e2e SOURCES test_bad_inputs.cpp)
add_dependencies(test_bad_inputs plantdem)
# Command-line failures as one line and exit 2; unknown verbs named with the list of verbs.
plantdem_add_test(NAME test_cli_errors LABELS e2e SOURCES test_cli_errors.cpp)
add_dependencies(test_cli_errors plantdem)
# Every verb refuses, before any work, an output that is one of its inputs (or another output, or
# unwritable), leaving the input byte for byte; no simulation runs.
plantdem_add_test(NAME test_outputs_cli LABELS e2e SOURCES test_outputs_cli.cpp
  LIBS plantdem_diagnosis plantdem_pull plantdem_io)
add_dependencies(test_outputs_cli plantdem)
# Numeric options out of range or not finite: one line naming the option, the value and the range.
plantdem_add_test(NAME test_numeric_options_cli LABELS e2e SOURCES test_numeric_options_cli.cpp LIBS plantdem_pull plantdem_io)
add_dependencies(test_numeric_options_cli plantdem)
# The quick configuration against the paper's trough on the compact plant (docs/validation.md, section 2).
plantdem_add_test(NAME test_quick_stands_for_paper LABELS e2e slow SOURCES test_quick_stands_for_paper.cpp
  LIBS plantdem_pull plantdem_analysis TIMEOUT 3600)
target_compile_definitions(test_quick_stands_for_paper PRIVATE PLANTDEM_TEST_BED_CACHE="${CMAKE_BINARY_DIR}/test-beds")
