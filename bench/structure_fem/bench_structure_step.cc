// Wall time per explicit step of the dam-break obstacle of the seed (0.012 x 0.146 x 0.080 m,
// 3 x 37 x 20 = 2,220 hexahedra), St. Venant-Kirchhoff, Q1 and Q2, on one core, from the
// cantilever scene's case file. Target (issue 4): under 2 ms per Q1 step.
//   build/bin/bench_structure_fem
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "structure_fem/discretization.hpp"
#include "structure_fem/elastic_body.hpp"
#include "structure_fem/internal_force.hpp"

namespace {

fsi::fem::ElasticBody obstacle(int order, const std::string& material) {
  return fsi::fem::ElasticBody(
      fsi::CaseFile::load(std::string(FSI_SOURCE_DIR) + "/cases/cantilever/cantilever.toml",
                          {"structure.element_order=" + std::to_string(order),
                           "structure.material=\"" + material + "\""}));
}

// One explicit step: internal force, lumped-mass update, work bookkeeping.
void BM_ExplicitStep(benchmark::State& state) {
  const int order = int(state.range(0));
  auto body = obstacle(order, state.range(1) ? "saint_venant_kirchhoff" : "linear_elastic");
  const double dt = body.stable_time_step();
  for (auto _ : state) body.advance(body.stable_time_step());
  state.counters["cells"] = double(body.n_cells());
  state.counters["nodes"] = double(body.n_nodes());
  state.counters["dt_us"] = dt * 1e6;
  // Cost of one simulated second of the structure alone.
  state.counters["steps_per_sim_s"] = 1.0 / dt;
}
BENCHMARK(BM_ExplicitStep)
    ->ArgsProduct({{1, 2}, {1, 0}})
    ->ArgNames({"order", "svk"})
    ->Unit(benchmark::kMillisecond);

// The internal-force element loop alone (the bulk of a step), on the same mesh.
void BM_InternalForce(benchmark::State& state) {
  fsi::fem::GeometrySpec g;
  g.size = {{0.012, 0.146, 0.080}};
  g.cells = {{3, 37, 20}};
  g.degree = int(state.range(0));
  fsi::fem::Discretization disc(g);
  const auto& mesh = disc.mesh();
  const auto mat = fsi::fem::make_material("saint_venant_kirchhoff", 1e6, 0.0);
  std::vector<double> u(3 * mesh.n_nodes), f(3 * mesh.n_nodes);
  for (std::size_t n = 0; n < mesh.n_nodes; ++n) u[3 * n] = 0.01 * mesh.X[3 * n + 2];  // a shear
  for (auto _ : state) {
    fsi::fem::internal_force(mesh, *mat, u.data(), f.data());
    benchmark::DoNotOptimize(f.data());
  }
  const double qp = double(mesh.n_cells) * mesh.qp_per_cell;
  state.counters["gauss_points_per_s"] =
      benchmark::Counter(qp, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_InternalForce)->Arg(1)->Arg(2)->ArgName("order")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
