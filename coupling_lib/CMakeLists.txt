# coupling_lib: what every solver process shares.
#   fsi_runtime      case files, command line, CSV / JSON output, progress (no third-party headers
#                    in its public interface; toml++ stays inside case_file.cc)
#   fsi_point_frames HDF5 + XDMF point-cloud frames and checkpoints (serial HDF5: never link into
#                    structure_fem)
#   fsi_coupling     the ZeroMQ staggered co-simulation transport (see interface/PROTOCOL.md)
add_library(fsi_runtime STATIC src/case_file.cc src/cli.cc src/error.cc src/output.cc)
target_include_directories(fsi_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_runtime PRIVATE tomlplusplus::tomlplusplus)
fsi_warnings(fsi_runtime)

add_library(fsi_point_frames STATIC src/point_frames.cc src/checkpoint.cc)
# Checkpoints record the version that wrote them; another version's are refused.
target_compile_definitions(fsi_point_frames PRIVATE FSI_PROGRAM_VERSION="${PROJECT_VERSION}")
target_include_directories(fsi_point_frames PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_point_frames PUBLIC fsi_runtime PRIVATE PkgConfig::HDF5S)
fsi_warnings(fsi_point_frames)


# fsi_coupling: the ZeroMQ transport, handshake and staggered-step endpoints (interface/PROTOCOL.md).
# Its public headers (fsi/coupling/*.hpp) include no ZeroMQ header: a solver links it and calls
# StructureEndpoint / FluidEndpoint.
add_library(fsi_coupling STATIC
  src/coupling/settings.cc src/coupling/channel.cc src/coupling/layout.cc
  src/coupling/force_window.cc src/coupling/structure_endpoint.cc src/coupling/fluid_endpoint.cc)
target_include_directories(fsi_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(fsi_coupling SYSTEM PRIVATE ${CPPZMQ_INCLUDE_DIR})
target_link_libraries(fsi_coupling PUBLIC fsi_runtime fsi_interface Threads::Threads
  PRIVATE PkgConfig::ZMQ)
fsi_warnings(fsi_coupling)

# fsi_fluid_peer: a stand-in fluid that speaks the protocol with deterministic forces (tests,
# and trying a structure solver without fluid_mps).
add_executable(fsi_fluid_peer tools/fsi_fluid_peer.cc)
target_link_libraries(fsi_fluid_peer PRIVATE fsi_coupling fsi_runtime)
fsi_warnings(fsi_fluid_peer)

# fsi: the launcher (fsi run CASE.toml).
add_executable(fsi launcher/fsi.cc launcher/process.cc launcher/scene_index.cc)
target_include_directories(fsi PRIVATE launcher)
target_link_libraries(fsi PRIVATE fsi_coupling fsi_runtime fsi_point_frames)  # + checkpoint listing
fsi_warnings(fsi)
