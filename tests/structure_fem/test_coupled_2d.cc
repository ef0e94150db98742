// The plane (dimension = 2) wire contract with real processes over ipc:// (PROTOCOL.md version 3):
//   - a 2D structure_fem plate coupled to the stand-in fluid fsi_fluid_peer through `fsi run`:
//     it declares quadrilaterals of 4 nodes, the force the fluid sent is the force it applied
//     (to round-off, with no y component), and the nodes stay on y = 0;
//   - a 2D peer and a 3D peer refuse each other at the handshake, in both directions, each side
//     exiting non-zero with one line that names both dimensions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.hpp"  // tests/coupling: processes, CSV and JSON helpers

using namespace fsi::test;

namespace {

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// The 2D plate of cases/dam_break_elastic_2d (coarse: 2 x 8 Q1 cells) as a coupled case.
std::string write_case(const std::string& dir, int dimension, double end_time) {
  const std::string path = dir + "/case.toml";
  std::ofstream c(path);
  c << "dimension = " << dimension << "\nend_time = " << end_time
    << "\ngravity = [0.0, 0.0, 0.0]\n[fluid]\n[structure]\nsolver = \"fem\"\nelement_order = 1\n"
    << "youngs_modulus = 1.0e6\npoisson_ratio = 0.0\ndensity = 2500.0\nfixed = [\"z-\"]\n"
    << "wetted = [\"x-\", \"x+\", \"z+\"]\n[structure.geometry]\n"
    << (dimension == 2 ? "size = [0.012, 0.080]\ncells = [2, 8]\n"
                       : "size = [0.012, 0.146, 0.080]\ncells = [2, 1, 8]\n")
    << "[coupling]\nheartbeat_interval = 0.2\npeer_timeout = 2.0\nconnect_timeout = 10.0\n"
    << "step_timeout = 30.0\n[output]\ninterval = 0.0\ntimeseries_interval = 0.0\n";
  return path;
}

std::string last_line(const std::string& path) {
  std::string last;
  for (const auto& l : lines(path))
    if (!l.empty()) last = l;
  return last;
}

}  // namespace

TEST(CoupledPlane, PlateDeclaresQuadrilateralsAndAppliesTheForceTheFluidSent) {
  const std::string dir = out_dir("fem_plane_conservation");
  const std::string cs = write_case(dir, 2, 0.05);
  setenv("FSI_FLUID_EXE", bin("fsi_fluid_peer").c_str(), 1);
  setenv("FSI_FLUID_ARGS", "--force random --scale 0.01 --seed 3", 1);
  Process p = start({bin("fsi"), "run", cs, "--out", dir + "/run"}, dir + "/run.log");
  unsetenv("FSI_FLUID_EXE");
  unsetenv("FSI_FLUID_ARGS");
  ASSERT_EQ(wait(p, 60), 0) << slurp(p.log);
  const std::string s = slurp(dir + "/run/structure/summary.json");
  EXPECT_EQ(json_number(s, "dimension"), 2);
  EXPECT_TRUE(contains(s, "per_metre_of_depth")) << s;
  // Every cell touches a wetted edge of the 2 x 8 plate: 16 quadrilaterals on 27 nodes.
  EXPECT_EQ(json_number(s, "interface_cells"), 16);
  EXPECT_EQ(json_number(s, "interface_nodes"), 27);
  EXPECT_TRUE(contains(slurp(p.log), "16 cells")) << slurp(p.log);
  const auto sent = csv(dir + "/run/fluid/forces_sent.csv");  // step,t,dt,fluid_steps,Fx,Fy,Fz
  const auto applied = csv(dir + "/run/structure/coupling_forces.csv");  // ...,substeps,F
  ASSERT_GT(sent.size(), 10u);
  ASSERT_EQ(sent.size(), applied.size());
  double largest = 0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i][1], applied[i][1]);  // T^n, bit for bit
    EXPECT_EQ(sent[i][2], applied[i][2]);  // window
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(sent[i][4 + d], applied[i][5 + d], 1e-14);
    EXPECT_EQ(applied[i][6], 0.0);  // a plane fluid pushes in the x-z plane only
    largest = std::max(largest, std::abs(applied[i][5]));
  }
  EXPECT_GT(largest, 1e-4);  // the forces were not all zero
}

TEST(CoupledPlane, TwoDimensionalAndThreeDimensionalPeersRefuseEachOther) {
  // Both directions: a 3D structure with a 2D fluid, a 2D structure with a 3D fluid. The fluid
  // reads the structure's case with --set dimension=...: the case hashes then differ too, and
  // the refusal names every difference on its one line, the dimensions first.
  for (const int structure_dim : {3, 2}) {
    const int fluid_dim = 5 - structure_dim;
    const std::string dir = out_dir("fem_dimension_mismatch_" + std::to_string(structure_dim));
    const std::string cs = write_case(dir, structure_dim, 0.02);
    const std::string ep = ipc_endpoint("femdim" + std::to_string(structure_dim));
    Process fluid = start({bin("fsi_fluid_peer"), cs, "--out", dir + "/fluid", "--endpoint", ep,
                           "--set", "dimension=" + std::to_string(fluid_dim)},
                          dir + "/fluid.log");
    Process structure =
        start({bin("structure_fem"), cs, "--out", dir + "/structure", "--endpoint", ep},
              dir + "/structure.log");
    const int rs = wait(structure, 30), rf = wait(fluid, 30);
    EXPECT_EQ(rs, 1) << slurp(structure.log);
    EXPECT_EQ(rf, 1) << slurp(fluid.log);
    const std::string sd = std::to_string(structure_dim) + "D",
                      fd = std::to_string(fluid_dim) + "D";
    for (const auto& log : {structure.log, fluid.log}) {
      const std::string l = last_line(log);
      EXPECT_TRUE(contains(l, "dimension")) << l;
      EXPECT_TRUE(contains(l, "structure (structure_fem) is " + sd)) << l;
      EXPECT_TRUE(contains(l, "fluid (fsi_fluid_peer) is " + fd)) << l;
    }
  }
}
