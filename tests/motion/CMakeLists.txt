# Prescribed motion from a table (fsi/motion_table.hpp; issue 32's gate, issue 35's wave makers):
# the interpolant and its refusals, and a fluid wall moved by it.
if(TARGET fluid_mps_core)
  fsi_add_gtest(test_motion_table
    SOURCES test_motion_table.cc
    LIBS fluid_mps_core fsi_runtime
    LABELS unit TIMEOUT 60)
endif()
