# structure_fem: the deal.II finite-element solver of the elastic body (seed section 4.2, FE side).
#
#   structure_fem_core    deal.II-free: materials, element loops, integrators, Newton, the
#                         ElasticBody interface, case-file reading. Compiled with our own flags.
#   structure_fem_dealii  deal.II: mesh, FE_Q, precomputation, point location, HDF5 frames.
#   structure_fem         the executable (standalone, or coupled through fsi_coupling).
#
# deal_ii_setup_target() adds deal.II's flags (-g -O2 -pedantic ...) as PUBLIC options; they are
# kept off our other targets by compiling the deal.II unit as an OBJECT library and linking its
# objects into a plain static library ourselves.
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II /usr/share/deal.II/cmake
             /usr/lib/x86_64-linux-gnu/cmake)

# point_frames.cc and checkpoint.cc are compiled here a second time, against the MPI build of HDF5 that deal.II
# links (fsi_point_frames uses the serial one; an executable must not link both).
add_library(structure_fem_dealii_obj OBJECT src/discretization.cc
  ${PROJECT_SOURCE_DIR}/coupling_lib/src/point_frames.cc
  ${PROJECT_SOURCE_DIR}/coupling_lib/src/checkpoint.cc)
target_compile_definitions(structure_fem_dealii_obj PRIVATE
  FSI_PROGRAM_VERSION="${PROJECT_VERSION}")
target_include_directories(structure_fem_dealii_obj PRIVATE include
  ${PROJECT_SOURCE_DIR}/coupling_lib/include)
deal_ii_setup_target(structure_fem_dealii_obj)
fsi_warnings(structure_fem_dealii_obj)

add_library(structure_fem_dealii STATIC $<TARGET_OBJECTS:structure_fem_dealii_obj>)
target_include_directories(structure_fem_dealii PUBLIC include)
target_link_libraries(structure_fem_dealii PUBLIC fsi_runtime ${DEAL_II_TARGET_RELEASE})

add_library(structure_fem_core STATIC
  src/material.cc
  src/internal_force.cc
  src/time_integrator.cc
  src/static_solver.cc
  src/beam_theory.cc
  src/frequency.cc
  src/structure_config.cc
  src/interface_selection.cc
  src/elastic_body.cc)
target_include_directories(structure_fem_core PUBLIC include)
# CHOLMOD (SuiteSparse, which deal.II links as well) for the Newton solves.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(structure_fem_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(structure_fem_core PUBLIC fsi_runtime structure_fem_dealii
  PRIVATE Eigen3::Eigen ${CHOLMOD_LIBRARY})
fsi_warnings(structure_fem_core)

add_executable(structure_fem src/main.cc)
target_link_libraries(structure_fem PRIVATE structure_fem_core fsi_coupling)
fsi_warnings(structure_fem)
