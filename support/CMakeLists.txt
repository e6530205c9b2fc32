# plantdem_support: the project's small toolbox below every other library (solver included): strict
# TOML reading, raw binary I/O, job pools, the MPI task farm, the BOBYQA wrapper, gnuplot, number
# formatting, the recorded-series type. One copy of each; nothing here knows DEM, plants or pulls.
# Each piece that needs a third-party library is its own target, so the engine core links only what
# it uses (the standard library for plantdem_support itself).

add_library(plantdem_support
  format.cpp
)
target_include_directories(plantdem_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plantdem_support PRIVATE plantdem_warnings)

# The recorded-series types: a pull's sensor series, a bench CSV once read.
target_sources(plantdem_support PRIVATE recorded_series.cpp)

# The job pool of the batch commands (one job per worker thread).
target_sources(plantdem_support PRIVATE job_pool.cpp)
target_link_libraries(plantdem_support PUBLIC Threads::Threads)
