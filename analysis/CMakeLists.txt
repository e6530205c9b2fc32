# Comparison with measurements, diagnosis and calibration analysis: depends on solver/ only.
add_library(plantdem_analysis
  compare.cpp
  csv_table.cpp
  designs.cpp
  metrics.cpp
  modulus.cpp
  phases.cpp
  report_html.cpp
  root_data.cpp
  steepest_ascent.cpp
)
target_link_libraries(plantdem_analysis PUBLIC plantdem_solver PRIVATE plantdem_warnings)
# report_html.cpp: the compare report's HTML, its plots drawn by gnuplot (support/gnuplot).
