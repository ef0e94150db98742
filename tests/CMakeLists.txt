# Tests mirror the modules they test: tests/<component>/test_<module>.cc.
# Labels, one per test, by its run time (issue 33): unit (seconds), integration (under about 3
# minutes), slow (beyond). Times quoted beside the tests are of one full run on this project's
# shared 2-vCPU machine at load 6-9 (ctest -j2), so about twice a quiet machine's.
#   ctest --test-dir build -L unit          # the quick ones
#   ctest --test-dir build -LE slow         # everything but the slow ones
# PROCESSORS 2: a test that keeps two cores busy (two ranks, two runs side by side), so that
# ctest -j2 does not run another beside it. TIMEOUT: above the longest wait inside the test, so
# that a hang is reported by the test, with its log, not by ctest.

# fsi_add_gtest(NAME SOURCES a.cc b.cc LIBS x y LABELS unit [TIMEOUT s])
function(fsi_add_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FSI_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FSI_BINARY_DIR="${PROJECT_BINARY_DIR}"
    FSI_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/reference")
  fsi_warnings(${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # One ctest entry per executable keeps the output readable; gtest prints each case.
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

fsi_add_part_dirs(${CMAKE_CURRENT_SOURCE_DIR})

# The repository stands alone (issue 19): a clone of the committed HEAD, outside the tree, runs a
# scene and its report against the reference curves the clone carries (tests/repository/).
if(TARGET fluid_mps)
  fsi_add_gtest(test_standalone_clone SOURCES repository/test_standalone_clone.cc
    LABELS integration)
  add_dependencies(test_standalone_clone fluid_mps)
endif()

# The documentation kept true by scripts (Debian's python3, no build needed): the README's
# table of validated scenes against the recorded summaries, and every case-file key the sources
# read against docs/case_keys.md.
add_test(NAME test_scene_table
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/scene_table.py --check)
add_test(NAME test_case_keys_documented
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/case_keys.py --check)
# scripts/level_cost.py (pair work per level) against brute force on a synthetic frame.
add_test(NAME test_level_cost
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/test_level_cost.py)
set_tests_properties(test_scene_table test_case_keys_documented test_level_cost PROPERTIES
  LABELS unit TIMEOUT 60)
