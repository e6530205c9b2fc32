# Candidate physical effects: one file each with a pure kernel, listed in effect_table.hpp. Depends on
# the standard library, nlohmann_json (the table as JSON) and solver/error.hpp only, so tests can call
# the kernels without building a world.
add_library(plantdem_effects
  effect_table.cpp
  effects_json.cpp
  root_anchorage.cpp
  capillary_cohesion.cpp
  viscous_drag.cpp
  petiole_viscoelasticity.cpp
  velocity_friction.cpp
  measurement_chain.cpp
)
target_include_directories(plantdem_effects PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plantdem_effects PUBLIC nlohmann_json::nlohmann_json PRIVATE plantdem_warnings)
