// structure_rigid and the stand-in fluid exchange over real ZeroMQ: every array arrives bit for
// bit and in order, the force the structure applies is the force the fluid sent, and the time
// bookkeeping of adaptive steps, exchange windows and subcycling is exact.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

using namespace fsi::test;

namespace {

// Each side's trace lists every data message with a hash of its payload; one side's "sent" must
// be the other's "received", same type, step, time, dt, size and hash, in the same order.
void expect_traces_mirror(const std::string& a_path, const std::string& b_path, int exchanges) {
  const auto a = lines(a_path), b = lines(b_path);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 3u);
  int states = 0, forces = 0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    auto fa = split(a[i]), fb = split(b[i]);
    ASSERT_EQ(fa.size(), 7u);
    ASSERT_EQ(fb.size(), 7u);
    EXPECT_NE(fa[0], fb[0]) << "line " << i;  // sent <-> received
    for (int k = 1; k < 7; ++k)
      EXPECT_EQ(fa[k], fb[k]) << "line " << i << ": " << a[i] << " | " << b[i];
    if (fa[1] == "state") {
      EXPECT_EQ(std::stoi(fa[2]), states) << "states in order";
      ++states;
    }
    if (fa[1] == "forces") {
      EXPECT_EQ(std::stoi(fa[2]), forces) << "forces in order";
      ++forces;
    }
  }
  EXPECT_EQ(forces, exchanges);
  EXPECT_EQ(states, exchanges + 1);  // the final state at end_time closes the run
}

class Exchange : public ::testing::TestWithParam<std::string> {};

TEST_P(Exchange, ThousandStepsArriveBitIdenticalInOrderAndForcesAreConserved) {
  const std::string transport = GetParam();
  const std::string ep = transport == "tcp" ? "tcp://127.0.0.1:" + std::to_string(free_port())
                                            : ipc_endpoint("exchange");
  Pair p = start_pair("exchange_" + transport, plate_case(), ep,
                      {"--force", "random", "--scale", "3.5", "--dt", "1e-3", "--jitter", "0"});
  EXPECT_EQ(wait(p.structure, 60), 0) << slurp(p.structure.log);
  EXPECT_EQ(wait(p.fluid, 10), 0) << slurp(p.fluid.log);
  expect_traces_mirror(p.structure_out() + "/coupling_trace.csv",
                       p.fluid_out() + "/coupling_trace.csv", 1000);

  // Conservation: per exchange, the total force the fluid sent (summed in node order, written
  // with 17 digits) equals the total the structure applied (timeseries.csv, 9 digits).
  const auto sent = csv(p.fluid_out() + "/forces_sent.csv");
  const auto applied = csv(p.structure_out() + "/timeseries.csv");
  ASSERT_EQ(sent.size(), 1000u);
  ASSERT_EQ(applied.size(), 1001u);  // plus the initial state
  double biggest = 0;
  for (std::size_t n = 0; n < sent.size(); ++n) {
    EXPECT_EQ(sent[n][0], static_cast<double>(n));
    for (int d = 0; d < 3; ++d) {
      const double s = sent[n][4 + d], a = applied[n + 1][7 + d];
      EXPECT_NEAR(a, s, 5.1e-9 * std::abs(s) + 1e-12) << "exchange " << n << " component " << d;
      biggest = std::max(biggest, std::abs(s));
    }
    EXPECT_NEAR(applied[n + 1][0], sent[n][1] + sent[n][2], 1e-12);  // t^{n+1} = t^n + dt
  }
  EXPECT_GT(biggest, 1.0);  // the random forces are not all zero
  const std::string summary = slurp(p.structure_out() + "/summary.json");
  EXPECT_EQ(json_number(summary, "exchanges"), 1000);
  EXPECT_EQ(json_number(summary, "interface_nodes"), 882);
}

INSTANTIATE_TEST_SUITE_P(Transports, Exchange, ::testing::Values("ipc", "tcp"));

TEST(ExchangeWindows, FreeFallIsExactAcrossAdaptiveStepsWindowsAndSubsteps) {
  // No fluid force: the block falls z = z0 - g t^2 / 2 exactly (velocity Verlet is exact for a
  // constant force), whatever the adaptive fluid steps, 4-step windows and 1 ms substeps do.
  Pair p = start_pair("free_fall", block_case(), ipc_endpoint("fall"),
                      {"--force", "zero", "--dt", "7e-4", "--jitter", "0.4"},
                      {"structure.max_substep=1e-3"});
  EXPECT_EQ(wait(p.structure, 60), 0) << slurp(p.structure.log);
  EXPECT_EQ(wait(p.fluid, 10), 0) << slurp(p.fluid.log);
  const std::string s = slurp(p.structure_out() + "/summary.json");
  const double T = json_number(s, "end_time_reached");
  EXPECT_NEAR(T, 0.5, 1e-12);
  EXPECT_NEAR(json_number(s, "final_point", 2), 1.0 - 0.5 * 9.8 * T * T, 1e-9);
  EXPECT_NEAR(json_number(s, "final_velocity", 2), -9.8 * T, 1e-9);
  EXPECT_EQ(json_number(s, "final_point", 0), 0.0);  // x is not free
  const std::string f = slurp(p.fluid_out() + "/summary.json");
  const double exchanges = json_number(s, "exchanges"), fluid_steps = json_number(f, "fluid_steps");
  EXPECT_NEAR(fluid_steps / exchanges, 4.0,
              0.05);  // exchange_every = 4 (the last window is cut at end_time)
  EXPECT_GT(json_number(s, "substeps"), exchanges);  // windows of ~2.8 ms in 1 ms substeps
  expect_traces_mirror(p.structure_out() + "/coupling_trace.csv",
                       p.fluid_out() + "/coupling_trace.csv", static_cast<int>(exchanges));
}

