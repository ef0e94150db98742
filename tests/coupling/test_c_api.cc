// The C API (fsi_coupling.h, issue 20) in one process, without a fluid: what it does before it
// connects. Every failure is a return code with a one-line message, never an exception or an
// abort: opening from the command line a solver gets, case values (required, fallback, wrong
// type, missing), calls out of order, a bad layout refused before any connection. The exchange
// itself is exercised against real fluids by the conformance runs (test_package_conformance).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fsi_coupling.h"
#include "fsi_interface/protocol.hpp"

namespace {

std::string dir() {
  static const std::string d = [] {
    std::string p = std::string(FSI_BINARY_DIR) + "/test_out/c_api";
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

std::string write_case(const std::string& name, const std::string& text) {
  const std::string path = dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kCase = R"(end_time = 0.5
gravity = [0.0, 0.0, -9.8]
[structure]
solver = "mine"
mass = 2.0
center = [1.0, 2.0, 3.0]
name = "block"
[coupling]
heartbeat_interval = 0.1
peer_timeout = 0.5
connect_timeout = 0.5
)";

// Opens a structure on `case_path` with the usual command line; returns the status.
int open(const std::string& case_path, fsi_structure** s, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"solver",       case_path,    "--out",
                                dir() + "/out", "--endpoint", "ipc://" + dir() + "/nobody.ipc"};
  a.insert(a.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (auto& x : a) argv.push_back(&x[0]);
  return fsi_structure_open(static_cast<int>(argv.size()), argv.data(), "test_c_api", 0.0, s);
}

}  // namespace

TEST(CApi, VersionsAreTheLibrarysOwn) {
  EXPECT_EQ(fsi_protocol_version(), fsi::wire::kProtocolVersion);
  EXPECT_EQ(FSI_COUPLING_PROTOCOL_VERSION, fsi::wire::kProtocolVersion);
  EXPECT_STREQ(fsi_library_version(), FSI_COUPLING_LIBRARY_VERSION);
}

TEST(CApi, OpensFromTheCommandLineAndReadsTheCase) {
  fsi_structure* s = nullptr;
  ASSERT_EQ(open(write_case("ok.toml", kCase), &s, {"--set", "structure.mass=3.0"}), FSI_OK)
      << fsi_last_error();
  ASSERT_NE(s, nullptr);
  EXPECT_STREQ(fsi_last_error(), "");
  EXPECT_EQ(fsi_structure_end_time(s), 0.5);
  EXPECT_EQ(std::string(fsi_structure_out_dir(s)), dir() + "/out");
  EXPECT_TRUE(std::filesystem::exists(dir() + "/out/case.resolved.toml"));
  double m = 0, fallback = 7.0, c[3] = {0, 0, 0};
  EXPECT_EQ(fsi_case_double(s, "structure.mass", nullptr, &m), FSI_OK);
  EXPECT_EQ(m, 3.0);  // the --set override, as the fluid reads it
  EXPECT_EQ(fsi_case_double(s, "structure.damping", &fallback, &m), FSI_OK);
  EXPECT_EQ(m, 7.0);
  EXPECT_EQ(fsi_case_vector(s, "structure.center", 3, nullptr, c), FSI_OK);
  EXPECT_EQ(c[2], 3.0);
  char buf[16], tiny[3];
  EXPECT_EQ(fsi_case_string(s, "structure.name", nullptr, buf, sizeof buf), FSI_OK);
  EXPECT_STREQ(buf, "block");
  EXPECT_EQ(fsi_case_has(s, "structure.center"), 1);
  EXPECT_EQ(fsi_case_has(s, "structure.stiffness"), 0);

  // Missing, wrong type, too small a buffer: codes and messages naming the key.
  EXPECT_EQ(fsi_case_double(s, "structure.stiffness", nullptr, &m), FSI_ERROR_MISSING);
  EXPECT_NE(std::string(fsi_last_error()).find("structure.stiffness"), std::string::npos);
  EXPECT_EQ(fsi_case_double(s, "structure.name", nullptr, &m), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("structure.name"), std::string::npos);
  EXPECT_EQ(fsi_case_vector(s, "structure.center", 2, nullptr, c), FSI_ERROR_INPUT);
  EXPECT_EQ(fsi_case_string(s, "structure.name", nullptr, tiny, sizeof tiny), FSI_ERROR_INPUT);

  // Out of order: no exchange before the handshake.
  double x[24] = {0}, v[24] = {0}, f[24], dt = 0;
  EXPECT_EQ(fsi_structure_exchange(s, x, v, f, &dt), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("before fsi_structure_handshake"),
            std::string::npos);
  EXPECT_EQ(fsi_structure_goodbye(s), FSI_ERROR_INPUT);
  // A bad layout is the caller's input, refused before anything connects.
  const std::uint32_t cells[8] = {0, 1, 2, 3, 4, 5, 6, 8};
  EXPECT_EQ(fsi_structure_handshake(s, 8, cells, 1), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("8"), std::string::npos) << fsi_last_error();
  EXPECT_EQ(fsi_structure_handshake(s, 8, nullptr, 1), FSI_ERROR_INPUT);
  // Restart hooks (protocol version 2): resume only before the handshake, and no checkpoint is
  // asked for before any forces came.
  EXPECT_EQ(fsi_structure_checkpoint_requested(s), 0);
  EXPECT_EQ(fsi_structure_resume(s, 12, 0.125), FSI_OK);
  EXPECT_EQ(fsi_structure_resume(s, 12, std::nan("")), FSI_ERROR_INPUT);
  fsi_structure_fail(s, "nothing connected: a no-op");
  fsi_structure_close(s);
  fsi_structure_close(nullptr);
}

TEST(CApi, PlaneCaseDeclaresQuadrilateralsOfFour) {
  // dimension = 2 (PROTOCOL.md version 3): the library reads it from the case; cell_count
  // quadrilaterals are 4 indices each, checked before anything connects.
  fsi_structure* s = nullptr;
  ASSERT_EQ(open(write_case("plane.toml", kCase), &s, {"--set", "dimension=2"}), FSI_OK)
      << fsi_last_error();
  EXPECT_EQ(fsi_structure_dimension(s), 2);
  const std::uint32_t bad[4] = {0, 1, 2, 4};  // index 4 of 4 nodes
  EXPECT_EQ(fsi_structure_handshake(s, 4, bad, 1), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("node 4"), std::string::npos) << fsi_last_error();
  const std::uint32_t quad[4] = {0, 1, 2, 3};
  EXPECT_EQ(fsi_structure_handshake(s, 4, quad, 1), FSI_ERROR_RUN);  // a valid layout, no fluid
  EXPECT_NE(std::string(fsi_last_error()).find("connect_timeout"), std::string::npos);
  fsi_structure_close(s);
  ASSERT_EQ(open(write_case("solid.toml", kCase), &s), FSI_OK) << fsi_last_error();
  EXPECT_EQ(fsi_structure_dimension(s), 3);
  fsi_structure_close(s);
}

TEST(CApi, NoFluidIsARunTimeFailureAfterConnectTimeout) {
  fsi_structure* s = nullptr;
  ASSERT_EQ(open(write_case("alone.toml", kCase), &s), FSI_OK) << fsi_last_error();
  const std::uint32_t cells[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(fsi_structure_handshake(s, 8, cells, 1), FSI_ERROR_RUN);
  EXPECT_NE(std::string(fsi_last_error()).find("connect_timeout"), std::string::npos)
      << fsi_last_error();
  fsi_structure_close(s);
}

TEST(CApi, BadInputIsAnInputErrorWithOneLine) {
  fsi_structure* s = reinterpret_cast<fsi_structure*>(1);
  EXPECT_EQ(open(dir() + "/no_such.toml", &s), FSI_ERROR_INPUT);
  EXPECT_EQ(s, nullptr);
  const std::string msg = fsi_last_error();
  EXPECT_NE(msg.find("no_such.toml"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_EQ(open(write_case("typo.toml", kCase), &s, {"--frobnicate", "1"}), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("--frobnicate"), std::string::npos);
  EXPECT_EQ(open(write_case("bad.toml", std::string(kCase) + "[coupling.x\n"), &s),
            FSI_ERROR_INPUT);
  EXPECT_EQ(open(write_case("noend.toml", "[structure]\n"), &s), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("end_time"), std::string::npos);
  EXPECT_EQ(fsi_structure_open(0, nullptr, "x", 0.0, &s), FSI_ERROR_INPUT);
}

TEST(CApi, CanRepeatIsDeclaredBeforeTheHandshakeOnly) {
  // The implicit scheme's capability (PROTOCOL.md "Implicit windows"): declared before the
  // handshake; before any forces nothing has been repeated; a NULL handle is refused.
  fsi_structure* s = nullptr;
  ASSERT_EQ(open(write_case("repeat.toml", kCase), &s), FSI_OK) << fsi_last_error();
  EXPECT_EQ(fsi_structure_set_can_repeat(s, 1), FSI_OK) << fsi_last_error();
  EXPECT_EQ(fsi_structure_window_repeated(s), 0);
  EXPECT_EQ(fsi_structure_set_can_repeat(nullptr, 1), FSI_ERROR_INPUT);
  EXPECT_NE(std::string(fsi_last_error()).find("fsi_structure"), std::string::npos)
      << fsi_last_error();
  fsi_structure_close(s);
}

// Issue 34: what the API once took silently. A negative count through the unsigned parameter
// (4294967295 nodes), a NaN or negative own_dt, a mistyped --set that nobody read: each refused
// as input with one line, before any connection.
TEST(CApi, AbsurdCountsBadStepsAndUnreadOverridesAreRefused) {
  const std::string c = write_case("issue34.toml", kCase);
  fsi_structure* s = nullptr;
  ASSERT_EQ(open(c, &s), FSI_OK) << fsi_last_error();
  const std::uint32_t cells[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(fsi_structure_handshake(s, static_cast<std::uint32_t>(-1), cells, 1), FSI_ERROR_INPUT);
  EXPECT_EQ(std::string(fsi_last_error()),
            "fsi_structure_handshake: 4294967295 nodes, 1 cells: more than the 100000000 an "
            "interface may have (a negative count converted to unsigned?)");
  fsi_structure_close(s);

  for (const double dt : {std::nan(""), -1.0, HUGE_VAL}) {
    std::vector<std::string> a = {"solver", c, "--out", dir() + "/out"};
    std::vector<char*> argv;
    for (auto& x : a) argv.push_back(&x[0]);
    s = reinterpret_cast<fsi_structure*>(1);
    EXPECT_EQ(fsi_structure_open(4, argv.data(), "t", dt, &s), FSI_ERROR_INPUT) << dt;
    EXPECT_EQ(s, nullptr);
    EXPECT_NE(std::string(fsi_last_error())
                  .find(": the structure's nominal step must be a finite number of seconds >= 0 "
                        "(0: not limited)"),
              std::string::npos)
        << fsi_last_error();
    EXPECT_EQ(std::string(fsi_last_error()).rfind("own_dt = ", 0), 0u) << fsi_last_error();
  }

  // --set structure.mas=3 (for mass): the structure read structure.mass only; the fluid's and
  // the launcher's sections are not its to judge.
  ASSERT_EQ(open(c, &s,
                 {"--set", "structure.mas=3", "--set", "fluid.anything=1", "--set",
                  "output.frame_interval=0"}),
            FSI_OK)
      << fsi_last_error();
  double m = 0;
  ASSERT_EQ(fsi_case_double(s, "structure.mass", nullptr, &m), FSI_OK);
  EXPECT_EQ(fsi_structure_handshake(s, 8, cells, 1), FSI_ERROR_INPUT);
  EXPECT_EQ(std::string(fsi_last_error()),
            "--set structure.mas=3: unknown key 'structure.mas': nothing read it (did you mean "
            "'structure.mass'?)");
  fsi_structure_close(s);
  // Read, the same override passes on to the connection (which finds no fluid: a run error).
  ASSERT_EQ(open(c, &s, {"--set", "structure.mass=3", "--set", "fluid.anything=1"}), FSI_OK);
  ASSERT_EQ(fsi_case_double(s, "structure.mass", nullptr, &m), FSI_OK);
  EXPECT_EQ(fsi_structure_handshake(s, 8, cells, 1), FSI_ERROR_RUN) << fsi_last_error();
  fsi_structure_close(s);
}
