# Coupling tests: the wire contract and settings (unit), structure_rigid's physics (unit), and
# real processes over real ZeroMQ on 127.0.0.1 and ipc:// (integration).
fsi_add_gtest(test_coupling_wire
  SOURCES test_wire.cc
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
