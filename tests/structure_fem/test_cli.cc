// structure_fem end to end as a user runs it: the cantilever scene, its summary.json and its
// HDF5 + XDMF frames, and bad input as one line on stderr with exit status 2.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {
const std::string kExe = std::string(FSI_BINARY_DIR) + "/bin/structure_fem";
const std::string kCase = std::string(FSI_SOURCE_DIR) + "/cases/cantilever/cantilever.toml";
const std::string kOut = std::string(FSI_BINARY_DIR) + "/test_structure_fem_cli";

struct Result {
  int status;
  std::string err;
};

Result run(const std::string& args) {
  fs::create_directories(kOut);
  const std::string err = kOut + "/stderr.txt";
  const int rc = std::system((kExe + " " + args + " > /dev/null 2> " + err).c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double json_number(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\":");
  if (p == std::string::npos) return NAN;
  return std::strtod(json.c_str() + p + key.size() + 3, nullptr);
}

// Error lines: "structure_fem: error: ..." once, nothing else but progress lines.
std::string error_line(const std::string& err) {
  std::istringstream in(err);
  std::string line, found;
  int n = 0;
  while (std::getline(in, line))
    if (line.rfind("structure_fem: error:", 0) == 0) found = line, ++n;
  return n == 1 ? found : "";
}
}  // namespace

TEST(StructureFemCli, CantileverSceneWritesSummaryAndFrames) {
  const std::string out = kOut + "/cantilever";
  fs::remove_all(out);
  // A coarser mesh than the scene's, so that the test stays short.
  const auto r = run(kCase + " --out " + out + " --set structure.geometry.cells=[3,2,20]");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string s = read(out + "/summary.json");
  const double f = json_number(s, "first_frequency_hz");
  const double ref = json_number(s, "reference_frequency_hz");
  EXPECT_NEAR(json_number(s, "euler_bernoulli_frequency_hz"), 6.058, 1e-3) << s;
  EXPECT_NEAR(f / ref, 1.0, 0.06) << s;
  EXPECT_GT(json_number(s, "steps"), 100);
  EXPECT_GT(json_number(s, "wall_time_s"), 0);
  EXPECT_LT(json_number(s, "energy_drift"), 0.01) << s;
  EXPECT_TRUE(fs::exists(out + "/case.resolved.toml"));
  // timeseries.csv: a header and rows every output.timeseries_interval
  const std::string csv = read(out + "/timeseries.csv");
  EXPECT_EQ(csv.rfind("t,tip_ux,tip_uy,tip_uz,kinetic", 0), 0u) << csv.substr(0, 80);
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 500);
  // XDMF lists HDF5 frames that exist and are HDF5 files.
  const std::string xdmf = read(out + "/structure.xdmf");
  EXPECT_NE(xdmf.find("frames/structure_000000.h5"), std::string::npos);
  EXPECT_NE(xdmf.find("displacement"), std::string::npos);
  EXPECT_NE(xdmf.find("von_mises"), std::string::npos);
  int frames = 0;
  for (const auto& e : fs::directory_iterator(out + "/frames")) {
    const std::string h5 = read(e.path().string());
    EXPECT_EQ(h5.substr(0, 4), "\x89HDF") << e.path();
    // 252 shared nodes x (3 + 3 + 3) doubles and 120 cells x (8 indices + 1 double) at least
    EXPECT_GT(h5.size(), 252u * 9 * 8 + 120u * (8 * 4 + 8)) << e.path();
    ++frames;
  }
  EXPECT_GE(frames, 14);  // t = 0 and every 0.05 s up to 0.7 s
  EXPECT_LE(frames, 15);
}

