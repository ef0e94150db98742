// Pair evaluations per second per core of the fluid solver's passes.
//   build/bin/bench_fluid_mps                      all cases
//   build/bin/bench_fluid_mps --benchmark_filter=Density
//   build/bin/bench_fluid_mps --benchmark_filter=ListBuildWithWalls   (tank + moving plate)
// Counters: pairs_per_s (all threads) and pairs_per_s_per_thread. A "pair evaluation" is one
// entry of the candidate list visited by a pass (for a fine particle next to a coarse one the 8
// virtual points of Eq. 14-15 count as one pair).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <memory>

#include "mps/hex_body.hpp"
#include "mps/shapes.hpp"
#include "mps/solver.hpp"

namespace {

// 46^3 = 97,336 particles of 10 mm in a cube; multi-resolution: the lower half at 20 mm
// (a 2:1 interface across the middle), about the same number of particles in a larger box.
std::unique_ptr<mps::Solver> make_lattice(bool multires, bool corrected = false) {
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
  prm.gradient_correction = corrected;
  auto s = std::make_unique<mps::Solver>(prm, p, std::vector<mps::WallInfo>{}, mps::GhostCells{});
  s->build_lists();
  s->number_density_pass();  // pressures for the gradient pass
  return s;
}

mps::Solver& lattice(bool multires, bool corrected = false) {
  static std::unique_ptr<mps::Solver> cache[2][2];
  auto& s = cache[multires][corrected];
  if (!s) s = make_lattice(multires, corrected);
  return *s;
}

void report(benchmark::State& st, std::size_t pairs, int threads) {
  st.counters["particles"] = static_cast<double>(lattice(st.range(0)).particles().size());
  st.counters["pairs_per_s"] =
      benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kIsIterationInvariantRate);
  st.counters["pairs_per_s_per_thread"] = benchmark::Counter(
      static_cast<double>(pairs) / threads, benchmark::Counter::kIsIterationInvariantRate);
}

void Density(benchmark::State& st) {  // third argument 1: also the corrective matrix
  auto& s = lattice(st.range(0), st.range(2));
  const int threads = static_cast<int>(st.range(1));
  omp_set_num_threads(threads);
  std::size_t pairs = 0;
  for (auto _ : st) pairs = s.number_density_pass();
  report(st, pairs, threads);
}

