// Issue 34, second part: runs a user did not mean and keys that did nothing, refused by
// fluid_mps before it writes anything (exit 2, one line naming the key): [limits] (steps, ETA,
// Mach, gravity, particles), water with no wall, refinement zones outside the tank or following
// a structure that is not there, keys of a scheme that is off, [[output.reference]] without its
// analysis, reference curves with bad rows, a restart before its checkpoint. And the plan it
// prints before stepping. Real processes from build/bin; the exact last line and exit status.
#include <sys/stat.h>

#include <regex>

#include "bad_input_support.hpp"

namespace {

using namespace fsi::bad_input;

// 75 particles (5 x 3 x 5 at 20 mm) in a tank, 26 steps to end_time (tests/fluid_mps's kBase).
const std::string kTank = R"(end_time = 0.01
[fluid]
sound_speed = 10.0
artificial_viscosity = 0.05
[[fluid.region]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.06, 0.1]
spacing = 0.02
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0, 0.0]
max = [0.1, 0.06, 0.2]
[output]
frame_interval = 0.0
)";

struct Outcome {
  int code;
  std::string last;
  std::string log;
};

Outcome fluid(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> a = {bin("fluid_mps")};
  a.insert(a.end(), args.begin(), args.end());
  Process p = start(a, log);
  const int code = wait(p, 30);
  return {code, last_line(log), slurp(log)};
}

class FluidRefusals : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("OMP_NUM_THREADS", "1", 1);  // the ETA's thread count, and a shared machine
    dir = fresh_dir("fluid_refusals");
    tank = dir + "/tank.toml";
    write(tank, kTank);
  }
  std::string file(const std::string& name, const std::string& text) {
    write(dir + "/" + name, text);
    return dir + "/" + name;
  }
  std::string dir, tank;
};

