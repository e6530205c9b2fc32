# The model file and run output: HDF5 (serial, C++ API), sphere exports, checksums.
add_library(plantdem_io
  model_file.cpp
  sphere_export.cpp
  sha256.cpp
  stl_reader.cpp
  run_output.cpp
)
target_link_libraries(plantdem_io PUBLIC plantdem_solver PRIVATE HDF5::HDF5 OpenSSL::Crypto plantdem_warnings)