// Third argument: 1 = the corrected gradient (fluid.pressure_gradient = "corrected"), its
// corrective-matrix pass included.
void PressureGradient(benchmark::State& st) {
  auto& s = lattice(st.range(0), st.range(2));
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

// The dam-break-elastic slice's wall set-up at the seed's spacings: 4.06 mm water (multi: the
// upper half at 8.11 mm) in a 23.5 mm thick tank of 8.11 mm cells (the fine level sees them split
// 2 x 2 x 2), with a 12 mm plate of 3 x 4 x 20 hexahedra at the water's edge. Each iteration
// moves the plate and rebuilds both lists: the static tank's points are not re-split.
struct WallScene {
  std::unique_ptr<mps::Solver> solver;
  int body = -1;
  std::vector<double> nodes;
};

WallScene make_wall_scene(bool multires) {
  const double lf = 0.0040555, lc = 0.008111, depth = 0.016222;
  mps::Particles p;
  for (double z = 0.5 * lf; z < 0.146; z += lf)
    for (double y = 0.5 * lf; y < depth; y += lf)
      for (double x = 0.5 * lf; x < 0.284; x += lf) p.add(x, y, z, lf);
  const double l2 = multires ? lc : lf;
  for (double z = 0.146 + 0.5 * l2; z < 0.292; z += l2)
    for (double y = 0.5 * l2; y < depth; y += l2)
      for (double x = 0.5 * l2; x < 0.284; x += l2) p.add(x, y, z, l2);
  mps::GhostCells cells;
  mps::TankShape({0.0, 0.0, 0.0}, {0.584, depth, 1.168}, 0.023522).voxelise(lc, 0, cells);
  mps::SolverParams prm;
  prm.sound_speed = 24.0;
  WallScene w;
  w.solver = std::make_unique<mps::Solver>(
      prm, p, std::vector<mps::WallInfo>{{"tank", false, false}}, cells);
  std::vector<std::uint32_t> hexes;
  mps::box_hexahedra({0.292, 0.0, 0.0}, {0.012, depth, 0.08}, {3, 4, 20}, w.nodes, hexes);
  w.body = w.solver->add_hex_body("plate", true, w.nodes, hexes);
  w.solver->build_lists();
  return w;
}

WallScene& wall_scene(bool multires) {
  static WallScene single, multi;
  auto& w = multires ? multi : single;
  if (!w.solver) w = make_wall_scene(multires);
  return w;
}

void ListBuildWithWalls(benchmark::State& st) {
  auto& w = wall_scene(st.range(0));
  omp_set_num_threads(static_cast<int>(st.range(1)));
  std::vector<double> x = w.nodes, v(x.size(), 0.0);
  int it = 0;
  for (auto _ : st) {
    const double bend = 1e-4 * (it++ % 10);  // the plate's top moves by up to 1 mm
    for (std::size_t q = 0; q < x.size(); q += 3) x[q] = w.nodes[q] + bend * w.nodes[q + 2] / 0.08;
    w.solver->set_body_state(w.body, x, v);
    w.solver->build_lists();
  }
  st.counters["particles"] = static_cast<double>(w.solver->particles().size());
  st.counters["wall_points"] = static_cast<double>(w.solver->wall_points());
  st.counters["fluid_pairs"] = static_cast<double>(w.solver->fluid_list().pairs());
  st.counters["wall_pairs"] = static_cast<double>(w.solver->wall_list().pairs());
}

}  // namespace

// Arguments: {multi-resolution (0/1), threads[, corrected gradient (0/1)]}.
BENCHMARK(Density)
    ->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(PressureGradient)
    ->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(ListBuild)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(ListBuildWithWalls)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// One whole step (lists kept as the solver keeps them, every pass, shifting) of water at rest in
// a tank: 40 x 20 x 30 = 24,000 particles of 10 mm on 10 mm cells, the seed scheme (arg 0) or
// the enhanced one (arg 1: continuity density, Fourtakas diffusion, Lind shifting, corrected
// gradient, normal wall terms). The ratio of the two is the enhanced scheme's cost per step at
// equal particles (fluid_mps/README.md, "Schemes").
void Step(benchmark::State& st) {
  const bool enhanced = st.range(0) != 0;
  const int threads = static_cast<int>(st.range(1));
  omp_set_num_threads(threads);
  const double l = 0.01;
  mps::Particles p;
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 40; ++i) p.add((i + 0.5) * l, (j + 0.5) * l, (k + 0.5) * l, l);
  mps::GhostCells cells;
  mps::TankShape({0.0, 0.0, 0.0}, {0.4, 0.2, 0.4}, 0.03).voxelise(l, 0, cells);
  mps::SolverParams prm;
  prm.sound_speed = 20.0;
  prm.artificial_viscosity = 0.005;
  if (enhanced) {
    prm.density_model = mps::SolverParams::DensityModel::Continuity;
    prm.density_diffusion = mps::SolverParams::DensityDiffusion::Fourtakas;
    prm.shifting = mps::SolverParams::Shifting::Lind;
    prm.gradient_correction = true;
    prm.wall_normal_terms = true;
  }
  mps::Solver s(prm, p, {{"tank", true, false}}, cells);
  for (int k = 0; k < 20; ++k) s.step();  // past the first list builds
  const auto pairs0 = s.pair_evaluations();
  for (auto _ : st) s.step();
  st.counters["particles"] = static_cast<double>(s.particles().size());
  st.counters["pairs_per_s_per_thread"] = benchmark::Counter(
      static_cast<double>(s.pair_evaluations() - pairs0) / threads, benchmark::Counter::kIsRate);
}
BENCHMARK(Step)->ArgsProduct({{0, 1}, {1}})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
