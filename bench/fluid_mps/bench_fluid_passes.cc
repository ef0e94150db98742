// Pair evaluations per second per core of the fluid solver's passes.
//   build/bin/bench_fluid_mps                      all cases
//   build/bin/bench_fluid_mps --benchmark_filter=Density
// Counters: pairs_per_s (all threads) and pairs_per_s_per_thread. A "pair evaluation" is one
// entry of the candidate list visited by a pass (for a fine particle next to a coarse one the 8
// virtual points of Eq. 14-15 count as one pair).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <memory>

#include "mps/solver.hpp"

namespace {

// 46^3 = 97,336 particles of 10 mm in a cube; multi-resolution: the lower half at 20 mm
// (a 2:1 interface across the middle), about the same number of particles in a larger box.
std::unique_ptr<mps::Solver> make_lattice(bool multires) {
  mps::Particles p;
  const double l = 0.01;
  if (!multires) {
    for (int k = 0; k < 46; ++k)
      for (int j = 0; j < 46; ++j)
        for (int i = 0; i < 46; ++i) p.add((i + 0.5) * l, (j + 0.5) * l, (k + 0.5) * l, l);
  } else {
    // 56 x 56 fine in the upper 28 layers, 28 x 28 coarse in the lower 14 layers (2l).
    for (int k = 0; k < 28; ++k)
      for (int j = 0; j < 56; ++j)
        for (int i = 0; i < 56; ++i) p.add((i + 0.5) * l, (j + 0.5) * l, 0.28 + (k + 0.5) * l, l);
    for (int k = 0; k < 14; ++k)
      for (int j = 0; j < 28; ++j)
        for (int i = 0; i < 28; ++i)
          p.add((i + 0.5) * 2 * l, (j + 0.5) * 2 * l, (k + 0.5) * 2 * l, 2 * l);
  }
  mps::SolverParams prm;
  prm.sound_speed = 20.0;
  auto s = std::make_unique<mps::Solver>(prm, p, std::vector<mps::WallInfo>{}, mps::GhostCells{});
  s->build_lists();
  s->number_density_pass();  // pressures for the gradient pass
  return s;
}

mps::Solver& lattice(bool multires) {
  static std::unique_ptr<mps::Solver> single, multi;
  auto& s = multires ? multi : single;
  if (!s) s = make_lattice(multires);
  return *s;
}

void report(benchmark::State& st, std::size_t pairs, int threads) {
  st.counters["particles"] = static_cast<double>(lattice(st.range(0)).particles().size());
  st.counters["pairs_per_s"] =
      benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kIsIterationInvariantRate);
  st.counters["pairs_per_s_per_thread"] = benchmark::Counter(
      static_cast<double>(pairs) / threads, benchmark::Counter::kIsIterationInvariantRate);
}

void Density(benchmark::State& st) {
  auto& s = lattice(st.range(0));
  const int threads = static_cast<int>(st.range(1));
  omp_set_num_threads(threads);
  std::size_t pairs = 0;
  for (auto _ : st) pairs = s.number_density_pass();
  report(st, pairs, threads);
}

void PressureGradient(benchmark::State& st) {
  auto& s = lattice(st.range(0));
  const int threads = static_cast<int>(st.range(1));
  omp_set_num_threads(threads);
  std::vector<double> gx, gy, gz;
  std::size_t pairs = 0;
  for (auto _ : st) {
    pairs = s.pressure_gradient_pass(gx, gy, gz);
    benchmark::DoNotOptimize(gx.data());
  }
  report(st, pairs, threads);
}

void ListBuild(benchmark::State& st) {
  auto& s = lattice(st.range(0));
  const int threads = static_cast<int>(st.range(1));
  omp_set_num_threads(threads);
  for (auto _ : st) s.build_lists();
  st.counters["pairs"] = static_cast<double>(s.fluid_list().pairs());
}

}  // namespace

// Arguments: {multi-resolution (0/1), threads}.
BENCHMARK(Density)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(PressureGradient)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(ListBuild)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
