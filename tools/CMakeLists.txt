# The plantdem command: one executable, one file per verb, plus the synthetic-data generators.
add_library(plantdem_tools
  synth_scan.cpp
  cmd_mesh_to_model.cpp
  cmd_synth_scan.cpp
  cmd_calibrate.cpp
  cmd_modulus.cpp
)
target_link_libraries(plantdem_tools
  PUBLIC plantdem_builder plantdem_io plantdem_analysis CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE plantdem_warnings)

add_executable(plantdem main.cpp)
target_link_libraries(plantdem PRIVATE plantdem_tools plantdem_warnings)
