# Issue 34: bad input never hangs a run and never costs a result. Real processes from build/bin:
# what every program refuses up front (one line, exit 2), runs that always end with their
# summary (tiny output intervals, a killed launcher), restarts refused without a trace.
if(TARGET fluid_mps AND TARGET structure_rigid)
  fsi_add_gtest(test_bad_input SOURCES test_bad_input.cc LIBS fsi_runtime LABELS integration
    TIMEOUT 240)
  # The cases that run a solver: a few seconds each; the restart test runs the floating block
  # three times and refuses seven restarts.
  fsi_add_gtest(test_run_ends SOURCES test_run_ends.cc LIBS fsi_runtime LABELS integration
    TIMEOUT 180)
  fsi_add_gtest(test_refused_restart SOURCES test_refused_restart.cc LIBS fsi_runtime
    LABELS integration TIMEOUT 400)
  foreach(t test_bad_input test_run_ends test_refused_restart)
    add_dependencies(${t} fluid_mps structure_rigid fsi fsi_conformance fsi_fluid_peer)
  endforeach()
  if(TARGET structure_fem)
    add_dependencies(test_bad_input structure_fem)
    target_compile_definitions(test_bad_input PRIVATE FSI_WITH_FEM=1)
  endif()
endif()
# Issue 34, second part: fluid_mps's [limits], its plan, and the keys that did nothing.
if(TARGET fluid_mps AND TARGET structure_rigid)
  fsi_add_gtest(test_fluid_refusals SOURCES test_fluid_refusals.cc LIBS fsi_runtime
    LABELS integration TIMEOUT 240)
  add_dependencies(test_fluid_refusals fluid_mps structure_rigid fsi fsi_fluid_peer)
endif()
