# Two tiers: tests/unit mirrors the sources; tests/validation holds physics cases against
# closed-form results; tests/e2e runs the plantdem command. Labels: unit, validation, e2e, slow
# (a slow case carries both, joined: e2e-slow).
# Tests that read ../shared/data skip (GTEST_SKIP, reported as skipped by ctest) where it is absent.
include(GoogleTest)

add_library(plantdem_testing INTERFACE)
target_compile_definitions(plantdem_testing INTERFACE
  PLANTDEM_SHARED_DATA="${PLANTDEM_SHARED_DATA}"
  PLANTDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLANTDEM_EXE="$<TARGET_FILE:plantdem>")
target_link_libraries(plantdem_testing INTERFACE GTest::gtest_main)

# plantdem_add_test(NAME name LABELS l1 l2 SOURCES a.cpp b.cpp LIBS plantdem_x [TIMEOUT s])
# Tests that run the plantdem executable depend on it through PLANTDEM_EXE.
function(plantdem_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE plantdem_testing plantdem_warnings ${T_LIBS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  # gtest_discover_tests splits a list-valued property, so several labels are joined into one word
  # ("e2e slow" -> "e2e-slow"); ctest's -L / -LE take regular expressions, so -LE slow and -L e2e
  # still select it.
  list(JOIN T_LABELS "-" label)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${label}" TIMEOUT ${T_TIMEOUT} SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

add_subdirectory(unit)
add_subdirectory(e2e)
add_subdirectory(validation)
