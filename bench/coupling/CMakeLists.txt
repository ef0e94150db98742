# bench_coupling: round trip of one exchange (3,200 and 30,000 nodes, tcp:// and ipc://).
#   build/bin/bench_coupling --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#   build/bin/bench_coupling --benchmark_filter=Paired --benchmark_repetitions=5  (ours vs raw)
#   build/bin/bench_coupling --iterations=N ...  (exactly N per benchmark, for perf stat / strace)
add_executable(bench_coupling bench_coupling.cc)
target_link_libraries(bench_coupling PRIVATE fsi_coupling benchmark::benchmark PkgConfig::ZMQ)
target_include_directories(bench_coupling SYSTEM PRIVATE ${CPPZMQ_INCLUDE_DIR})
fsi_warnings(bench_coupling)
