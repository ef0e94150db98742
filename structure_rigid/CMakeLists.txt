# structure_rigid: the rigid-body structure solver (interface + coupling_lib only, no deal.II).
add_library(structure_rigid_core STATIC shapes.cc voxel_body.cc motion.cc water_entry.cc fitted_mesh.cc)
target_include_directories(structure_rigid_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(structure_rigid_core PUBLIC fsi_coupling fsi_runtime Eigen3::Eigen)
fsi_warnings(structure_rigid_core)

add_executable(structure_rigid main.cc)
target_link_libraries(structure_rigid PRIVATE structure_rigid_core fsi_point_frames)
fsi_warnings(structure_rigid)
