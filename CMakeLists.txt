cmake_minimum_required(VERSION 3.25)
project(plantdem VERSION 0.1.0 LANGUAGES CXX)

# plantdem: 3D plant scans -> validated DEM models. One executable (tools/), one library per folder.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PLANTDEM_BUILD_TESTS "Build the test suite" ON)
option(PLANTDEM_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(PLANTDEM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(PLANTDEM_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real scans and measured curves for tests (absent in a user's clone: those tests skip)")

# Warnings for our own targets only (third-party headers are included as SYSTEM by their imported targets).
add_library(plantdem_warnings INTERFACE)
target_compile_options(plantdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>  # GCC 12 false positive on std::string concatenation at -O3 (GCC bug 105329)
  $<$<BOOL:${PLANTDEM_WARNINGS_AS_ERRORS}>:-Werror>)

# Dependencies, all from Debian's packages (tools/install-deps.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)   # before CGAL, or Eigen3::Eigen is missing
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CGAL REQUIRED)
include(CGAL_Eigen3_support)  # CGAL::Eigen3_support: sparse solvers for hole fairing and remeshing
find_package(assimp REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(NLopt REQUIRED)  # libnlopt-cxx-dev: NLopt::nlopt (BOBYQA of calibration and diagnosis)

# Our libraries are static (one executable ships); FindOpenVDB switches shared libraries on.
set(BUILD_SHARED_LIBS OFF)

configure_file(solver/version.hpp.in ${CMAKE_BINARY_DIR}/generated/plantdem/version.hpp @ONLY)

add_subdirectory(support)
add_subdirectory(solver)
add_subdirectory(builder)
add_subdirectory(synthetic)
add_subdirectory(pull)
add_subdirectory(crosscheck)
add_subdirectory(analysis)
add_subdirectory(effects)
add_subdirectory(diagnosis)
add_subdirectory(calibration)
add_subdirectory(tools)

if(PLANTDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
if(PLANTDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
