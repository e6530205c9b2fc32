# The plantdem command: one executable, one file per verb. The libraries the verbs call live in their
# own folders (synthetic/ for the synthetic scans, analysis/ for the compare report).
add_library(plantdem_tools
  cmd_mesh_to_model.cpp
  cmd_synth_scan.cpp
  cmd_run.cpp
  cmd_calibrate.cpp
  cmd_modulus.cpp
  cmd_build.cpp
  cmd_bend.cpp
  cmd_library.cpp
  plant_job.cpp
  cmd_compare.cpp
  cmd_pull.cpp
  sim_options.cpp
  cmd_effects.cpp
  cmd_synth_bench.cpp
  cmd_diagnose.cpp
  cmd_add_effect.cpp
  cmd_history.cpp
)
target_link_libraries(plantdem_tools
  PUBLIC plantdem_builder plantdem_io plantdem_scenario plantdem_pull plantdem_analysis plantdem_synthetic
         CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE plantdem_warnings)
# Plant builder and model library; the library verb shares its models between MPI ranks (the task farm,
# one rank when MPI is not found).
target_link_libraries(plantdem_tools PUBLIC plantdem_plant plantdem_bend PRIVATE plantdem_support_mpi)
# The effects table.
target_link_libraries(plantdem_tools PUBLIC plantdem_effects)
# Diagnosis, add-effect and the error ledger.
target_link_libraries(plantdem_tools PUBLIC plantdem_diagnosis)
# Calibration plans, methods and the MPI farm.
target_link_libraries(plantdem_tools PUBLIC plantdem_calibration)

add_executable(plantdem main.cpp)
target_link_libraries(plantdem PRIVATE plantdem_tools plantdem_warnings)
