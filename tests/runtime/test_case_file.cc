// CaseFile: typed reads, overrides, and the strict checks users rely on to catch typos.
#include "fsi/case_file.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "fsi/error.hpp"

using fsi::CaseFile;
using fsi::InputError;

namespace {
const char* kCase = R"(coarsen = 1
end_time = 0.5

[fluid]
density = 1000.0
spacing = 0.01
wall = "slip"

[[fluid.region]]
origin = [0.0, 0.0, 0.0]
size = [1.0, 0.1, 0.5]

[[fluid.region]]
origin = [0.0, 0.0, 0.5]
size = [1.0, 0.1, 0.5]
)";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CaseFile, ReadsTypedValuesAndArraysOfTables) {
  auto c = CaseFile::parse(kCase, "case.toml");
  EXPECT_DOUBLE_EQ(c.get_double("fluid.density"), 1000.0);
  EXPECT_DOUBLE_EQ(c.get_double("end_time"), 0.5);
  EXPECT_EQ(c.get_int("coarsen"), 1);
  EXPECT_DOUBLE_EQ(c.get_double("coarsen"), 1.0);  // integers read as reals too
  EXPECT_EQ(c.get_string("fluid.wall"), "slip");
  ASSERT_EQ(c.count("fluid.region"), 2u);
  EXPECT_DOUBLE_EQ(c.get_vector("fluid.region[1].origin", 3)[2], 0.5);
  EXPECT_DOUBLE_EQ(c.get_double("fluid.missing", 7.0), 7.0);
}

TEST(CaseFile, UnknownKeyIsNamedWithItsLineAndASuggestion) {
  auto c = CaseFile::parse(std::string(kCase) + "\n[structure]\nE = 1e6\n", "case.toml");
  c.get_double("coarsen");
  c.get_double("end_time");
  c.get_double("fluid.density");
  c.get_double("fluid.spacing");
  c.get_string("fluid.wall");
  for (std::size_t i = 0; i < c.count("fluid.region"); ++i) {
    c.get_vector("fluid.region[" + std::to_string(i) + "].origin", 3);
    c.get_vector("fluid.region[" + std::to_string(i) + "].size", 3);
  }
  c.get_double("structure.youngs_modulus", 1e6);
  const std::string msg = error_of([&] { c.check_all_used(); });
  EXPECT_NE(msg.find("case.toml:18"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'structure.E'"), std::string::npos) << msg;
}

TEST(CaseFile, TypoGetsADidYouMean) {
  auto c = CaseFile::parse("[fluid]\ndensty = 1000.0\n", "t.toml");
  c.get_double("fluid.density", 1000.0);
  const std::string msg = error_of([&] { c.check_all_used(); });
  EXPECT_NE(msg.find("t.toml:2: unknown key 'fluid.densty'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'fluid.density'"), std::string::npos) << msg;
}

TEST(CaseFile, AllKeysReadPassesTheCheck) {
  auto c = CaseFile::parse("a = 1\n[s]\nb = 2.0\n", "t.toml");
  c.get_int("a");
  c.get_double("s.b");
  EXPECT_NO_THROW(c.check_all_used());
}

TEST(CaseFile, OverridesReplaceAndAddValues) {
  auto c = CaseFile::parse(kCase, "case.toml",
                           {"fluid.density=998.2", "coarsen=2", "fluid.wall=no_slip",
                            "fluid.region[0].size=[2.0, 0.1, 0.5]", "output.every=0.01"});
  EXPECT_DOUBLE_EQ(c.get_double("fluid.density"), 998.2);
  EXPECT_EQ(c.get_int("coarsen"), 2);
  EXPECT_EQ(c.get_string("fluid.wall"), "no_slip");
  EXPECT_DOUBLE_EQ(c.get_vector("fluid.region[0].size", 3)[0], 2.0);
  EXPECT_DOUBLE_EQ(c.get_double("output.every"), 0.01);
  EXPECT_EQ(c.where("fluid.density"), "--set fluid.density=998.2");
  EXPECT_NE(c.resolved_toml().find("998.2"), std::string::npos);
}

TEST(CaseFile, HashChangesWithContent) {
  auto a = CaseFile::parse(kCase, "a.toml");
  auto b = CaseFile::parse(kCase, "b.toml", {"fluid.density=999"});
  EXPECT_NE(a.hash(), b.hash());
  EXPECT_EQ(a.hash(), CaseFile::parse(kCase, "c.toml").hash());
}

TEST(CaseFile, BadValuesAreNamed) {
  auto c = CaseFile::parse("[fluid]\nspacing = -0.01\nwall = 3\nv = [1, 2]\n", "t.toml");
  std::string msg = error_of([&] { c.get_positive("fluid.spacing"); });
  EXPECT_EQ(msg, "t.toml:2: fluid.spacing: = -0.01: must be > 0");
  msg = error_of([&] { c.get_string("fluid.wall"); });
  EXPECT_NE(msg.find("t.toml:3: fluid.wall: expected a string"), std::string::npos) << msg;
  msg = error_of([&] { c.get_vector("fluid.v", 3); });
  EXPECT_NE(msg.find("expected 3 numbers"), std::string::npos) << msg;
  msg = error_of([&] { c.get_double("fluid.density"); });
  EXPECT_NE(msg.find("missing key fluid.density"), std::string::npos) << msg;
  msg = error_of([&] { c.require(false, "fluid.spacing", "must be smaller than the tank"); });
  EXPECT_EQ(msg, "t.toml:2: fluid.spacing = -0.01: must be smaller than the tank");
}

TEST(CaseFile, SyntaxErrorAndMissingFileAreOneLine) {
  std::string msg = error_of([] { CaseFile::parse("[fluid\nx = 1\n", "bad.toml"); });
  EXPECT_EQ(msg.rfind("bad.toml:1:", 0), 0u) << msg;
  msg = error_of([] { CaseFile::load("/nonexistent/case.toml"); });
  EXPECT_EQ(msg, "/nonexistent/case.toml: cannot open case file");
  msg = error_of([] { CaseFile::parse("", "t.toml", {"novalue"}); });
  EXPECT_NE(msg.find("expected section.key=value"), std::string::npos) << msg;
}
