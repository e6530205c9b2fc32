# Validation harness, not part of the pull: the pull-out force cross-check against LIGGGHTS-PUBLIC 3.8
# (exporter, deck and both runs), used by bench/pull_vs_liggghts and tests/e2e/test_pull_liggghts.
add_library(plantdem_crosscheck liggghts_crosscheck.cpp)
target_link_libraries(plantdem_crosscheck
  PUBLIC plantdem_pull
  PRIVATE plantdem_analysis OpenMP::OpenMP_CXX plantdem_warnings)
