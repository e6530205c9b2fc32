# The diagnosis loop: which candidate effect or model parameter explains the residual, the residual
# described, add-effect's calibration (BOBYQA, support/bobyqa.hpp) and the error ledger. Pure functions
# over curves; simulations come in through a Simulator (pull/simulate.hpp behind make_simulator).
add_library(plantdem_diagnosis
  candidates.cpp
  diagnose.cpp
  spread.cpp
  confirm.cpp
  residual.cpp
  calibrate.cpp
  ledger.cpp
  simulator.cpp
  inputs.cpp
)
target_link_libraries(plantdem_diagnosis
  PUBLIC plantdem_analysis plantdem_pull plantdem_effects
  PRIVATE plantdem_support_nlopt Eigen3::Eigen nlohmann_json::nlohmann_json plantdem_warnings)
