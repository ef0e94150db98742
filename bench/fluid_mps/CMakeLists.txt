# Pair evaluations per second of the fluid passes (number density, pressure gradient) on a 3D
# lattice of about 100,000 particles, single- and multi-resolution, 1 and 2 threads.
add_executable(bench_fluid_mps bench_fluid_passes.cc)
target_link_libraries(bench_fluid_mps PRIVATE fluid_mps_core benchmark::benchmark)
fsi_native(bench_fluid_mps)  # build with -DFSI_NATIVE=ON to time the native core
fsi_warnings(bench_fluid_mps)
