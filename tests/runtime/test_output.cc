// CSV, summary.json and the command line.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "fsi/cli.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("fsi_test_" + name);
  std::filesystem::remove_all(d);
  fsi::make_output_dir(d.string());
  return d.string();
}
}  // namespace

TEST(Output, CsvRowsAreReadableWhileTheWriterLives) {
  const std::string dir = temp_dir("csv");
  fsi::CsvWriter csv(dir + "/ts.csv", {"t", "front_x"});
  csv.row({0.0, 0.146});
  csv.row({0.01, 0.15});
  EXPECT_EQ(slurp(dir + "/ts.csv"), "t,front_x\n0,0.146\n0.01,0.15\n");
  EXPECT_THROW(csv.row({1.0}), fsi::RunError);
}

TEST(Output, SummaryJsonIsValidAndOrdered) {
  const std::string dir = temp_dir("json");
  fsi::Json inner;
  inner.set("x", 1.5);
  fsi::Json j;
  j.set("steps", std::int64_t{42}).set("name", std::string("a\"b")).set("ok", true);
  j.set("nan", std::nan("")).set("v", std::vector<double>{1, 2}).set("inner", inner);
  fsi::write_summary(dir, j);
  EXPECT_EQ(slurp(dir + "/summary.json"),
            "{\n  \"steps\": 42,\n  \"name\": \"a\\\"b\",\n  \"ok\": true,\n  \"nan\": null,\n"
            "  \"v\": [1, 2],\n  \"inner\": {\n    \"x\": 1.5\n  }\n}\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json.tmp"));
}

TEST(Output, OutputDirThatCannotBeMadeIsNamed) {
  try {
    fsi::make_output_dir("/proc/forbidden/x");
    FAIL();
  } catch (const fsi::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/forbidden/x"), std::string::npos);
  }
}

TEST(CommandLine, ParsesCaseOutSetAndExtras) {
  const char* argv[] = {"prog",       "cases/a/b.toml",       "--set",          "fluid.c=20",
                        "--endpoint", "tcp://127.0.0.1:5555", "--set=coarsen=2"};
  auto cl = fsi::parse_command_line(7, const_cast<char**>(argv), {"--endpoint"});
  EXPECT_EQ(cl.case_path, "cases/a/b.toml");
  EXPECT_EQ(cl.out_dir, "out/b");
  ASSERT_EQ(cl.overrides.size(), 2u);
  EXPECT_EQ(cl.overrides[1], "coarsen=2");
  EXPECT_EQ(cl.opts["--endpoint"], "tcp://127.0.0.1:5555");
  const char* bad[] = {"prog", "a.toml", "--outt", "x"};
  EXPECT_THROW(fsi::parse_command_line(4, const_cast<char**>(bad)), fsi::InputError);
  const char* none[] = {"prog"};
  EXPECT_THROW(fsi::parse_command_line(1, const_cast<char**>(none)), fsi::InputError);
}

// Issue 34: an empty --out would write into the current folder, a second --out (or a second
// --endpoint) silently win over the first: refused with one line naming both values.
TEST(CommandLine, AnEmptyOrRepeatedOutIsRefused) {
  auto error_of = [](std::vector<const char*> argv, std::vector<std::string> extra = {}) {
    try {
      fsi::parse_command_line(static_cast<int>(argv.size()), const_cast<char**>(argv.data()),
                              extra);
    } catch (const fsi::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of({"prog", "a.toml", "--out", ""}),
            "--out '': empty folder name (give a folder)");
  EXPECT_EQ(error_of({"prog", "a.toml", "--out", "x", "--out", "y"}),
            "--out given twice ('x', then 'y'): give one output folder");
  EXPECT_EQ(error_of({"prog", "--out", "x", "a.toml", "--out", "x"}),
            "--out given twice ('x', then 'x'): give one output folder");
  EXPECT_EQ(error_of({"prog", "a.toml", "--endpoint", "ipc://a", "--endpoint", "ipc://b"},
                     {"--endpoint"}),
            "--endpoint given twice ('ipc://a', then 'ipc://b'): give it once");
  // --set is the one option meant to be repeated.
  EXPECT_EQ(error_of({"prog", "a.toml", "--set", "a=1", "--set", "b=2", "--out", "x"}), "accepted");
}

// A restarted run's progress line (issue 18): the rate and the ETA count from the segment's
// first step, not from step 0 at t = 0 (a run restarted at 50 % once claimed 700 steps/s and an
// ETA of half a minute for an hour's work).
TEST(Progress, ARestartedRunsRateAndEtaCountFromItsFirstStep) {
  fsi::Progress progress("p", 100.0, 0.0);
  testing::internal::CaptureStderr();
  progress.update(1000, 0.50);  // the checkpoint's step and time: no line yet
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  progress.update(1010, 0.51);
  const std::string line = testing::internal::GetCapturedStderr();
  double rate = 0, eta = 0;
  const auto at = line.find(")  ");
  ASSERT_NE(at, std::string::npos) << line;
  ASSERT_EQ(std::sscanf(line.c_str() + at + 3, "%lf steps/s  ETA %lf s", &rate, &eta), 2) << line;
  // 10 steps for 0.01 s in el = 10 / rate seconds: the 99.49 s left take 9,949 el (to 1 %:
  // the line rounds). Counted from step 0 the same line read 1010 / el steps/s and an ETA of
  // 195 el, a product of 19,700.
  EXPECT_NEAR(eta * rate / 10.0, 9949.0, 100.0) << line;
}
