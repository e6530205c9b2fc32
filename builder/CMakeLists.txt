# Scan import (assimp), cleaning and reconstruction (CGAL), sphere filling (OpenVDB), mass properties.
# Heavy headers stay inside scan_io.cpp, clean.cpp and sphere_fill.cpp; each heavy dependency sits in
# its own small library so a change to one does not rebuild the others.
add_library(plantdem_geom_clean scan_io.cpp clean.cpp)
target_link_libraries(plantdem_geom_clean
  PUBLIC plantdem_solver
  PRIVATE assimp::assimp CGAL::CGAL CGAL::Eigen3_support TBB::tbb plantdem_warnings)  # Eigen: hole fairing

add_library(plantdem_geom_fill mass_properties.cpp sphere_fill.cpp)
target_link_libraries(plantdem_geom_fill
  PUBLIC plantdem_solver
  PRIVATE OpenVDB::openvdb TBB::tbb OpenMP::OpenMP_CXX plantdem_warnings)

add_library(plantdem_builder mesh_to_model.cpp)
target_link_libraries(plantdem_builder
  PUBLIC plantdem_geom_clean plantdem_geom_fill plantdem_solver
  PRIVATE plantdem_warnings)

# Plant assembly: recipe (TOML), petiole bundles, bond formation, the whole plant, exports.
# toml++ stays inside recipe.cpp, which reads through the strict TOML tables of plantdem_support_toml.
add_library(plantdem_plant
  recipe.cpp
  corm_template.cpp
  corm_source.cpp
  petiole_bundle.cpp
  bonds.cpp
  plant.cpp
  plant_export.cpp
)
target_link_libraries(plantdem_plant
  PUBLIC plantdem_builder plantdem_io plantdem_solver
  PRIVATE plantdem_support_toml plantdem_warnings)

# The virtual three-point bending test of a petiole segment and the bond calibration against it:
# runs the solver and the modulus fit, so it sits in its own library beside the plant assembly.
add_library(plantdem_bend bend_test.cpp)
target_link_libraries(plantdem_bend
  PUBLIC plantdem_plant plantdem_solver plantdem_analysis
  PRIVATE plantdem_warnings)
