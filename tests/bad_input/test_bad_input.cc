// Issue 34: bad input is refused up front with one line naming it and exit status 2, by every
// program alike (they share the case reader and the command line), and never hangs: a FIFO as
// case file once blocked the read forever, /dev/zero filled the memory, a directory read as
// "missing key end_time", `--out ''` and a second --out were taken silently. Real processes
// from build/bin; the exact last line and the exit status are asserted.
#include <sys/stat.h>

#include "bad_input_support.hpp"

namespace {

using namespace fsi::bad_input;

struct Program {
  std::string name;               // the prefix of its error line
  std::vector<std::string> argv;  // up to (not including) the case file
};

std::vector<Program> programs() {
  std::vector<Program> p = {
      {"fluid_mps", {bin("fluid_mps")}},
      {"structure_rigid", {bin("structure_rigid")}},
      {"fsi", {bin("fsi"), "run"}},
      {"fsi_conformance", {bin("fsi_conformance"), "--peer", bin("structure_rigid")}},
  };
#ifdef FSI_WITH_FEM
  p.push_back({"structure_fem", {bin("structure_fem")}});
#endif
  return p;
}

struct Outcome {
  int code;
  std::string last;
};

// Runs `prog` with `args` after its own; a program still running after 20 s is killed (-1): the
// FIFO case blocked for ever before issue 34.
Outcome run(const Program& prog, const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> a = prog.argv;
  a.insert(a.end(), args.begin(), args.end());
  Process p = start(a, log);
  const int code = wait(p, 20);
  return {code, last_line(log)};
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fresh_dir("case_files");
    std::filesystem::create_directories(dir + "/a_directory.toml");
    fifo = dir + "/fifo.toml";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    big = dir + "/big.toml";
    write(big, "end_time = 1.0\n" + std::string(17u << 20, '#'));
  }
  std::string dir, fifo, big;
};

TEST_F(BadInput, ACaseFileThatIsNoRegularFileOrTooBigIsRefusedAtOnce) {
  struct Row {
    std::string path, message;
  };
  const std::string tail = ", not a regular file: give the case file itself";
  const std::vector<Row> rows = {
      {dir + "/a_directory.toml", dir + "/a_directory.toml: is a directory" + tail},
      {fifo, fifo + ": is a FIFO (named pipe)" + tail},
      {"/dev/zero", "/dev/zero: is a character device" + tail},
      {big, big + ": " + std::to_string(15 + (17u << 20)) +
                " bytes, more than the 16 MiB a case file may hold (is it the right file?)"},
      {dir + "/missing.toml", dir + "/missing.toml: cannot open case file"},
  };
  for (const auto& prog : programs())
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::string log = dir + "/" + prog.name + "_" + std::to_string(r) + ".log";
      const Outcome o = run(prog, {rows[r].path, "--out", dir + "/out"}, log);
      EXPECT_EQ(o.code, 2) << prog.name << " " << rows[r].path << ": " << slurp(log);
      EXPECT_EQ(o.last, prog.name + ": error: " + rows[r].message) << prog.name;
      EXPECT_EQ(lines(log).size(), 1u) << prog.name << ": " << slurp(log);
    }
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));  // nothing was written
}

