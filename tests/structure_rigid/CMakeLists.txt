# structure_rigid's water-entry tools (issue 6): the body-fitted cylinder mesh and the depth
# probe's curve arithmetic.
if(TARGET structure_rigid_core)
  fsi_add_gtest(test_rigid_water_entry
    SOURCES test_water_entry_tools.cc
    LIBS structure_rigid_core
    LABELS unit TIMEOUT 60)
endif()
