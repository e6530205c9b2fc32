# Synthetic test data: corm scans with the artefacts real scanners leave, and their truth (volume,
# dimensions, artefact counts) measured before any artefact. Used by `plantdem synth-scan`, the tests
# and the geometry bench; nothing here reads a real scan.
add_library(plantdem_synthetic synth_scan.cpp)
target_link_libraries(plantdem_synthetic PUBLIC plantdem_solver PRIVATE nlohmann_json::nlohmann_json plantdem_warnings)
