# Issue 33: every file under cases/ (a glob, so a new case is covered) run for a few steps by the
# program that runs it (fsi run, fluid_mps or structure_fem alone), two at a time (33 cases: 61 s
# at load 5, 117 s beside test_fluid_ranks; its waits are 240 s each).
if(TARGET fluid_mps AND TARGET structure_fem AND TARGET structure_rigid AND TARGET fsi)
  fsi_add_gtest(test_cases_glob
    SOURCES test_cases_glob.cc
    LIBS fsi_runtime
    LABELS integration TIMEOUT 600)
  add_dependencies(test_cases_glob fluid_mps structure_fem structure_rigid fsi)
  # Two runs side by side keep both cores busy; one OpenMP thread each (the test sets it too).
  set_tests_properties(test_cases_glob PROPERTIES PROCESSORS 2 ENVIRONMENT OMP_NUM_THREADS=1)
endif()