TEST(ExchangeWindows, PlaneBlockMovesInTheXzPlaneWithTheImpulseTheFluidSent) {
  // dimension = 2: the block's section (0.2 x 0.1 m, 1 m deep: 10 kg per metre) free in x, z
  // and ry ("all" in a plane scene) under random forces (none along y) and gravity:
  // m v(T) = impulse + m g T in x and z, and nothing leaves the plane.
  Pair p = start_pair(
      "plane_impulse", block_case(), ipc_endpoint("plane"),
      {"--force", "random", "--scale", "0.5", "--dt", "1e-3", "--jitter", "0.3"},
      {"dimension=2", "structure.free_dofs=\"all\"", "coupling.exchange_every=3", "end_time=0.2"});
  EXPECT_EQ(wait(p.structure, 60), 0) << slurp(p.structure.log);
  EXPECT_EQ(wait(p.fluid, 10), 0) << slurp(p.fluid.log);
  double ix = 0, iy = 0, iz = 0;
  for (const auto& r : csv(p.fluid_out() + "/forces_sent.csv"))
    ix += r[4] * r[2], iy += r[5] * r[2], iz += r[6] * r[2];
  EXPECT_EQ(iy, 0.0);
  const std::string s = slurp(p.structure_out() + "/summary.json");
  EXPECT_EQ(json_number(s, "dimension"), 2);
  const double m = json_number(s, "mass_kg"), T = json_number(s, "end_time_reached");
  EXPECT_NEAR(m, 500 * 0.2 * 0.1, 1e-9);
  EXPECT_NEAR(json_number(s, "interface_cells"), 8, 0);  // 4 x 2 squares of 0.05 m
  EXPECT_GT(std::abs(ix), 1e-4);
  EXPECT_NEAR(m * json_number(s, "final_velocity", 0), ix, 1e-8 * std::abs(ix) + 1e-12);
  EXPECT_NEAR(m * json_number(s, "final_velocity", 2), iz - m * 9.8 * T, 1e-8 * m * 9.8 * T);
  EXPECT_EQ(json_number(s, "final_velocity", 1), 0.0);
  EXPECT_EQ(json_number(s, "final_point", 1), 0.0);
  // Rotation about y only: the random nodal forces turn it, wx and wz stay zero.
  const auto rows = csv(p.structure_out() + "/timeseries.csv");  // ... angle, wx, wy, wz, ...
  ASSERT_GT(rows.size(), 10u);
  double wy = 0;
  for (const auto& r : rows) {
    EXPECT_EQ(r[14], 0.0);
    EXPECT_EQ(r[16], 0.0);
    wy = std::max(wy, std::abs(r[15]));
  }
  EXPECT_GT(wy, 0.0);
  EXPECT_TRUE(slurp(p.structure_out() + "/nodes.xdmf").find("Quadrilateral") != std::string::npos);
}

TEST(ExchangeWindows, MomentumEqualsTheImpulseTheFluidSent) {
  // Weightless block under random forces: m v(T) = sum of F_z dt over the windows.
  Pair p = start_pair("impulse", block_case(), ipc_endpoint("impulse"),
                      {"--force", "random", "--scale", "0.5", "--dt", "1e-3", "--jitter", "0.3"},
                      {"gravity=[0.0, 0.0, 0.0]", "coupling.exchange_every=3"});
  EXPECT_EQ(wait(p.structure, 60), 0) << slurp(p.structure.log);
  EXPECT_EQ(wait(p.fluid, 10), 0) << slurp(p.fluid.log);
  double impulse = 0;
  for (const auto& r : csv(p.fluid_out() + "/forces_sent.csv")) impulse += r[6] * r[2];
  const std::string s = slurp(p.structure_out() + "/summary.json");
  const double m = json_number(s, "mass_kg");
  EXPECT_NEAR(m, 500 * 0.2 * 0.2 * 0.1, 1e-9);
  EXPECT_GT(std::abs(impulse), 1e-4);
  EXPECT_NEAR(m * json_number(s, "final_velocity", 2), impulse, 1e-8 * std::abs(impulse) + 1e-12);
}

}  // namespace
