# Fuzz targets for every reader of a user's files: scans (importer and cleaner), recipes and library
# plans, scenarios, calibration plans, measured CSVs, the ledger. Each target is one function,
# LLVMFuzzerTestOneInput, built two ways:
# - by default, with replay_main.cpp: a plain executable that feeds it every file of its corpus. ctest
#   runs that over fuzz/corpus/TARGET/ (and, for scans, the damaged scans of the shared data folder where
#   it exists): the regression corpus, with the project's compiler, in the default suite;
# - with -DPLANTDEM_FUZZ=ON and clang, linked to libFuzzer (with ASan and UBSan) for open-ended fuzzing:
#   bench/fuzz.sh TARGET SECONDS.
option(PLANTDEM_FUZZ "Link the fuzz targets to libFuzzer (clang) instead of the corpus replay driver" OFF)

set(_fuzz_libs_scan plantdem_geom_clean)
set(_fuzz_libs_recipe plantdem_plant)
set(_fuzz_libs_scenario plantdem_scenario)
set(_fuzz_libs_plan plantdem_calibration_core)
set(_fuzz_libs_csv plantdem_analysis)
set(_fuzz_libs_ledger plantdem_diagnosis)

foreach(t scan recipe scenario plan csv ledger)
  if(PLANTDEM_FUZZ)
    add_executable(plantdem_fuzz_${t} fuzz_${t}.cpp)
    target_compile_options(plantdem_fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(plantdem_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(plantdem_fuzz_${t} fuzz_${t}.cpp replay_main.cpp)
  endif()
  target_link_libraries(plantdem_fuzz_${t} PRIVATE ${_fuzz_libs_${t}} plantdem_warnings)
  if(NOT PLANTDEM_FUZZ AND PLANTDEM_BUILD_TESTS)
    # The project's own sample inputs seed the replay too; "?": optional (the damaged scans of the
    # shared data folder are absent in a user's clone).
    set(_extra "")
    if(t STREQUAL "scan")
      set(_extra "?${PLANTDEM_SHARED_DATA}/bad-inputs")
    elseif(t STREQUAL "recipe")
      set(_extra ${PROJECT_SOURCE_DIR}/models)
    elseif(t STREQUAL "scenario")
      set(_extra ${PROJECT_SOURCE_DIR}/tests/validation/scenarios ${PROJECT_SOURCE_DIR}/bench/trough.toml)
    endif()
    add_test(NAME fuzz_replay_${t}
             COMMAND plantdem_fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${_extra})
    # A hang is a finding: the slowest seed takes a few seconds.
    set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz TIMEOUT 180 SKIP_RETURN_CODE 77)
  endif()
endforeach()
