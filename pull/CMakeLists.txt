# The end-to-end pull experiment: soil bin generation and settling, the settled-bed cache,
# the clamp-and-pull protocol on the DEM engine, and its outputs (sensors.csv, JSON summary, plot).
# Reads plant models through plantdem_io; never depends on builder/ (no CGAL/OpenVDB here).
add_library(plantdem_pull
  taro_defaults.cpp
  compact_plant.cpp
  planting.cpp
  soil_bed.cpp
  bond_ledger.cpp
  clamp_site.cpp
  protocol.cpp
  pull_run.cpp
  pull_checkpoint.cpp
  pull_output.cpp
  speed_sweep.cpp
  model_params.cpp
  variant.cpp
  sim_job.cpp
  cache_key.cpp
  result_cache.cpp
  simulate.cpp
  effect_hooks.cpp
  hooks/root_anchorage.cpp
  hooks/capillary_cohesion.cpp
  hooks/viscous_drag.cpp
  hooks/petiole_viscoelasticity.cpp
  hooks/velocity_friction.cpp
  hooks/measurement_chain.cpp
)
target_link_libraries(plantdem_pull
  PUBLIC plantdem_solver plantdem_io
  PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX plantdem_warnings)
# Model variants and batches of pulls (pull/simulate.hpp): variants switch effects of the effects table on.
target_link_libraries(plantdem_pull PUBLIC plantdem_effects)
