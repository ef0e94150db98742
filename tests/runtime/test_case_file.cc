// CaseFile: typed reads, overrides, and the strict checks users rely on to catch typos.
#include "fsi/case_file.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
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
  EXPECT_EQ(msg, "t.toml: missing key 'fluid.density'") << msg;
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

// Issue 34: what is not a case file is refused before it is read, with one line naming it: a
// FIFO would block the read forever, /dev/zero fill the memory, a directory read as empty.
TEST(CaseFile, OnlyARegularFileOfSaneSizeIsRead) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(FSI_BINARY_DIR) / "test_out" / "runtime" / "case_file_kinds";
  fs::remove_all(dir);
  fs::create_directories(dir / "adir.toml");
  const std::string fifo = (dir / "fifo.toml").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string d = (dir / "adir.toml").string();
  EXPECT_EQ(error_of([&] { CaseFile::load(d); }),
            d + ": is a directory, not a regular file: give the case file itself");
  EXPECT_EQ(error_of([&] { CaseFile::load(fifo); }),
            fifo + ": is a FIFO (named pipe), not a regular file: give the case file itself");
  EXPECT_EQ(error_of([] { CaseFile::load("/dev/zero"); }),
            "/dev/zero: is a character device, not a regular file: give the case file itself");
  // One byte over the cap is refused; a file at the cap is read (and here fails as TOML).
  const std::string big = (dir / "big.toml").string();
  {
    std::ofstream out(big);
    out << "end_time = 1.0\n" << std::string(fsi::kMaxCaseFileBytes - 15 + 1, ' ');
  }
  EXPECT_EQ(error_of([&] { CaseFile::load(big); }),
            big +
                ": 16777217 bytes, more than the 16 MiB a case file may hold (is it the right "
                "file?)");
  fs::resize_file(big, fsi::kMaxCaseFileBytes);
  EXPECT_DOUBLE_EQ(CaseFile::load(big).get_double("end_time"), 1.0);
  // The helper caps what it reads too, for files whose size says nothing (/proc).
  EXPECT_EQ(error_of([] { fsi::read_input_file("/proc/self/maps", "reference curve", 10); }),
            "/proc/self/maps: more than 10 bytes, more than the 10 bytes a reference curve may "
            "hold (is it the right file?)");
}

TEST(CaseFile, AMissingKeyNamesItsLikelyTypo) {
  // A required key spelt almost right is reported with its typo and line, not merely as missing
  // (check_all_used() would name the typo only after the missing key had stopped the read).
  auto c = CaseFile::parse(
      "end_tim = 1.0\n[structure]\ndensty = 500.0\n[[fluid.region]]\n"
      "spacng = 0.01\n",
      "t.toml");
  EXPECT_EQ(error_of([&] { c.get_positive("end_time"); }),
            "t.toml:1: missing key 'end_time' (found 'end_tim': a typo?)");
  EXPECT_EQ(error_of([&] { c.get_double("structure.density"); }),
            "t.toml:3: missing key 'structure.density' (found 'structure.densty': a typo?)");
  EXPECT_EQ(error_of([&] { c.get_double("fluid.region[0].spacing"); }),
            "t.toml:5: missing key 'fluid.region[0].spacing' (found 'fluid.region[0].spacng': a "
            "typo?)");
  // Nothing close: plainly missing; a short key needs a close match.
  EXPECT_EQ(error_of([&] { c.get_string("structure.solver"); }),
            "t.toml: missing key 'structure.solver'");
  EXPECT_EQ(error_of([&] { c.get_vector("gravity", 3); }), "t.toml: missing key 'gravity'");
}

TEST(CaseFile, MemoryLimitDefaultsToHalfThePhysicalMemoryAndIsAKey) {
  auto c = CaseFile::parse("x = 1\n", "t.toml");
  const double half = c.memory_limit_bytes();
  EXPECT_GT(half, 1e8);  // any machine this runs on has more than 200 MB
  EXPECT_NO_THROW(c.check_memory("a scene", 0.5 * half, "x"));
  std::string msg = error_of([&] { c.check_memory("fluid: about 1e9 particles", 2 * half, "x"); });
  EXPECT_EQ(msg.rfind("t.toml:1: fluid: about 1e9 particles need about ", 0), 0u) << msg;
  EXPECT_NE(msg.find("(limits.max_memory_gb, by default half the physical memory); raise x or "
                     "the limit"),
            std::string::npos)
      << msg;
  c.mark_used("x");
  c.check_all_used();  // the default read marks limits.max_memory_gb known
  auto d = CaseFile::parse("x = 1\n[limits]\nmax_memory_gb = 2.5\n", "t.toml");
  EXPECT_DOUBLE_EQ(d.memory_limit_bytes(), 2.5e9);
  msg = error_of([&] { d.check_memory("a scene", 3.0e9, "x"); });
  EXPECT_NE(msg.find("need about 3 GB, above the limit of 2.5 GB (limits.max_memory_gb); raise x"),
            std::string::npos)
      << msg;
  auto e = CaseFile::parse("[limits]\nmax_memory_gb = -1\n", "t.toml");
  msg = error_of([&] { e.memory_limit_bytes(); });
  EXPECT_EQ(msg, "t.toml:2: limits.max_memory_gb: = -1: must be > 0");
}