TEST_F(BadInput, AnEmptyOrRepeatedOutIsRefused) {
  const std::string c = source("tests/coupling/cases/free_block.toml");
  struct Row {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Row> rows = {
      {{c, "--out", ""}, "--out '': empty folder name (give a folder)"},
      {{c, "--out", "   "}, "--out '   ': a folder name of blanks only (give a folder)"},
      {{c, "--out", dir + "/a", "--out", dir + "/b"},
       "--out given twice ('" + dir + "/a', then '" + dir + "/b'): give one output folder"},
  };
  for (const auto& prog : programs())
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::string log = dir + "/out_" + prog.name + "_" + std::to_string(r) + ".log";
      const Outcome o = run(prog, rows[r].args, log);
      EXPECT_EQ(o.code, 2) << prog.name << ": " << slurp(log);
      EXPECT_EQ(o.last, prog.name + ": error: " + rows[r].message) << prog.name;
    }
  EXPECT_FALSE(std::filesystem::exists(dir + "/a"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/b"));
}

// `fsi conformance --peer ''` once ran its twenty cases, each waiting 60 s for the hello of a
// solver that was never started.
TEST(Conformance, AnEmptyPeerIsRefused) {
  const std::string dir = fresh_dir("conformance_empty");
  for (const std::string peer : {"", "  "}) {
    Process p = start({bin("fsi"), "conformance", "--peer", peer,
                       source("tests/coupling/cases/free_block.toml"), "--out", dir + "/out"},
                      dir + "/run.log");
    EXPECT_EQ(wait(p, 10), 2) << slurp(p.log);
    EXPECT_EQ(last_line(p.log), "fsi_conformance: error: --peer '" + peer +
                                    "': empty command (give the structure solver to test, e.g. "
                                    "--peer build/bin/structure_rigid)");
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

// A solver that exits before its hello is reported at once, and the case fails (it used to
// wait 60 s, and then pass the normal run: the fluid's side was never judged).
TEST(Conformance, APeerThatExitsBeforeItsHelloFailsAtOnce) {
  const std::string dir = fresh_dir("conformance_gone");
  Process p =
      start({bin("fsi_conformance"), "--only", "normal_run,slow_fluid", "--peer", "/bin/true",
             source("tests/coupling/cases/free_block.toml"), "--out", dir + "/out"},
            dir + "/run.log");
  const double t0 = now_s();
  EXPECT_EQ(wait(p, 60), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 10.0) << slurp(p.log);
  const std::string log = slurp(p.log);
  for (const std::string name : {"normal_run", "slow_fluid"}) {
    const auto k = log.find("FAIL  " + name);
    ASSERT_NE(k, std::string::npos) << log;
    EXPECT_TRUE(contains(log.substr(k, log.find('\n', k) - k),
                         "exit 0  the fluid's side: the solver exited (exit status 0) before "
                         "its hello"))
        << log;
  }
  EXPECT_EQ(last_line(p.log), "fsi_conformance: 0 of 2 cases passed");
}

// A structure that exits with status 0 before the handshake (a wrong program, one that ends at
// once): `fsi run` says so within a second or two, not after the fluid's connect_timeout.
TEST(Launcher, AStructureThatExitsAtOnceIsReportedAtOnce) {
  const std::string dir = fresh_dir("structure_exits");
  setenv("FSI_FLUID_EXE", bin("fsi_fluid_peer").c_str(), 1);
  setenv("FSI_STRUCTURE_EXE", "/bin/true", 1);
  Process p = start({bin("fsi"), "run", source("tests/coupling/cases/oscillating_plate.toml"),
                     "--out", dir + "/out", "--set", "coupling.connect_timeout=30"},
                    dir + "/run.log");
  unsetenv("FSI_FLUID_EXE");
  unsetenv("FSI_STRUCTURE_EXE");
  const double t0 = now_s();
  EXPECT_EQ(wait(p, 60), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 8.0) << slurp(p.log);
  EXPECT_EQ(last_line(p.log),
            "fsi: error: structure (/bin/true) exited with status 0 before the handshake");
  EXPECT_TRUE(contains(slurp(p.log),
                       "fsi: structure (/bin/true) exited with status 0 before the handshake; "
                       "stopping fluid ("))
      << slurp(p.log);
}

}  // namespace

namespace {

using namespace fsi::bad_input;

// The second review of issue 34 (a fresh set of 336 inputs): an unknown fsi command named, a TCP
// port out of range refused before binding, and a stop signal that ends a structure solver
// with its one line and summary.json, whether it computes or waits for its fluid.
TEST(Review, AnUnknownCommandIsNamed) {
  const std::string dir = fresh_dir("unknown_command");
  Process p = start({bin("fsi"), "runn", "x.toml"}, dir + "/runn.log");
  EXPECT_EQ(wait(p, 20), 2);
  EXPECT_EQ(last_line(p.log),
            "fsi: error: unknown command 'runn': fsi run CASE.toml [--out DIR] [--set "
            "key=value ...] | fsi conformance ... (see --help)");
}

TEST(Review, ATcpPortOutOfRangeIsRefused) {
  const std::string dir = fresh_dir("bad_port");
  Process p = start({bin("fluid_mps"), source("cases/floating_block/floating_block.toml"), "--out",
                     dir + "/out", "--endpoint", "tcp://127.0.0.1:99999"},
                    dir + "/port.log");
  EXPECT_EQ(wait(p, 20), 2) << slurp(p.log);
  EXPECT_EQ(last_line(p.log),
            "fluid_mps: error: --endpoint = \"tcp://127.0.0.1:99999\": port 99999 is not a TCP "
            "port (1 .. 65535)");
}

TEST(Review, AStopSignalEndsAWaitingStructureWithItsSummary) {
  // structure_rigid waiting for a fluid that never comes: SIGTERM ends it within seconds, exit
  // 1, one line, a summary saying why (it was killed outright before).
  const std::string dir = fresh_dir("structure_sigterm");
  const std::string ep = "ipc:///tmp/fsi-review-" + std::to_string(getpid()) + ".ipc";
  Process p = start({bin("structure_rigid"), source("cases/floating_block/floating_block.toml"),
                     "--out", dir + "/out", "--endpoint", ep},
                    dir + "/rigid.log");
  sleep_s(1.5);
  const double t0 = now_s();
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait(p, 30), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 5.0);
  EXPECT_EQ(last_line(p.log),
            "structure_rigid: error: structure (structure_rigid): interrupted while waiting for "
            "the handshake answer (welcome)");
  EXPECT_TRUE(contains(slurp(dir + "/out/summary.json"), "\"status\": \"failed: structure"))
      << slurp(dir + "/out/summary.json");
  unlink(ep.substr(6).c_str());
}

TEST(Review, AStopSignalEndsAFluidWaitingForItsStructureAtOnce) {
  // fluid_mps waiting over tcp for a structure that never comes (the review's r16 and s10: the
  // signal reached one of MPI's threads, and the error sent to no peer then waited out
  // peer_timeout): now it stops within a second, exit 1, its summary saying why.
  const std::string dir = fresh_dir("fluid_sigterm");
  Process p = start(
      {bin("fluid_mps"), source("cases/floating_block/floating_block.toml"), "--out", dir + "/out",
       "--set", "coarsen=2", "--endpoint", "tcp://127.0.0.1:" + std::to_string(free_port())},
      dir + "/fluid.log");
  for (int i = 0; i < 100 && !contains(slurp(p.log), "plan"); ++i) sleep_s(0.1);
  sleep_s(0.5);
  const double t0 = now_s();
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait(p, 30), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 2.0);
  EXPECT_EQ(last_line(p.log),
            "fluid_mps: error: fluid (fluid_mps): interrupted while waiting for the structure's "
            "hello");
  EXPECT_TRUE(contains(slurp(dir + "/out/summary.json"), "interrupted while waiting"));
}

#ifdef FSI_WITH_FEM
TEST(Review, AStopSignalEndsAComputingStructureFemWithItsSummary) {
  const std::string dir = fresh_dir("fem_sigterm");
  Process p = start({bin("structure_fem"), source("cases/cantilever/cantilever.toml"), "--out",
                     dir + "/out", "--set", "end_time=50"},
                    dir + "/fem.log");
  // Past its mesh and first steps (a second of set-up on a quiet machine).
  for (int i = 0; i < 200 && !contains(slurp(p.log), "step"); ++i) sleep_s(0.1);
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait(p, 30), 1) << slurp(p.log);
  EXPECT_EQ(last_line(p.log), "structure_fem: error: stopped by Terminated");
  EXPECT_TRUE(
      contains(slurp(dir + "/out/summary.json"), "\"status\": \"failed: stopped by Terminated\""));
}

TEST(Review, AMeshFileErrorIsOneLineWithoutDealIIsStackTrace) {
  const std::string dir = fresh_dir("mesh_errors");
  std::filesystem::create_directories(dir + "/dir.msh");
  write(dir + "/garbage.msh", "this is not a mesh\n");
  // Cut off after its node block's header: deal.II's reader once looped on it for ever.
  write(dir + "/cut.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n");
  write(dir + "/broken.inp",
        "*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n");
  for (const std::string f : {"dir.msh", "garbage.msh", "cut.msh", "broken.inp"}) {
    const std::string cs = dir + "/" + f + ".toml";
    write(cs,
          "end_time = 0.01\n[structure]\nsolver = \"fem\"\nyoungs_modulus = 1e6\n"
          "poisson_ratio = 0.3\ndensity = 1000.0\nfixed = [1]\n[structure.geometry]\n"
          "type = \"mesh\"\nfile = \"" +
              f + "\"\n");
    Process p =
        start({bin("structure_fem"), cs, "--out", dir + "/out_" + f}, dir + "/" + f + ".log");
    EXPECT_EQ(wait(p, 30), 2) << slurp(p.log);
    const std::string log = slurp(p.log);
    EXPECT_EQ(log.find("Stacktrace"), std::string::npos) << log;
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
    EXPECT_TRUE(contains(log, f)) << log;
  }
}
#endif

}  // namespace
