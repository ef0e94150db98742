# Wall time per explicit step of the seed's obstacle (2,220 hexahedra), Q1 and Q2, one core.
add_executable(bench_structure_fem bench_structure_step.cc)
target_link_libraries(bench_structure_fem PRIVATE structure_fem_core benchmark::benchmark)
target_compile_definitions(bench_structure_fem PRIVATE FSI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fsi_warnings(bench_structure_fem)
