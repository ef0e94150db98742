# fluid_mps: the explicit multi-resolution MPS solver.
#   fluid_mps_core  the solver library (no ZeroMQ, no HDF5): particles, bucket grids, ghost-cell
#                   walls, moving hexahedral bodies, the case-file scene builder and the probes.
#   fluid_mps_mpi   the MPI decomposition (src/mpi_domain.cc), for `mpirun -n N fluid_mps`.
#   fluid_mps       the executable (adds HDF5/XDMF frames and, through fsi_coupling, the coupled
#                   run with a structure solver: src/coupling_driver.cc).
add_library(fluid_mps_core STATIC
  src/kernel.cc src/particles.cc src/point_grid.cc src/neighbor_list.cc src/ghost_cells.cc
  src/shapes.cc src/hex_body.cc src/plane_body.cc src/solver.cc src/scene.cc src/probes.cc src/draft_probe.cc src/entry_surface_probe.cc
  src/wall_collision.cc src/density_pass.cc src/density_gradient.cc src/particle_shifting.cc src/scheme.cc
  src/checkpoint.cc src/particle_refinement.cc src/refinement_on_ranks.cc)
target_include_directories(fluid_mps_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fluid_mps_core PUBLIC fsi_runtime OpenMP::OpenMP_CXX)
fsi_native(fluid_mps_core)  # -march=native only with -DFSI_NATIVE=ON
fsi_warnings(fluid_mps_core)

# fluid_mps_mpi  the decomposition over MPI ranks (mpi_domain.hpp; `mpirun -n N fluid_mps`).
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(fluid_mps_mpi STATIC src/mpi_domain.cc)
target_link_libraries(fluid_mps_mpi PUBLIC fluid_mps_core MPI::MPI_CXX)
fsi_native(fluid_mps_mpi)
fsi_warnings(fluid_mps_mpi)

add_executable(fluid_mps src/main.cc src/coupling_driver.cc src/rank_crew.cc)
target_link_libraries(fluid_mps PRIVATE fluid_mps_core fluid_mps_mpi fsi_point_frames fsi_coupling)
fsi_warnings(fluid_mps)
