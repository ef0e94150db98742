# structure_fem tests. Most include only the deal.II-free headers, so they compile quickly.
fsi_add_gtest(test_structure_fem_unit
  SOURCES test_material.cc test_beam_theory.cc test_time_integrator.cc test_structure_config.cc
          test_interface_selection.cc
  LIBS structure_fem_core
  LABELS unit)
fsi_add_gtest(test_structure_fem_body
  SOURCES test_elastic_body.cc
  LIBS structure_fem_core
  LABELS unit)
# The issue's verification against beam theory (frequencies, static tip load, elastica, energy).
fsi_add_gtest(test_structure_fem_verification
  SOURCES test_verification.cc
  LIBS structure_fem_core
  LABELS integration
  TIMEOUT 600)
# Plane strain (dimension = 2): beam frequency, tip load, elastica, the 3D twin (a few seconds).
fsi_add_gtest(test_structure_fem_plane_strain
  SOURCES test_plane_strain.cc
  LIBS structure_fem_core
  LABELS unit
  TIMEOUT 120)
# The executable end to end: exit codes, one-line errors, summary.json, HDF5 + XDMF frames.
fsi_add_gtest(test_structure_fem_cli
  SOURCES test_cli.cc
  LIBS fsi_runtime
  LABELS integration)
# Its frames as ParaView reads them: shared vertices, VTK-order hexahedra, deformed geometry.
# (Serial HDF5 reads the files; the test links no deal.II.)
fsi_add_gtest(test_structure_fem_frames
  SOURCES test_frames.cc
  LIBS PkgConfig::HDF5S
  LABELS integration)
add_dependencies(test_structure_fem_frames structure_fem)
# Coupled runs over ZeroMQ (ipc://) with the stand-in fluid fsi_fluid_peer, through `fsi run`
# and as two processes: conservation of the force, the physics through the coupling, a killed
# fluid, bad input (23 s in the full run; one case runs the structure alone and coupled side by
# side, two cores). Needs the coupling tools, which structure_rigid's part builds.
if(TARGET fsi_fluid_peer AND TARGET fsi)
  fsi_add_gtest(test_structure_fem_coupled
    SOURCES test_coupled.cc
    LIBS structure_fem_core
    LABELS integration
    TIMEOUT 120)
  target_include_directories(test_structure_fem_coupled PRIVATE
    ${PROJECT_SOURCE_DIR}/tests/coupling)
  add_dependencies(test_structure_fem_coupled structure_fem fsi_fluid_peer fsi)
  set_tests_properties(test_structure_fem_coupled PROPERTIES PROCESSORS 2)
  # Plane scenes on the wire (PROTOCOL.md version 3): quadrilaterals, the dimension handshake.
  fsi_add_gtest(test_structure_fem_coupled_2d
    SOURCES test_coupled_2d.cc
    LIBS fsi_runtime
    LABELS integration
    TIMEOUT 120)
  target_include_directories(test_structure_fem_coupled_2d PRIVATE
    ${PROJECT_SOURCE_DIR}/tests/coupling)
  add_dependencies(test_structure_fem_coupled_2d structure_fem fsi_fluid_peer fsi)
endif()
