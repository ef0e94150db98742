# Coupling tests: the wire contract and settings (unit), structure_rigid's physics (unit), and
# real processes over real ZeroMQ on 127.0.0.1 and ipc:// (integration).
fsi_add_gtest(test_coupling_wire
  SOURCES test_wire.cc
  LIBS fsi_coupling fsi_runtime
  LABELS unit TIMEOUT 60)

# The implicit scheme: its fixed-point iteration, and the repeat protocol of the endpoints in one
# process over real ZeroMQ (ipc://; issue 32).
fsi_add_gtest(test_coupling_implicit
  SOURCES test_window_iteration.cc
  LIBS fsi_coupling fsi_runtime
  LABELS unit TIMEOUT 60)

# The endpoints in one process over real ZeroMQ (ipc://): the exchange's hot path (issue 5).
fsi_add_gtest(test_coupling_channel
  SOURCES test_channel.cc
  LIBS fsi_coupling fsi_runtime fsi_interface PkgConfig::ZMQ
  LABELS integration TIMEOUT 120)
target_include_directories(test_coupling_channel SYSTEM PRIVATE ${CPPZMQ_INCLUDE_DIR})

if(TARGET structure_rigid)
  fsi_add_gtest(test_rigid_body
    SOURCES test_rigid_body.cc
    LIBS structure_rigid_core
    LABELS unit TIMEOUT 60)

  # The integration tests start structure_rigid, fsi_fluid_peer and fsi from build/bin.
  fsi_add_gtest(test_coupling_exchange
    SOURCES test_exchange.cc
    LIBS fsi_runtime
    LABELS integration TIMEOUT 120)
  fsi_add_gtest(test_coupling_failures
    SOURCES test_failures.cc
    LIBS fsi_runtime fsi_interface PkgConfig::ZMQ
    LABELS integration TIMEOUT 180)
  target_include_directories(test_coupling_failures SYSTEM PRIVATE ${CPPZMQ_INCLUDE_DIR})
  fsi_add_gtest(test_fsi_launcher
    SOURCES test_launcher.cc
    LIBS fsi_runtime
    LABELS integration TIMEOUT 120)
  foreach(t test_coupling_exchange test_coupling_failures test_fsi_launcher)
    add_dependencies(${t} structure_rigid fsi_fluid_peer fsi)
  endforeach()
endif()

# Issue 20: the C API and the Python module before they connect (return codes, messages, case
# values, bad layouts); the C API test links the shared library the package installs.
fsi_add_gtest(test_c_api SOURCES test_c_api.cc LIBS fsi_coupling_shared LABELS unit TIMEOUT 60)
add_test(NAME test_python_module
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_python_module.py ${PROJECT_BINARY_DIR})
set_tests_properties(test_python_module PROPERTIES LABELS unit TIMEOUT 60)

# Issue 20: `fsi conformance` on the in-tree structure solvers (the protocol's cases: handshake
# mismatches, wrong layout, NaN forces, a stalling fluid, goodbye), a few cases at a time: most
# of a case is waiting for a timeout, and structure_fem takes a second to start.
if(TARGET structure_rigid)
  add_test(NAME test_conformance_structure_rigid
    COMMAND fsi_conformance --jobs 3 --peer $<TARGET_FILE:structure_rigid>
            ${CMAKE_CURRENT_SOURCE_DIR}/cases/free_block.toml
            --out ${PROJECT_BINARY_DIR}/test_out/conformance/structure_rigid)
  set_tests_properties(test_conformance_structure_rigid PROPERTIES LABELS integration TIMEOUT 120)
endif()
if(TARGET structure_fem)
  add_test(NAME test_conformance_structure_fem
    COMMAND fsi_conformance --jobs 6 --peer $<TARGET_FILE:structure_fem>
            ${CMAKE_CURRENT_SOURCE_DIR}/cases/fem_beam.toml
            --out ${PROJECT_BINARY_DIR}/test_out/conformance/structure_fem)
  set_tests_properties(test_conformance_structure_fem PROPERTIES LABELS integration TIMEOUT 120)
endif()

