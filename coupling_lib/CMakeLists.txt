# coupling_lib: what every solver process shares.
#   fsi_runtime      case files, command line, CSV / JSON output, progress (no third-party headers
#                    in its public interface; toml++ stays inside case_file.cc)
#   fsi_point_frames HDF5 + XDMF point-cloud frames (serial HDF5: never link into structure_fem)
#   fsi_coupling     the ZeroMQ staggered co-simulation transport (see interface/PROTOCOL.md)
add_library(fsi_runtime STATIC src/case_file.cc src/cli.cc src/error.cc src/output.cc)
target_include_directories(fsi_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_runtime PRIVATE tomlplusplus::tomlplusplus)
fsi_warnings(fsi_runtime)

add_library(fsi_point_frames STATIC src/point_frames.cc)
target_include_directories(fsi_point_frames PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_point_frames PUBLIC fsi_runtime PRIVATE PkgConfig::HDF5S)
fsi_warnings(fsi_point_frames)