// The plate of cases/dam_break_elastic_2d alone (issue 17): its first natural frequency against
// the plane-strain Timoshenko beam, 5.970 Hz per metre (E' = E at nu = 0). Q1 on 2 mm squares
// locks by +0.7% (README, like 3D 6 x 1 x 40): allowance 2%, from above.
TEST(StructureFemCli, PlaneDamBreakPlateVibratesAtThePlaneStrainFrequency) {
  const std::string plate = std::string(FSI_SOURCE_DIR) + "/cases/dam_break_elastic_2d/plate.toml";
  const std::string out = kOut + "/plate_2d";
  fs::remove_all(out);
  const Result r = run(plate + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string s = read(out + "/summary.json");
  EXPECT_EQ(json_number(s, "dimension"), 2);
  EXPECT_NE(s.find("per_metre_of_depth"), std::string::npos);
  EXPECT_NEAR(json_number(s, "mass_kg"), 2500 * 0.012 * 0.080, 1e-12);  // kg per metre
  EXPECT_NEAR(json_number(s, "reference_frequency_hz"), 5.970, 0.001);
  const double f = json_number(s, "first_frequency_hz");
  EXPECT_GE(json_number(s, "frequency_periods"), 3);
  EXPECT_GT(f, 5.970);
  EXPECT_LT(f / 5.970, 1.02);
  EXPECT_LT(json_number(s, "energy_drift"), 1e-3);
}

TEST(StructureFemCli, StaticAnalysis) {
  const std::string out = kOut + "/static";
  const auto r = run(kCase + " --out " + out +
                     " --set structure.analysis=static --set structure.geometry.cells=[3,2,20]");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string s = read(out + "/summary.json");
  EXPECT_GE(json_number(s, "newton_iterations"), 1) << s;
  EXPECT_NE(s.find("\"status\": \"ok\""), std::string::npos) << s;
  EXPECT_TRUE(fs::exists(out + "/structure.xdmf"));
}

TEST(StructureFemCli, BadInputIsOneLineAndExitStatusTwo) {
  const std::string out = " --out " + kOut + "/bad";
  struct Case {
    std::string args, expect;
  } cases[] = {
      {kCase + out + " --set structure.densty=1.0", "unknown key 'structure.densty'"},
      {kCase + out + " --set structure.youngs_modulus=-1.0", "structure.youngs_modulus"},
      {kCase + out + " --set structure.density=0.0", "structure.density"},
      {kCase + out + " --set structure.poisson_ratio=0.5", "structure.poisson_ratio = 0.5"},
      {kCase + out + " --set structure.fixed=[]", "no fixed face"},
      {kCase + out + " --set structure.geometry.type=mesh --set structure.geometry.file=nope.msh",
       "does not exist"},
      {std::string("/no/such/case.toml") + out, "cannot open case file"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    const std::string line = error_line(r.err);
    EXPECT_NE(line.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(StructureFemCli, BadScenesAreRefusedBeforeTheMeshIsBuilt) {
  const std::string out = " --out " + kOut + "/bad_scene";
  // coarsen = 0.001: 3,000 x 37,000 x 20,000 elements would end in std::bad_alloc; refused with
  // the counts, the estimate, the limit and the key.
  auto r = run(kCase + out + " --set coarsen=0.001");
  EXPECT_EQ(r.status, 2) << r.err;
  std::string line = error_line(r.err);
  EXPECT_NE(line.find("--set coarsen=0.001: structure: 3e+03 x 3.7e+04 x 2e+04 = 2.22e+12 "
                      "elements"),
            std::string::npos)
      << r.err;
  EXPECT_NE(line.find("GB, above the limit of"), std::string::npos) << r.err;
  EXPECT_NE(line.find("raise coarsen or the limit"), std::string::npos) << r.err;
  // The limit is the case's to set: the seed's 2,220 elements do not fit in 1 MB.
  r = run(kCase + out + " --set limits.max_memory_gb=0.001");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(error_line(r.err).find("above the limit of 0.001 GB (limits.max_memory_gb); raise "
                                   "structure.geometry.cells"),
            std::string::npos)
      << r.err;
  // A [coupling] typo in a standalone run.
  r = run(kCase + out + " --set coupling.peer_timeot=3.0");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(error_line(r.err).find("unknown key 'coupling.peer_timeot' (did you mean "
                                   "'coupling.peer_timeout'?)"),
            std::string::npos)
      << r.err;
}

TEST(StructureFemCli, AMisspelledRequiredKeyIsNamedWithItsTypo) {
  std::string text = read(kCase);
  const std::string from = "density = 2500.0";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "densty = 2500.0");
  fs::create_directories(kOut);
  const std::string path = kOut + "/densty.toml";
  std::ofstream(path) << text;
  const auto r = run(path + " --out " + kOut + "/densty");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(error_line(r.err).find("missing key 'structure.density' (found 'structure.densty': a "
                                   "typo?)"),
            std::string::npos)
      << r.err;
}

TEST(StructureFemCli, AFailedRunWritesASummarySayingWhy) {
  // Coupled to a fluid that never answers: a run-time failure (exit 1) after the output folder
  // exists, which leaves summary.json with the status and the error, as fluid_mps does.
  const std::string out = kOut + "/failed";
  fs::remove_all(out);
  const auto r = run(kCase + " --out " + out + " --endpoint ipc://" + kOut + "/nobody.ipc" +
                     " --set coupling.connect_timeout=0.5 --set coupling.heartbeat_interval=0.1");
  EXPECT_EQ(r.status, 1) << r.err;
  const std::string line = error_line(r.err);
  EXPECT_NE(line.find("no fluid at"), std::string::npos) << r.err;
  const std::string s = read(out + "/summary.json");
  EXPECT_NE(s.find("\"status\": \"failed: "), std::string::npos) << s;
  EXPECT_NE(s.find("no fluid at"), std::string::npos) << s;
  EXPECT_NE(s.find("\"program\": \"structure_fem\""), std::string::npos) << s;
}

TEST(StructureFemCli, Help) {
  const auto r = run("--help");
  EXPECT_EQ(r.status, 0);
}