TEST_F(FluidRefusals, RunsBeyondTheLimitsAndKeysThatDoNothingAreRefused) {
  const std::string e = "fluid_mps: error: ";
  const std::string zone_out =
      file("zone_out.toml", kTank +
                                "[[fluid.refinement_zone]]\nmin = [1.0, 0.0, 0.0]\n"
                                "max = [1.2, 0.06, 0.1]\nspacing = 0.01\n");
  const std::string zone_structure =
      file("zone_structure.toml",
           kTank +
               "[[fluid.refinement_zone]]\nbody = \"structure\"\ndistance = 0.05\n"
               "spacing = 0.01\n");
  std::string no_wall_text = kTank;
  no_wall_text.erase(no_wall_text.find("[[fluid.wall]]"),
                     no_wall_text.find("[output]") - no_wall_text.find("[[fluid.wall]]"));
  const std::string no_wall = file("no_wall.toml", no_wall_text);
  const std::string reference =
      file("reference.toml",
           kTank + "analysis = \"none\"\n[[output.reference]]\nname = \"x\"\nfile = \"x.csv\"\n");
  struct Row {
    std::vector<std::string> args;
    std::string line;
  };
  const std::vector<Row> rows = {
      // coarsen leaving a handful of particles
      {{tank, "--set", "coarsen=2"},
       "--set coarsen=2: the fluid has 4 particles (coarsen 2 applied), fewer than "
       "limits.min_particles = 10 (the default): too few to resolve any flow; refine the spacing "
       "(coarsen) or lower the limit"},
      {{tank, "--set", "limits.min_particles=100"},
       tank + ":8: the fluid has 75 particles, fewer than limits.min_particles = 100: too few to "
              "resolve any flow; refine the spacing (fluid.region[0].spacing) or lower the limit"},
      // gravity in the wrong unit
      {{tank, "--set", "gravity=[0,0,-1e6]"},
       "--set gravity=[0,0,-1e6]: gravity = [ 0, 0, -1000000.0 ]: |g| = 1e+06 m/s^2 is above "
       "limits.max_gravity = 1000 m/s^2 (the default) (about 100 g): is it the right unit? raise "
       "the limit to run it"},
      // a region at 1e6 m/s with c = 10 m/s
      {{tank, "--set", "fluid.region[0].velocity=[1e6,0,0]"},
       "--set fluid.region[0].velocity=[1e6,0,0]: fluid.region[0].velocity = [ 1000000.0, 0, 0 "
       "]: |v| = 1e+06 m/s is Mach 1e+05 against fluid.sound_speed = 10 m/s, above "
       "limits.max_mach = 5 (the default): a weakly compressible fluid needs |v| below c/10; "
       "raise fluid.sound_speed to 10 |v| or lower the speed"},
      // a dt_max and a viscosity that give billions of steps, an ETA above the limit
      {{tank, "--set", "fluid.dt_max=1e-12"},
       "--set fluid.dt_max=1e-12: fluid.dt_max = 9.9999999999999998e-13: about 1e+10 steps "
       "(end_time 0.01 s / dt 1e-12 s, set by fluid.dt_max), more than limits.max_steps = 1e+08 "
       "(the default): shorten end_time, enlarge the step or raise the limit"},
      {{tank, "--set", "fluid.viscosity=1e7"},
       "--set fluid.viscosity=1e7: fluid.viscosity = 10000000.0: about 2e+09 steps (end_time "
       "0.01 s / dt 5e-12 s, set by fluid.viscosity), more than limits.max_steps = 1e+08 (the "
       "default): shorten end_time, enlarge the step or raise the limit"},
      {{tank, "--set", "limits.max_eta_hours=1e-9"},
       tank + ":3: fluid.sound_speed = 10.0: about 25 steps (end_time 0.01 s / dt 0.0004 s, set "
              "by fluid.sound_speed) of 75 particles take about 0.0097 s on 1 thread(s), more "
              "than limits.max_eta_hours = 1e-09 h: shorten end_time, coarsen, enlarge the step "
              "or raise the limit"},
      {{tank, "--set", "limits.max_stepz=3"},
       "--set limits.max_stepz=3: unknown key 'limits.max_stepz' (did you mean "
       "'limits.max_steps'?)"},
      {{tank, "--set", "limits.max_steps=0"},
       "--set limits.max_steps=0: limits.max_steps: = 0: must be > 0"},
      // water with no wall under gravity
      {{no_wall},
       no_wall + ": [[fluid.wall]]: no wall given, and gravity pulls the water out of the domain "
                 "at once: add a tank (shape = \"tank\") or set gravity = [0.0, 0.0, 0.0]"},
      // keys of a scheme that is off
      {{tank, "--set", "fluid.diffusion_delta=0.2"},
       "--set fluid.diffusion_delta=0.2: fluid.diffusion_delta = 0.20000000000000001: delta "
       "scales the density diffusion, and fluid.density_diffusion = \"none\" turns it off: "
       "remove the key or choose a density_diffusion"},
      {{tank, "--set", "fluid.shifting_floor=0.05"},
       "--set fluid.shifting_floor=0.05: fluid.shifting_floor = 0.050000000000000003: it sets "
       "the particle shifting, and fluid.shifting = \"none\" turns it off: remove the key or "
       "choose a shifting"},
      // refinement zones: outside the tank, following a structure in a fluid-only run
      {{zone_out},
       zone_out + ":17: fluid.refinement_zone[0]: the box (1, 0, 0) to (1.2, 0.06, 0.1) lies "
                  "outside the tank fluid.wall[0] (inner box (0, 0, 0) to (0.1, 0.06, 0.2), "
                  "open above): no water reaches it; move fluid.refinement_zone[0].min / .max "
                  "inside it"},
      {{zone_structure},
       zone_structure + ":17: fluid.refinement_zone[0].body = 'structure': follows the coupled "
                        "structure, and this run has none (no [structure] section, no "
                        "--endpoint): follow a moving wall of the case or give a box (min, max)"},
      // reference curves without the analysis that reads them
      {{reference},
       reference + ":18: [[output.reference]]: reference curves are compared with the surge "
                   "front of output.analysis = \"dam_break\", and this case has "
                   "output.analysis = \"none\": set the analysis or remove the table"},
  };
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<std::string> args = rows[r].args;
    args.insert(args.end(), {"--out", dir + "/out"});
    const Outcome o = fluid(args, dir + "/row" + std::to_string(r) + ".log");
    EXPECT_EQ(o.code, 2) << "row " << r << ": " << o.log;
    EXPECT_EQ(o.last, e + rows[r].line) << "row " << r;
    EXPECT_EQ(lines(dir + "/row" + std::to_string(r) + ".log").size(), 1u) << o.log;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));  // nothing was written
}

