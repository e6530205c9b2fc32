# plantdem_support: the project's small toolbox below every other library (solver included): strict
# TOML reading, raw binary I/O, job pools, the MPI task farm, the BOBYQA wrapper, gnuplot, number
# formatting, the recorded-series type. One copy of each; nothing here knows DEM, plants or pulls.
# Each piece that needs a third-party library is its own target, so the engine core links only what
# it uses (the standard library for plantdem_support itself).

add_library(plantdem_support
  format.cpp
  binary_io.cpp
)
target_include_directories(plantdem_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plantdem_support PRIVATE plantdem_warnings)

# The recorded-series types: a pull's sensor series, a bench CSV once read.
target_sources(plantdem_support PRIVATE recorded_series.cpp)

# The job pool of the batch commands (one job per worker thread).
target_sources(plantdem_support PRIVATE job_pool.cpp)
target_link_libraries(plantdem_support PUBLIC Threads::Threads)

# gnuplot as a child process (POSIX fork/exec; the standard library otherwise).
target_sources(plantdem_support PRIVATE gnuplot.cpp)

# The BOBYQA wrapper of the calibration methods and add-effect's fit (NLopt's C API).
add_library(plantdem_support_nlopt bobyqa.cpp)
target_link_libraries(plantdem_support_nlopt PUBLIC plantdem_support PRIVATE NLopt::nlopt plantdem_warnings)

# The MPI task farm of calibrate and library. Without MPI it builds all the same and runs one rank.
add_library(plantdem_support_mpi task_farm.cpp)
target_link_libraries(plantdem_support_mpi PUBLIC plantdem_support PRIVATE plantdem_warnings)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(plantdem_support_mpi PRIVATE MPI::MPI_CXX)
  target_compile_definitions(plantdem_support_mpi PRIVATE PLANTDEM_HAVE_MPI=1)
endif()

# Strict TOML reading (typed getters, unknown keys, ranges) for the project's input files.
add_library(plantdem_support_toml
  toml_strict.cpp
)
target_link_libraries(plantdem_support_toml PUBLIC plantdem_support tomlplusplus::tomlplusplus
  PRIVATE plantdem_warnings)
