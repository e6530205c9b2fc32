# Calibration of a plant's contact parameters against bench curves: plans, the paper's methods and
# BOBYQA, the MPI task farm (support/task_farm.hpp), resume, reports. plantdem_calibration_core knows
# curves only (analysis/); the DEM pull enters through pull/simulate.hpp in sim_model.cpp
# (plantdem_calibration).
add_library(plantdem_calibration_core
  plan.cpp
  evaluator.cpp
  surrogate.cpp
  methods.cpp
  report.cpp
)
target_link_libraries(plantdem_calibration_core
  PUBLIC plantdem_analysis plantdem_support_mpi nlohmann_json::nlohmann_json
  PRIVATE plantdem_support_toml plantdem_support_nlopt plantdem_warnings)

add_library(plantdem_calibration sim_model.cpp)
target_link_libraries(plantdem_calibration
  PUBLIC plantdem_calibration_core plantdem_pull
  PRIVATE plantdem_warnings)
