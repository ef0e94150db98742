// fsi::MotionTable (the monotone cubic through a table of displacements) and a fluid wall moved
// by it (fluid.wall[].motion = "table"): SPHERIC Test 19's measured gate lift.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "fsi/motion_table.hpp"
#include "mps/scene.hpp"

namespace {

std::string dir() {
  static const std::string d = [] {
    std::string p = std::string(FSI_BINARY_DIR) + "/test_out/motion_table";
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

std::string refusal(const std::string& path) {
  try {
    fsi::MotionTable::load(path, "fluid.wall[1].table");
  } catch (const fsi::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MotionTable, LinearDataIsReproducedWithItsVelocityAndRestsOutsideTheTable) {
  // Linear pieces: the monotone cubic is the line itself, velocity the slope, no acceleration.
  const fsi::MotionTable m({0.0, 1.0, 2.0}, {0.0, 0.5, 1.0}, "test");
  for (double t : {0.1, 0.5, 1.3, 1.99}) {
    EXPECT_NEAR(m.at(t).s, 0.5 * t, 1e-15) << t;
    EXPECT_NEAR(m.at(t).v, 0.5, 1e-14) << t;
    EXPECT_NEAR(m.at(t).a, 0.0, 1e-12) << t;
  }
  EXPECT_EQ(m.at(-1.0).s, 0.0);
  EXPECT_EQ(m.at(5.0).s, 1.0);
  EXPECT_EQ(m.at(5.0).v, 0.0);
}

TEST(MotionTable, NeverOvershootsMeasuredDataAndItsVelocityIsItsDerivative) {
  // The gate's first rows (digitised, noisy): the interpolant stays within each interval's
  // end values and never runs backwards; the velocity is ds/dt (central difference).
  const fsi::MotionTable m = fsi::MotionTable::load(
      std::string(FSI_REFERENCE_DIR) + "/spheric19/liao2015_gate_lift.csv", "gate");
  EXPECT_EQ(m.rows(), 41u);
  double prev = m.at(0).s;
  for (double t = 0; t < m.last_time(); t += 1e-4) {
    const auto a = m.at(t);
    EXPECT_GE(a.s, prev - 1e-15) << t;  // the lift never goes down
    EXPECT_GE(a.v, -1e-12) << t;
    prev = a.s;
    if (t > 1e-3 && t < m.last_time() - 1e-3) {
      const double h = 1e-7, fd = (m.at(t + h).s - m.at(t - h).s) / (2 * h);
      EXPECT_NEAR(a.v, fd, 1e-4 * std::max(1.0, std::abs(fd))) << t;
    }
  }
  EXPECT_NEAR(m.at(m.last_time()).s, 0.61, 0.02);
}

TEST(MotionTable, BadTablesAreRefusedWithOneLineNamingFileAndLine) {
  EXPECT_NE(refusal(dir() + "/none.csv").find("no such file"), std::string::npos);
  EXPECT_NE(refusal(dir()).find("not a regular file"), std::string::npos);
  const std::string text = refusal(write("text.csv", "t,s\n0,0\n0.1,abc\n"));
  EXPECT_NE(text.find("text.csv:3"), std::string::npos) << text;
  EXPECT_NE(text.find("two finite numbers"), std::string::npos) << text;
  EXPECT_NE(refusal(write("nan.csv", "0,0\n0.1,nan\n")).find("nan.csv:2"), std::string::npos);
  EXPECT_NE(refusal(write("three.csv", "0,0,1\n0.1,1,2\n")).find("three.csv:1"), std::string::npos);
  const std::string back = refusal(write("back.csv", "0,0\n0.2,1\n0.1,2\n"));
  EXPECT_NE(back.find("does not increase"), std::string::npos) << back;
  EXPECT_NE(refusal(write("one.csv", "t,s\n0,0\n")).find("at least two rows"), std::string::npos);
  EXPECT_NE(refusal(write("huge.csv", "0,0\n1,1e400\n")).find("huge.csv:2"), std::string::npos);
  for (const auto& m : {refusal(dir()), refusal(write("one2.csv", "0,0\n"))})
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

TEST(MotionTable, AFluidWallFollowsTheTableAlongItsDirection) {
  // A 2D box wall lifted by the table: its nodes at x0 + s(t) d with the table's velocity.
  write("lift.csv", "t_s,lift_m\n0.0,0.0\n0.1,0.02\n0.2,0.08\n");
  const std::string text = R"(dimension = 2
end_time = 0.3
gravity = [0.0, 0.0]
[fluid]
sound_speed = 10.0
[[fluid.region]]
min = [0.0, 0.0]
max = [0.1, 0.1]
spacing = 0.01
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0]
max = [0.3, 0.3]
cell_size = 0.01
[[fluid.wall]]
name = "gate"
shape = "box"
min = [0.1, 0.0]
max = [0.12, 0.3]
cell_size = 0.01
motion = "table"
table = "lift.csv"
direction = [0.0, 2.0]
)";
  const std::string path = write("gate.toml", text);
  auto cf = fsi::CaseFile::load(path, {});
  mps::Scene sc = mps::build_scene(cf);
  ASSERT_EQ(sc.motions.size(), 1u);
  const auto& mo = sc.motions[0];
  const fsi::MotionTable table = fsi::MotionTable::load(dir() + "/lift.csv", "t");
  for (double t : {0.0, 0.05, 0.15, 0.25}) {
    sc.apply_motions(t);
    const auto& x = sc.solver->body(mo.body).positions();
    ASSERT_EQ(x.size(), mo.x0.size());
    for (std::size_t q = 0; q < x.size(); q += 3) {
      EXPECT_DOUBLE_EQ(x[q], mo.x0[q]) << t;
      EXPECT_NEAR(x[q + 2], mo.x0[q + 2] + table.at(t).s, 1e-15) << t;
    }
  }
  // A table that is not there: the case key, the file and why, on one line (exit 2).
  const std::string missing_text = std::string(text).replace(text.find("lift.csv"), 8, "nope.csv");
  try {
    mps::build_scene(fsi::CaseFile::parse(missing_text, path));
    FAIL();
  } catch (const fsi::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fluid.wall[1].table"), std::string::npos) << m;
    EXPECT_NE(m.find("nope.csv"), std::string::npos) << m;
  }
}

}  // namespace
