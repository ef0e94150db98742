# bench_coupling: round trip of one exchange (3,200 and 30,000 nodes, tcp:// and ipc://).
#   build/bin/bench_coupling --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#   build/bin/bench_coupling --benchmark_filter=Paired --benchmark_repetitions=5  (ours vs raw)
#   build/bin/bench_coupling --iterations=N ...  (exactly N per benchmark, for perf stat / strace)
add_executable(bench_coupling bench_coupling.cc)
target_link_libraries(bench_coupling PRIVATE fsi_coupling benchmark::benchmark PkgConfig::ZMQ)
target_include_directories(bench_coupling SYSTEM PRIVATE ${CPPZMQ_INCLUDE_DIR})
fsi_warnings(bench_coupling)

# Issue 20: one exchange's round trip from Python (fsi_coupling, ctypes over the C API) against
# C++ (the C++ and C APIs), against the same echo fluid: bench/coupling/bench_roundtrip.sh.
add_executable(bench_roundtrip_fluid bench_roundtrip_fluid.cc)
target_link_libraries(bench_roundtrip_fluid PRIVATE fsi_coupling fsi_runtime)
fsi_warnings(bench_roundtrip_fluid)
add_executable(bench_roundtrip_structure bench_roundtrip_structure.cc)
target_link_libraries(bench_roundtrip_structure PRIVATE fsi_coupling fsi_runtime)
fsi_warnings(bench_roundtrip_structure)
# The Python side loads the shared library from the build tree (build/python/fsi_coupling).
add_dependencies(bench_roundtrip_structure fsi_coupling_shared)
