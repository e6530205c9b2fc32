# The DEM engine core and the model as plain structs: Eigen and the standard library only.
add_library(plantdem_solver
  atomic_file.cpp
)
target_include_directories(plantdem_solver PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(plantdem_solver PUBLIC Eigen3::Eigen PRIVATE plantdem_warnings)

add_subdirectory(io)
