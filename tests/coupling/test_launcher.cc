// fsi run: starts the processes a scene needs, prefixes their logs, stops the partner of a
// failed process, passes Ctrl-C on. The stand-in fluid plays fluid_mps (FSI_FLUID_EXE).
#include <gtest/gtest.h>

#include <cstdlib>

#include "test_support.hpp"

using namespace fsi::test;

namespace {

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class Launcher : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("FSI_FLUID_EXE", bin("fsi_fluid_peer").c_str(), 1);
    setenv("FSI_FLUID_ARGS", "--dt 1e-3 --jitter 0", 1);
  }
  void TearDown() override {
    unsetenv("FSI_FLUID_EXE");
    unsetenv("FSI_FLUID_ARGS");
  }
  Process fsi_run(const std::string& dir, const std::vector<std::string>& extra) {
    std::vector<std::string> a = {bin("fsi"), "run", plate_case(), "--out", dir};
    for (const auto& e : extra) a.push_back(e);
    return start(a, dir + ".log");
  }
};

TEST_F(Launcher, RunsTheRigidStructureWithTheFluidOverIpcAndTcp) {
  for (std::string transport : {"ipc", "tcp"}) {
    const std::string dir = out_dir("fsi_run_" + transport);
    Process p = fsi_run(dir, {"--set", "end_time=0.2", "--transport", transport});
    ASSERT_EQ(wait(p, 30), 0) << slurp(p.log);
    const std::string log = slurp(p.log);
    EXPECT_TRUE(contains(log, "[structure] structure_rigid: coupled with fsi_fluid_peer")) << log;
    EXPECT_TRUE(contains(log, "[fluid] fsi_fluid_peer: coupled with structure_rigid")) << log;
    EXPECT_EQ(csv(dir + "/structure/timeseries.csv").size(), 201u);
    EXPECT_EQ(csv(dir + "/fluid/forces_sent.csv").size(), 200u);
    const std::string s = slurp(dir + "/summary.json");
    EXPECT_TRUE(contains(s, "\"endpoint\": \"" + transport + "://")) << s;
    EXPECT_TRUE(contains(slurp(dir + "/case.resolved.toml"), "end_time = 0.2"));
  }
}

TEST_F(Launcher, AFailingFluidStopsTheRunWithItsMessage) {
  setenv("FSI_FLUID_ARGS", "--fail-at 50", 1);
  const std::string dir = out_dir("fsi_fail");
  Process p = fsi_run(dir, {});
  const double t0 = now_s();
  EXPECT_EQ(wait(p, 30), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 10);
  const std::string log = slurp(p.log);
  EXPECT_TRUE(contains(log, "[fluid] fsi_fluid_peer: error: injected failure at exchange 50"))
      << log;
  EXPECT_TRUE(contains(log, "[structure] structure_rigid: error: the fluid stopped with an error"))
      << log;
  // Both exit on their own (the structure learns of the failure through the protocol); fsi
  // names every process that failed.
  EXPECT_TRUE(contains(log, "fsi: error: ")) << log;
  EXPECT_TRUE(contains(log.substr(log.find("fsi: error: ")), "fluid (")) << log;
}

TEST_F(Launcher, AFluidThatCannotStartStopsTheStructureAtOnce) {
  setenv("FSI_FLUID_EXE", "/bin/false", 1);
  const std::string dir = out_dir("fsi_nostart");
  Process p = fsi_run(dir, {});
  const double t0 = now_s();
  EXPECT_EQ(wait(p, 30), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 4.0);  // well before the structure's 5 s connect timeout
  EXPECT_TRUE(contains(slurp(p.log), "; stopping structure (")) << slurp(p.log);
}

TEST_F(Launcher, CtrlCReachesBothSolvers) {
  setenv("FSI_FLUID_ARGS", "--work 0.002", 1);
  const std::string dir = out_dir("fsi_sigint");
  Process p = fsi_run(dir, {"--set", "end_time=1000.0"});
  sleep_s(1.5);
  const double t0 = now_s();
  kill(p.pid, SIGINT);
  EXPECT_EQ(wait(p, 15), 1) << slurp(p.log);  // a run-time failure (issue 34), not 128 + 2
  EXPECT_LT(p.exited_at - t0, 7.0);
  // Both children got it: the stand-in fluid dies of it; structure_rigid stops in order (issue
  // 34: exit 1, its summary saying it was interrupted while it waited for the fluid).
  const std::string s = slurp(dir + "/summary.json");
  EXPECT_NE(s.find("signal 2"), std::string::npos) << s;
  const std::string st = slurp(dir + "/structure/summary.json");
  // Waiting for the fluid (nearly always) or between two exchanges.
  EXPECT_TRUE(contains(st,
                       "\"status\": \"failed: structure (structure_rigid): interrupted while "
                       "waiting for") ||
              contains(st, "\"status\": \"failed: stopped by Interrupt"))
      << st;
}