# Issue 17: the same in a plane scene (dimension = 2, PROTOCOL.md version 3): the cases where
# the dimension matters (handshake, layout, data of the plane's nodes), not the timeouts, which
# do not depend on it.
set(_plane_cases normal_run,fluid_ends_early,dimension_mismatch,case_hash_mismatch,wrong_layout,nan_forces,fluid_vanishes)
if(TARGET structure_rigid)
  add_test(NAME test_conformance_structure_rigid_2d
    COMMAND fsi_conformance --jobs 4 --only ${_plane_cases} --peer $<TARGET_FILE:structure_rigid>
            ${CMAKE_CURRENT_SOURCE_DIR}/cases/free_block.toml --set dimension=2
            --out ${PROJECT_BINARY_DIR}/test_out/conformance/structure_rigid_2d)
  set_tests_properties(test_conformance_structure_rigid_2d PROPERTIES LABELS integration
                       TIMEOUT 120)
endif()
if(TARGET structure_fem)
  add_test(NAME test_conformance_structure_fem_2d
    COMMAND fsi_conformance --jobs 4 --only ${_plane_cases} --peer $<TARGET_FILE:structure_fem>
            ${CMAKE_CURRENT_SOURCE_DIR}/cases/fem_plate_2d.toml
            --out ${PROJECT_BINARY_DIR}/test_out/conformance/structure_fem_2d)
  set_tests_properties(test_conformance_structure_fem_2d PROPERTIES LABELS integration TIMEOUT 120)
endif()

# Issue 32: the implicit scheme's repeat (PROTOCOL.md version 4) on both in-tree structures: a
# repeated window answered bit for bit as its first pass, a repeat out of order refused, and the
# normal runs with the outputs written at each window's end.
set(_implicit_cases normal_run,fluid_ends_early,repeated_window,out_of_order_repeat)
if(TARGET structure_rigid)
  add_test(NAME test_conformance_structure_rigid_implicit
    COMMAND fsi_conformance --jobs 4 --only ${_implicit_cases} --peer $<TARGET_FILE:structure_rigid>
            ${CMAKE_CURRENT_SOURCE_DIR}/cases/free_block.toml --set coupling.scheme=implicit
            --out ${PROJECT_BINARY_DIR}/test_out/conformance/structure_rigid_implicit)
  set_tests_properties(test_conformance_structure_rigid_implicit PROPERTIES LABELS integration
                       TIMEOUT 120)
endif()
if(TARGET structure_fem)
  add_test(NAME test_conformance_structure_fem_implicit
    COMMAND fsi_conformance --jobs 4 --only ${_implicit_cases} --peer $<TARGET_FILE:structure_fem>
            ${CMAKE_CURRENT_SOURCE_DIR}/cases/fem_beam.toml --set coupling.scheme=implicit
            --out ${PROJECT_BINARY_DIR}/test_out/conformance/structure_fem_implicit)
  set_tests_properties(test_conformance_structure_fem_implicit PROPERTIES LABELS integration
                       TIMEOUT 120)
endif()

# Issue 20: the coupling library as an installed package (test_package.py): installed into a
# temporary prefix, examples/ built there as a separate CMake project, each example run and put
# through `fsi conformance`; the Python floating block against structure_rigid's draft.
set(_pkg_work ${PROJECT_BINARY_DIR}/test_out/package)
# `conformance` puts the examples (C++, C, Python, and Fortran where gfortran is) through
# `fsi conformance` side by side: one ctest slot for about the time of the slowest.
set(_pkg_steps install examples conformance)
if(TARGET fluid_mps AND TARGET structure_rigid)
  list(APPEND _pkg_steps floating)
endif()
foreach(_step ${_pkg_steps})
  add_test(NAME test_package_${_step}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_package.py ${_step}
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${_pkg_work})
  # TIMEOUT above test_package.py's own 300 s bound on each command it runs.
  set_tests_properties(test_package_${_step} PROPERTIES LABELS integration TIMEOUT 360)
  if(_step STREQUAL "install")
    set_tests_properties(test_package_install PROPERTIES FIXTURES_SETUP fsi_package)
  else()
    set_tests_properties(test_package_${_step} PROPERTIES FIXTURES_REQUIRED fsi_package)
  endif()
endforeach()
