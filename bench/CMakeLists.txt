# Google Benchmark programs, bench/<part>/, built into build/bin/bench_*.
# Speed is measured here (and in each scene's summary.json), never asserted in a test.
fsi_add_part_dirs(${CMAKE_CURRENT_SOURCE_DIR})
