# fluid_mps tests: unit tests of the physics pieces (seconds), integration tests that run the
# executable on reduced scenes (about a minute each on 2 cores).
fsi_add_gtest(test_fluid_kernel SOURCES test_kernel.cc LIBS fluid_mps_core LABELS unit)
fsi_add_gtest(test_fluid_neighbors SOURCES test_neighbor_list.cc LIBS fluid_mps_core LABELS unit)
fsi_add_gtest(test_fluid_wall_density SOURCES test_wall_density.cc LIBS fluid_mps_core LABELS unit)
