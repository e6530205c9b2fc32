# The end-to-end pull experiment (issue 5): soil bin generation and settling, the settled-bed cache,
# the clamp-and-pull protocol on the DEM engine, and its outputs (sensors.csv, JSON summary, plot).
# Reads plant models through plantdem_io; never depends on builder/ (no CGAL/OpenVDB here).
add_library(plantdem_pull
  taro_defaults.cpp
  compact_plant.cpp
  planting.cpp
  soil_bed.cpp
  bond_ledger.cpp
  protocol.cpp
  pull_output.cpp
)
target_link_libraries(plantdem_pull
  PUBLIC plantdem_solver plantdem_io
  PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX plantdem_warnings)
