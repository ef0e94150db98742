# Issue 32, hard cases: the added-mass piston (cases/added_mass_piston) where the staggered
# coupling breaks and the implicit one holds, as real processes (fsi run, fluid_mps,
# structure_rigid over ipc://), reported by scripts/piston_report.py.
if(TARGET fluid_mps AND TARGET structure_rigid AND TARGET fsi)
  fsi_add_gtest(test_added_mass_piston
    SOURCES test_added_mass_piston.cc
    LIBS fsi_runtime
    LABELS integration TIMEOUT 400)
  add_dependencies(test_added_mass_piston fluid_mps structure_rigid fsi)
  set_tests_properties(test_added_mass_piston PROPERTIES PROCESSORS 2)
endif()