// Issue 34: what the fuzzer (tests/fuzz) and the review found in the reader itself.
TEST(CaseFile, ControlCharactersNonFiniteValuesAndBadIndicesAreInputErrors) {
  EXPECT_EQ(error_of([] { fsi::CaseFile::parse("a = 1\n[\x1d]\n", "c.toml"); }),
            "c.toml:2: control character 0x1d (a case file is TOML text: is it the right file?)");
  EXPECT_EQ(error_of([] { fsi::CaseFile::parse("[s]\nx = [1.0, nan]\n", "c.toml"); }),
            "c.toml:2: s.x[1] = nan: not a finite number (no key takes inf or nan)");
  EXPECT_EQ(error_of([] { fsi::CaseFile::parse("a = 1\n", "c.toml", {"s.x=-inf"}); }),
            "--set s.x=-inf: s.x = inf: not a finite number (no key takes inf or nan)");
  // std::stol once threw std::invalid_argument here, past every handler of InputError.
  EXPECT_EQ(error_of([] { fsi::CaseFile::parse("a = 1\n", "c.toml", {"a[x].b=1"}); }),
            "malformed key 'a[x].b': the index [x] is not a count below 10^9");
  EXPECT_EQ(
      error_of([] { fsi::CaseFile::parse("a = 1\n", "c.toml", {"a[99999999999999999999].b=1"}); }),
      "malformed key 'a[99999999999999999999].b': the index [99999999999999999999] is "
      "not a count below 10^9");
}

TEST(CaseFile, OverridesNobodyReadAreNamedOutsideTheOthersSections) {
  auto c = fsi::CaseFile::parse("[structure]\nmass = 1.0\n", "c.toml",
                                {"structure.mas=2", "fluid.x=1", "limits.max_steps=5"});
  (void)c.get_double("structure.mass");
  EXPECT_EQ(error_of([&] { c.check_overrides_used({"fluid"}); }),
            "--set structure.mas=2: unknown key 'structure.mas': nothing read it (did you mean "
            "'structure.mass'?)");
  (void)c.get_double("structure.mas");
  EXPECT_NO_THROW(c.check_overrides_used({"fluid"}));  // limits.* are every program's
  EXPECT_NE(error_of([&] { c.check_overrides_used({}); }).find("'fluid.x'"), std::string::npos);
}

TEST(CaseFile, NumberPairsNameEveryBadRowWithItsLine) {
  const std::string d = std::string(FSI_BINARY_DIR) + "/test_out/number_pairs";
  std::filesystem::create_directories(d + "/dir.csv");
  const auto rows = [&](const std::string& text) {
    std::ofstream(d + "/r.csv") << text;
    return fsi::read_number_pairs(d + "/r.csv", "reference curve");
  };
  const auto ok = rows("# t, y\n0, 1\n\n2;3 # a comment\n4\t5\n");
  ASSERT_EQ(ok.size(), 3u);
  EXPECT_EQ(ok[1].x, 2.0);
  EXPECT_EQ(ok[1].line, 4);
  const std::string f = d + "/r.csv";
  EXPECT_EQ(error_of([&] { rows("0,1\nx,1\n"); }),
            f + ":2: 'x' is not a number (a row is two numbers: x, y)");
  EXPECT_EQ(error_of([&] { rows("0,1\n1,inf\n"); }), f + ":2: 'inf' is not a finite number");
  EXPECT_EQ(error_of([&] { rows("0,1,2\n"); }),
            f + ":1: 3 fields, a row is two numbers (x, y) in a reference curve");
  EXPECT_EQ(error_of([&] { rows("-1e400,1\n"); }),
            f + ":1: '-1e400' is out of the range of a double (|x| < 1.8e308)");
  EXPECT_EQ(error_of([&] { fsi::read_number_pairs(d + "/dir.csv", "reference curve"); }),
            d + "/dir.csv: is a directory, not a regular file: give the reference curve itself");
}
