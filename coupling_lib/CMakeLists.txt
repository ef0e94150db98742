# coupling_lib: what every solver process shares.
#   fsi_runtime      case files, command line, CSV / JSON output, progress (no third-party headers
#                    in its public interface; toml++ stays inside case_file.cc)
#   fsi_point_frames HDF5 + XDMF point-cloud frames and checkpoints (serial HDF5: never link into
#                    structure_fem)
#   fsi_coupling     the ZeroMQ staggered co-simulation transport (see interface/PROTOCOL.md)
#   fsi_coupling_shared  libfsi_coupling.so: runtime + coupling + the C API (fsi_coupling.h), the
#                    library `cmake --install` ships for solvers outside this tree (docs/package.md)
# The in-tree solvers link the static libraries (one self-contained executable each, nothing to
# find at run time); the shared library is built from the same object files, so both are one code.

# The protocol version, read from its one definition (protocol.hpp), for the C header
# (fsi_coupling_version.h, generated), the CMake package and the pkg-config file. CMake reads
# protocol.hpp again whenever it changes.
set(_fsi_protocol_hpp ${PROJECT_SOURCE_DIR}/interface/include/fsi_interface/protocol.hpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_fsi_protocol_hpp})
file(STRINGS ${_fsi_protocol_hpp} _fsi_pv REGEX "kProtocolVersion = [0-9]+")
string(REGEX REPLACE ".*kProtocolVersion = ([0-9]+).*" "\\1" FSI_PROTOCOL_VERSION "${_fsi_pv}")
configure_file(cmake/fsi_coupling_version.h.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/fsi_coupling_version.h @ONLY)

set(FSI_RUNTIME_SOURCES src/case_file.cc src/cli.cc src/dimension.cc src/error.cc src/output.cc
  src/motion_table.cc src/stop_signal.cc)
add_library(fsi_runtime_objects OBJECT ${FSI_RUNTIME_SOURCES})
target_include_directories(fsi_runtime_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_runtime_objects PRIVATE tomlplusplus::tomlplusplus)
fsi_warnings(fsi_runtime_objects)
add_library(fsi_runtime STATIC $<TARGET_OBJECTS:fsi_runtime_objects>)
target_include_directories(fsi_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_runtime PRIVATE tomlplusplus::tomlplusplus)

add_library(fsi_point_frames STATIC src/point_frames.cc src/checkpoint.cc)
# Checkpoints record the version that wrote them; another version's are refused.
target_compile_definitions(fsi_point_frames PRIVATE FSI_PROGRAM_VERSION="${PROJECT_VERSION}")
target_include_directories(fsi_point_frames PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_point_frames PUBLIC fsi_runtime PRIVATE PkgConfig::HDF5S)
fsi_warnings(fsi_point_frames)


# fsi_coupling: the ZeroMQ transport, handshake and staggered-step endpoints (interface/PROTOCOL.md).
# Its public headers (fsi/coupling/*.hpp) include no ZeroMQ header: a solver links it and calls
# StructureEndpoint / FluidEndpoint.
add_library(fsi_coupling_objects OBJECT
  src/coupling/settings.cc src/coupling/channel.cc src/coupling/layout.cc
  src/coupling/force_window.cc src/coupling/structure_endpoint.cc src/coupling/fluid_endpoint.cc
  src/coupling/window_iteration.cc
  src/coupling/c_api.cc)
target_include_directories(fsi_coupling_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/include)
target_include_directories(fsi_coupling_objects SYSTEM PRIVATE ${CPPZMQ_INCLUDE_DIR})
target_link_libraries(fsi_coupling_objects PUBLIC fsi_interface PRIVATE PkgConfig::ZMQ)
fsi_warnings(fsi_coupling_objects)
add_library(fsi_coupling STATIC $<TARGET_OBJECTS:fsi_coupling_objects>)
target_include_directories(fsi_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(fsi_coupling PUBLIC fsi_runtime fsi_interface Threads::Threads
  PRIVATE PkgConfig::ZMQ)

# The shared library for other solvers (C, C++, Python through ctypes, Fortran through
# iso_c_binding). SOVERSION is the ABI of fsi_coupling.h (FSI_COUPLING_ABI_VERSION): it changes
# only when a C declaration changes incompatibly, not with the protocol version, which a program
# asks for at run time (fsi_protocol_version()).
add_library(fsi_coupling_shared SHARED
  $<TARGET_OBJECTS:fsi_runtime_objects> $<TARGET_OBJECTS:fsi_coupling_objects>)
# The file is libfsi_coupling.so.ABI.MINOR.PATCH (the release's minor and patch), its SONAME
# libfsi_coupling.so.ABI.
set_target_properties(fsi_coupling_shared PROPERTIES
  OUTPUT_NAME fsi_coupling SOVERSION ${FSI_COUPLING_ABI_VERSION}
  VERSION ${FSI_COUPLING_ABI_VERSION}.${PROJECT_VERSION_MINOR}.${PROJECT_VERSION_PATCH}
  EXPORT_NAME fsi_coupling)
target_include_directories(fsi_coupling_shared PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/interface/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fsi_coupling_shared PUBLIC Threads::Threads
  PRIVATE PkgConfig::ZMQ tomlplusplus::tomlplusplus)
# The C++ API (std::string, std::vector in its signatures) needs C++17 from its users too.
target_compile_features(fsi_coupling_shared PUBLIC cxx_std_17)

# fsi_fluid_peer: a stand-in fluid that speaks the protocol with deterministic forces (tests,
# and trying a structure solver without fluid_mps).
add_executable(fsi_fluid_peer tools/fsi_fluid_peer.cc)
target_link_libraries(fsi_fluid_peer PRIVATE fsi_coupling fsi_runtime)
fsi_warnings(fsi_fluid_peer)

# fsi_conformance: drives a structure solver through the protocol's cases (fsi conformance).
add_executable(fsi_conformance tools/fsi_conformance.cc)
target_link_libraries(fsi_conformance PRIVATE fsi_coupling fsi_runtime)
fsi_warnings(fsi_conformance)

# fsi: the launcher (fsi run CASE.toml).
add_executable(fsi launcher/fsi.cc launcher/process.cc launcher/scene_index.cc)
target_include_directories(fsi PRIVATE launcher)
target_link_libraries(fsi PRIVATE fsi_coupling fsi_runtime fsi_point_frames)  # + checkpoint listing
fsi_warnings(fsi)

include(install.cmake)