// Reference curves (fsi::read_number_pairs): a row of text, a NaN, a third column, 1e400 and a
// directory are each named with the file and line; they used to be dropped, or read as "no data
// rows".
TEST_F(FluidRefusals, BadReferenceRowsAreNamedWithTheirLine) {
  std::filesystem::create_directories(dir + "/a_directory.csv");
  struct Row {
    std::string csv, line;
  };
  const std::vector<Row> rows = {
      {"# t, front\n0,1\n0.5,abc\n", ":3: 'abc' is not a number (a row is two numbers: x, y)"},
      {"0,1\nnan,1\n", ":2: 'nan' is not a finite number"},
      {"0,1\n0.5,1,2\n", ":2: 3 fields, a row is two numbers (x, y) in a reference curve"},
      {"0,1\n0.5\n", ":2: 1 field, a row is two numbers (x, y) in a reference curve"},
      {"0,1\n1e400,1\n", ":2: '1e400' is out of the range of a double (|x| < 1.8e308)"},
      {"# only a comment\n", ": reference 'x': 0 data rows, a curve needs at least 2 (t, front)"},
      {"", ": is a directory, not a regular file: give the reference curve itself"},
  };
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string csv =
        r + 1 == rows.size() ? dir + "/a_directory.csv" : dir + "/ref" + std::to_string(r) + ".csv";
    if (r + 1 != rows.size()) write(csv, rows[r].csv);
    const std::string c = file("ref" + std::to_string(r) + ".toml",
                               kTank +
                                   "analysis = \"dam_break\"\nlength_scale = 0.1\n"
                                   "[[output.reference]]\nname = \"x\"\nfile = \"" +
                                   csv + "\"\n");
    const Outcome o = fluid({c, "--out", dir + "/out"}, dir + "/ref" + std::to_string(r) + ".log");
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_EQ(o.last, "fluid_mps: error: " + c + ":20: " + csv + rows[r].line) << r;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

// The plan, on stdout before the first step: particles, levels, ghost cells, the step and the
// key that sets it, the steps, the memory and the ETA.
TEST_F(FluidRefusals, ThePlanIsPrintedBeforeStepping) {
  const Outcome o = fluid({tank, "--out", dir + "/ok"}, dir + "/plan.log");
  ASSERT_EQ(o.code, 0) << o.log;
  const std::regex plan(
      "fluid_mps: plan: 75 particles \\(3D, 1 level\\), [0-9]+ ghost cells; dt 0.0004 s \\(set "
      "by fluid.sound_speed\\), about 25 steps to t = 0.01 s; memory about [0-9.]+ MB; ETA "
      "about 0.0097 s on 1 thread \\(5.2 us per particle and step\\)");
  const auto l = lines(dir + "/plan.log");
  ASSERT_FALSE(l.empty());
  EXPECT_TRUE(std::regex_match(l.front(), plan)) << l.front();
  EXPECT_TRUE(contains(l.back(), "fluid_mps: 26 steps, 75 particles")) << o.log;
}

// A restart whose end_time lies before its checkpoint once ran no step and rewrote the finished
// run's summary; now refused, the folder as it was.
TEST_F(FluidRefusals, ARestartBeforeItsCheckpointIsRefused) {
  const std::string out = dir + "/run";
  Outcome o =
      fluid({tank, "--out", out, "--set", "output.checkpoint_interval=0.005"}, dir + "/r0.log");
  ASSERT_EQ(o.code, 0) << o.log;
  const std::string summary = slurp(out + "/summary.json");
  o = fluid({tank, "--restart", out, "--set", "output.checkpoint_interval=0.005", "--set",
             "end_time=0.004"},
            dir + "/r1.log");
  EXPECT_EQ(o.code, 2) << o.log;
  const std::regex line(
      "fluid_mps: error: --set end_time=0.004: end_time = 0.004 s lies before the checkpoint's "
      "t = 0.01[0-9]* s \\(" +
      out +
      "/checkpoints/fluid_mps_[0-9]+\\.h5\\): a restart continues the run; give --set "
      "end_time=T with T after it");
  EXPECT_TRUE(std::regex_match(o.last, line)) << o.last;
  EXPECT_EQ(slurp(out + "/summary.json"), summary);
}

// [limits] is every program's: structure_rigid knows the fluid's limits (it used to call them
// unknown keys) and still refuses a typo there.
TEST(Limits, EveryProgramKnowsTheLimitKeys) {
  const std::string dir = fresh_dir("limits_known");
  const std::string c = source("tests/coupling/cases/free_block.toml");
  Process p = start({bin("structure_rigid"), c, "--out", dir + "/out", "--endpoint",
                     "ipc://" + dir + "/nobody.ipc", "--set", "limits.max_steps=5", "--set",
                     "limits.max_mach=0.1", "--set", "coupling.connect_timeout=0.5"},
                    dir + "/a.log");
  EXPECT_EQ(wait(p, 30), 1) << slurp(p.log);  // no fluid: a run-time failure, not bad input
  EXPECT_FALSE(contains(slurp(p.log), "unknown key")) << slurp(p.log);
  p = start({bin("structure_rigid"), c, "--out", dir + "/out2", "--set", "limits.max_mahc=0.1"},
            dir + "/b.log");
  EXPECT_EQ(wait(p, 30), 2) << slurp(p.log);
  EXPECT_EQ(last_line(p.log),
            "structure_rigid: error: --set limits.max_mahc=0.1: unknown key 'limits.max_mahc' "
            "(did you mean 'limits.max_mach'?)");
}

// output.frame_interval = 0 is documented as "first and last only": structure_rigid refused it
// ("must be > 0") while the fluid took it. Coupled to the stand-in fluid (a fraction of a second).
TEST(StructureRigid, AFrameIntervalOfZeroWritesTheFirstAndTheLastFrame) {
  const std::string dir = fresh_dir("rigid_frames");
  setenv("FSI_FLUID_EXE", bin("fsi_fluid_peer").c_str(), 1);
  const auto frames = [&](const std::string& name, const std::vector<std::string>& sets) {
    std::vector<std::string> a = {bin("fsi"), "run", source("tests/coupling/cases/free_block.toml"),
                                  "--out", dir + "/" + name};
    a.insert(a.end(), sets.begin(), sets.end());
    Process p = start(a, dir + "/" + name + ".log");
    EXPECT_EQ(wait(p, 60), 0) << slurp(p.log);
    std::size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir + "/" + name + "/structure/cells"))
      n += e.path().extension() == ".h5";
    return n;
  };
  EXPECT_EQ(frames("zero", {"--set", "output.frame_interval=0"}), 2u);
  EXPECT_GT(frames("default", {}), 2u);  // end_time / 20
  unsetenv("FSI_FLUID_EXE");
  Process p = start({bin("structure_rigid"), source("tests/coupling/cases/free_block.toml"),
                     "--out", dir + "/neg", "--set", "output.frame_interval=-1"},
                    dir + "/neg.log");
  EXPECT_EQ(wait(p, 30), 2);
  EXPECT_EQ(last_line(p.log),
            "structure_rigid: error: --set output.frame_interval=-1: output.frame_interval = -1: "
            "must be >= 0 (0: first and last only)");
}

}  // namespace
