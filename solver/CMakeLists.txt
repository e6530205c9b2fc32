# The DEM engine core and the model as plain structs: Eigen, OpenMP and the standard library only.
add_library(plantdem_solver
  atomic_file.cpp
  materials.cpp
  mesh_geometry.cpp
  model_check.cpp
  neighbor.cpp
  output_paths.cpp
  timestep.cpp
  world.cpp
  world_bonds.cpp
  world_forces.cpp
  world_pairs.cpp
  world_zone.cpp
  world_subcycle.cpp
  world_state.cpp
)
target_include_directories(plantdem_solver PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(plantdem_solver PUBLIC plantdem_support Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE plantdem_warnings)
# The engine never reads errno after a math call; without it sqrt is one instruction, with no call and
# branch beside it.
target_compile_options(plantdem_solver PRIVATE -fno-math-errno)

add_subdirectory(io)

# Scenario files (TOML) -> World, and the run loop with its CSV/JSON outputs. A separate target so the
# engine core stays free of file formats; the model-file reader comes from plantdem_io.
add_library(plantdem_scenario
  scenario/scenario_toml.cpp
  scenario/scenario_run.cpp
)
target_link_libraries(plantdem_scenario
  PUBLIC plantdem_solver
  PRIVATE plantdem_io plantdem_support_toml nlohmann_json::nlohmann_json plantdem_warnings)