TEST_F(Launcher, AFluidAloneRunsWithoutEndpoint) {
  // /bin/echo stands in for fluid_mps and prints the command line it was given.
  setenv("FSI_FLUID_EXE", "/bin/echo", 1);
  setenv("FSI_FLUID_ARGS", "", 1);
  const std::string dir = out_dir("fsi_alone");
  {
    std::ofstream c(dir + "/tank.toml");
    c << "end_time = 1.0\n[fluid]\n";
  }
  Process p =
      start({bin("fsi"), "run", dir + "/tank.toml", "--out", dir + "/out", "--set", "end_time=2.0"},
            dir + "/fsi.log");
  EXPECT_EQ(wait(p, 10), 0) << slurp(p.log);
  const std::string log = slurp(p.log);
  EXPECT_TRUE(
      contains(log, "[fluid] " + dir + "/tank.toml --out " + dir + "/out --set end_time=2.0"))
      << log;
  EXPECT_FALSE(contains(log, "--endpoint")) << log;
  EXPECT_FALSE(contains(log, "[structure]")) << log;
}

TEST_F(Launcher, HelpAndBadInput) {
  const std::string dir = out_dir("fsi_bad");
  Process h = start({bin("fsi"), "--help"}, dir + "/help.log");
  EXPECT_EQ(wait(h, 10), 0);
  EXPECT_TRUE(contains(slurp(h.log), "fsi run CASE.toml"));
  Process m = start({bin("fsi"), "run", dir + "/missing.toml"}, dir + "/missing.log");
  EXPECT_EQ(wait(m, 10), 2) << slurp(m.log);
  {
    std::ofstream c(dir + "/nofluid.toml");
    c << "end_time = 1.0\n[structure]\nsolver = \"rigid\"\n";
  }
  Process n = start({bin("fsi"), "run", dir + "/nofluid.toml"}, dir + "/nofluid.log");
  EXPECT_EQ(wait(n, 10), 2);
  EXPECT_TRUE(contains(slurp(n.log), "no [fluid] section")) << slurp(n.log);
  setenv("FSI_FLUID_EXE", (dir + "/nonexistent").c_str(), 1);
  Process x = fsi_run(dir + "/x", {});
  EXPECT_EQ(wait(x, 10), 2);
  EXPECT_TRUE(contains(slurp(x.log), "FSI_FLUID_EXE")) << slurp(x.log);
}

// A structure solver of another name (issue 20: one built on the installed package) needs
// FSI_STRUCTURE_EXE; with it, fsi runs it like its own (examples/spring_damper.toml).
TEST_F(Launcher, AnotherStructureSolverNeedsFsiStructureExe) {
  const std::string dir = out_dir("fsi_other_solver");
  const std::string c = source("examples/spring_damper.toml");
  Process n = start({bin("fsi"), "run", c, "--out", dir + "/n"}, dir + "/n.log");
  EXPECT_EQ(wait(n, 10), 2);
  EXPECT_TRUE(contains(slurp(n.log), "structure.solver")) << slurp(n.log);
  EXPECT_TRUE(contains(slurp(n.log), "FSI_STRUCTURE_EXE")) << slurp(n.log);
  // structure_rigid stands in for "spring_damper": what counts is that fsi starts the program
  // named (it refuses the case, whose [structure] it does not know: exit 2, its own message).
  setenv("FSI_STRUCTURE_EXE", bin("structure_rigid").c_str(), 1);
  Process y = start({bin("fsi"), "run", c, "--out", dir + "/y"}, dir + "/y.log");
  unsetenv("FSI_STRUCTURE_EXE");
  EXPECT_EQ(wait(y, 20), 2) << slurp(y.log);
  EXPECT_TRUE(contains(slurp(y.log), "structure_rigid runs solver = \"rigid\" only"))
      << slurp(y.log);
}

}  // namespace
