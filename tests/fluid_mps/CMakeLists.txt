# fluid_mps tests: unit tests of the physics pieces (seconds), integration tests that run the
# executable on reduced scenes (under a minute each; the slow ones are labelled so).
fsi_add_gtest(test_fluid_kernel SOURCES test_kernel.cc LIBS fluid_mps_core LABELS unit)
fsi_add_gtest(test_fluid_neighbors SOURCES test_neighbor_list.cc LIBS fluid_mps_core LABELS unit)
fsi_add_gtest(test_fluid_wall_density SOURCES test_wall_density.cc LIBS fluid_mps_core LABELS unit)
fsi_add_gtest(test_fluid_hex_body SOURCES test_hex_body.cc LIBS fluid_mps_core LABELS unit)
# Plane (2D) scenes, dimension = 2: n0 / lambda0, the m x m split, ghost cells (seconds).
fsi_add_gtest(test_fluid_plane SOURCES test_plane.cc LIBS fluid_mps_core LABELS unit)
# The water-entry surface probe on a synthetic lattice (milliseconds).
fsi_add_gtest(test_fluid_entry_surface_probe SOURCES test_entry_surface_probe.cc
  LIBS fluid_mps_core LABELS unit)
# The hydrostatic probe's figures on a synthetic two-level column (milliseconds).
fsi_add_gtest(test_fluid_hydrostatic_probe SOURCES test_hydrostatic_probe.cc LIBS fluid_mps_core
  LABELS unit)
# The executable's input checking and failure paths (seconds).
fsi_add_gtest(test_fluid_cli SOURCES test_fluid_cli.cc LIBS fluid_mps_core LABELS integration)
add_dependencies(test_fluid_cli fluid_mps)
# Reduced hydrostatic tanks, 1-2 s of simulated time each (390 s of one core in all, measured on
# a quiet machine; 507 s in the full run, 1,419 s once at load 8, hence the timeout: it guards a
# hang, not speed).
fsi_add_gtest(test_fluid_hydrostatic SOURCES test_fluid_hydrostatic.cc LIBS fluid_mps_core
  LABELS slow TIMEOUT 1800)
add_dependencies(test_fluid_hydrostatic fluid_mps)
fsi_add_gtest(test_fluid_wall_acceleration SOURCES test_wall_acceleration.cc LIBS fluid_mps_core
  LABELS unit)
fsi_add_gtest(test_fluid_wall_collision SOURCES test_wall_collision.cc LIBS fluid_mps_core
  LABELS unit)
fsi_add_gtest(test_fluid_settle SOURCES test_settle.cc LIBS fluid_mps_core LABELS unit)
fsi_add_gtest(test_fluid_gradient_correction SOURCES test_gradient_correction.cc LIBS fluid_mps_core
  LABELS unit)
# The enhanced scheme's operators (continuity density, density diffusion, shifting, normal wall
# terms) against what each is for, and its case keys (seconds).
fsi_add_gtest(test_fluid_enhanced_scheme SOURCES test_enhanced_scheme.cc LIBS fluid_mps_core
  LABELS unit)
# Adaptive particle refinement (issue 22): split and merge conservation, the children's n0 on a
# lattice, hysteresis, a block crossing a zone, refused zones (seconds).
fsi_add_gtest(test_fluid_particle_refinement SOURCES test_particle_refinement.cc
  LIBS fluid_mps_core LABELS unit)
# One thread: its blocks of 100-512 particles step in-process, where a second OpenMP thread only
# waits at the barriers, and on a busy machine (ctest -j beside another run) those waits took
# it from 3.4 s to 260 s (measured).
set_tests_properties(test_fluid_particle_refinement PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1)
# The 2D hydrostatic tank with a refinement zone (issue 22, cases/hydrostatic_2d/tank_zone.toml at
# coarsen 4): no pressure step at the zone's edge, the split bookkeeping (43 s in the full run).
fsi_add_gtest(test_fluid_refinement_tank SOURCES test_refinement_tank.cc LIBS fluid_mps_core
  LABELS integration TIMEOUT 600)
# Still water in a small tank, seed against enhanced scheme, 1.5 s each (203 s in the full run,
# 103 s beside one other test at load 4: slow by the full run's time).
fsi_add_gtest(test_fluid_still_water SOURCES test_still_water.cc LIBS fluid_mps_core
  LABELS slow TIMEOUT 1800)
# In-process runs of about 1,000 particles: one OpenMP thread, as test_fluid_particle_refinement
# (a second thread mostly waits at the barriers, and beside other tests those waits cost more
# than the run: 283 s measured with two threads on the loaded machine).
set_tests_properties(test_fluid_still_water test_fluid_enhanced_scheme test_fluid_hex_body
  PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1)
# Plane (2D) scenes (issue 17): the 2D hydrostatic tank, single and three levels, the 2D dam
# break against the experiment, refused input (51 s in the full run).
fsi_add_gtest(test_fluid_plane_scenes SOURCES test_plane_scenes.cc LIBS fluid_mps_core
  LABELS integration TIMEOUT 600)
add_dependencies(test_fluid_plane_scenes fluid_mps)
# Checkpoint and restart (issue 18): the coarsened dam break killed with SIGKILL and restarted,
# bit for bit against the uninterrupted run; refused checkpoints (26 s in the full run).
fsi_add_gtest(test_fluid_checkpoint SOURCES test_checkpoint.cc
  LIBS fsi_point_frames PkgConfig::HDF5S LABELS integration)
add_dependencies(test_fluid_checkpoint fluid_mps)
# Several MPI ranks (issue 21, mpi_domain.hpp): in-process under mpirun -n 2 and -n 3, the
# coarsened 3D dam break decomposed against the same run alone, migration bookkeeping, a NaN on
# one rank (54 s and 80 s in the full run; the ranks keep two cores busy).
add_executable(test_fluid_mpi_domain test_mpi_domain.cc)
target_link_libraries(test_fluid_mpi_domain PRIVATE fluid_mps_mpi GTest::gtest)
target_compile_definitions(test_fluid_mpi_domain PRIVATE FSI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fsi_warnings(test_fluid_mpi_domain)
foreach(n 2 3)
  add_test(NAME test_fluid_mpi_domain_${n}
    COMMAND ${MPIEXEC_EXECUTABLE} -n ${n} --oversubscribe $<TARGET_FILE:test_fluid_mpi_domain>
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(test_fluid_mpi_domain_${n} PROPERTIES LABELS integration TIMEOUT 600
    PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()
# `mpirun -n N fluid_mps` (issue 21): the dam break on 1, 2, 3 ranks, a killed rank, refusals,
# the one-rank decomposition in-process (134 s in the full run before that last test, 125 s with
# it at load 1-3; the ranks keep two cores busy; its longest wait is 600 s).
fsi_add_gtest(test_fluid_ranks SOURCES test_fluid_ranks.cc LIBS fluid_mps_mpi LABELS integration
  TIMEOUT 900)
add_dependencies(test_fluid_ranks fluid_mps)
set_tests_properties(test_fluid_ranks PROPERTIES PROCESSORS 2
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
