# Calibration of a plant's contact parameters against bench curves (issue 7): plans, the paper's
# methods and BOBYQA, the MPI task farm, resume, reports. plantdem_calibration_core knows curves only
# (analysis/); the DEM pull enters through pull/simulate.hpp in sim_model.cpp (plantdem_calibration).
add_library(plantdem_calibration_core
  plan.cpp
  farm.cpp
  evaluator.cpp
  surrogate.cpp
  methods.cpp
  report.cpp
)
target_link_libraries(plantdem_calibration_core
  PUBLIC plantdem_analysis nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus NLopt::nlopt plantdem_warnings)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(plantdem_calibration_core PRIVATE MPI::MPI_CXX)
  set_source_files_properties(farm.cpp PROPERTIES COMPILE_DEFINITIONS PLANTDEM_HAVE_MPI=1)
endif()

add_library(plantdem_calibration sim_model.cpp)
target_link_libraries(plantdem_calibration
  PUBLIC plantdem_calibration_core plantdem_pull
  PRIVATE plantdem_warnings)
