// Bad input and run-time failures of the fluid_mps executable: one line naming what is wrong and
// a non-zero exit, with what was written so far readable.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "run_helpers.hpp"

using mps_test::run_fluid;

namespace {
const std::string kBase = R"(end_time = 0.01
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

std::string write_case(const std::string& tag, const std::string& text) {
  const std::string path = std::string(FSI_BINARY_DIR) + "/fluid_test_" + tag + ".toml";
  mps_test::write_text(path, text);
  return path;
}

std::string out_dir(const std::string& tag) {
  return std::string(FSI_BINARY_DIR) + "/fluid_test_out_" + tag;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }
}  // namespace

TEST(FluidCli, HelpAndAGoodCaseSucceed) {
  EXPECT_EQ(run_fluid("--help", "help").rc, 0);
  const auto r = run_fluid(write_case("good", kBase) + " --out " + out_dir("good"), "good");
  EXPECT_EQ(r.rc, 0) << r.err;
  const auto summary = mps_test::read_text(out_dir("good") + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos);
  EXPECT_NE(mps_test::read_text(out_dir("good") + "/case.resolved.toml").find("sound_speed"),
            std::string::npos);
  EXPECT_NE(mps_test::read_text(out_dir("good") + "/particles.xdmf").find("Xdmf"),
            std::string::npos);
}

TEST(FluidCli, TheSummaryNamesTheScheme) {
  // summary.json says which fluid scheme made the figures (fluid_mps/README.md, "Schemes").
  for (const std::string scheme : {"seed", "enhanced"}) {
    const auto r = run_fluid(write_case("scheme_" + scheme, kBase) + " --out " +
                                 out_dir("scheme_" + scheme) + " --set fluid.scheme=" + scheme,
                             "scheme_" + scheme);
    EXPECT_EQ(r.rc, 0) << r.err;
    const auto summary = mps_test::read_text(out_dir("scheme_" + scheme) + "/summary.json");
    EXPECT_NE(summary.find("\"scheme\": \"" + scheme + "\""), std::string::npos) << summary;
  }
}

TEST(FluidCli, UnknownKeyIsNamed) {
  auto text = kBase;
  text.replace(text.find("sound_speed"), 0, "sound_sped = 3.0\n");
  const auto r = run_fluid(write_case("unknown", text) + " --out " + out_dir("unknown"), "unknown");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("fluid.sound_sped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".toml:3:"), std::string::npos) << r.err;  // file:line
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, NegativeSpacingIsNamed) {
  const auto r = run_fluid(write_case("neg", kBase) + " --out " + out_dir("neg") +
                               " --set fluid.region[0].spacing=-0.02",
                           "neg");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("fluid.region[0].spacing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-0.02"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, ARefinementZoneThatCannotSplitIsNamed) {
  // 0.02 m particles cannot split into 0.015 m children (issue 22): one line, exit 2, the key.
  const auto r = run_fluid(write_case("zone", kBase + "[[fluid.refinement_zone]]\n"
                                                      "min = [0.0, 0.0, 0.0]\n"
                                                      "max = [0.05, 0.06, 0.05]\n"
                                                      "spacing = 0.015\n") +
                               " --out " + out_dir("zone"),
                           "zone");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("fluid.refinement_zone[0].spacing"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // And a zone that can runs (a 3D tank, 8 children per particle in the zone).
  const auto ok = run_fluid(write_case("zone_ok", kBase + "[[fluid.refinement_zone]]\n"
                                                          "min = [0.0, 0.0, 0.0]\n"
                                                          "max = [0.05, 0.06, 0.05]\n"
                                                          "spacing = 0.01\n") +
                                " --out " + out_dir("zone_ok"),
                            "zone_ok");
  EXPECT_EQ(ok.rc, 0) << ok.err;
  const std::string json = mps_test::read_text(out_dir("zone_ok") + "/summary.json");
  EXPECT_GT(mps_test::json_number(json, "refinement_splits"), 0) << json;
}

TEST(FluidCli, MistypedChoicesAreNamed) {
  // A choice key with a value outside its list: the key, the value and the choices, one line.
  for (const std::string kv :
       {"fluid.pressure_gradient=corected", "fluid.collision_walls=tank",
        "fluid.collision_particles=surfce", "fluid.cross_level_gradient=diference"}) {
    const std::string key = kv.substr(0, kv.find('='));
    const std::string value = kv.substr(kv.find('=') + 1);
    const auto r = run_fluid(
        write_case("choice", kBase) + " --out " + out_dir("choice") + " --set " + kv, "choice");
    EXPECT_EQ(r.rc, 2) << kv;
    EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(value), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("choose"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
}

TEST(FluidCli, CrossLevelDifferenceNeedsTheCorrectedGradientAndTheContinuityDensity) {
  // fluid.cross_level_gradient = "difference" is a form of the corrected gradient, and with the
  // summation density an interface came apart (fluid_mps/README.md, "The level interface"): each
  // missing prerequisite is one line naming the key and what it needs, exit 2.
  const std::pair<std::string, std::string> cases[] = {
      {" --set fluid.cross_level_gradient=difference --set fluid.pressure_gradient=corrected",
       "fluid.density_model"},
      {" --set fluid.cross_level_gradient=difference --set fluid.density_model=continuity",
       "fluid.pressure_gradient"},
      {" --set fluid.scheme=enhanced --set fluid.cross_level_gradient=difference"
       " --set fluid.pressure_gradient=sum",
       "fluid.pressure_gradient"}};
  for (const auto& [sets, needs] : cases) {
    const auto r =
        run_fluid(write_case("xlevel", kBase) + " --out " + out_dir("xlevel") + sets, "xlevel");
    EXPECT_EQ(r.rc, 2) << sets;
    EXPECT_NE(r.err.find("fluid.cross_level_gradient"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needs), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
  // The enhanced preset with the summation density falls back to the symmetric form: it runs.
  const auto ok = run_fluid(write_case("xlevel_ok", kBase) + " --out " + out_dir("xlevel_ok") +
                                " --set fluid.scheme=enhanced --set fluid.density_model=summation"
                                " --set fluid.density_diffusion=none",
                            "xlevel_ok");
  EXPECT_EQ(ok.rc, 0) << ok.err;
}

TEST(FluidCli, ParticlesOverlappingAWallAreRejected) {
  auto text = kBase;
  text.replace(text.find("max = [0.1, 0.06, 0.1]"), 22, "max = [0.14, 0.06, 0.1]");
  const auto r = run_fluid(write_case("overlap", text) + " --out " + out_dir("overlap"), "overlap");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("overlaps wall fluid.wall[0]"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, EmptyFluidRegionIsRejected) {
  // Thinner than one spacing: no particle fits.
  const auto r = run_fluid(write_case("empty", kBase) + " --out " + out_dir("empty") +
                               " --set fluid.region[0].max=[0.1,0.01,0.1]",
                           "empty");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("fluid.region[0]: the region holds no particles"), std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, MissingFilesAreNamed) {
  auto r = run_fluid("/nonexistent/case.toml --out " + out_dir("missing"), "missing");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("/nonexistent/case.toml"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // A missing reference file of the dam break analysis.
  auto text = kBase +
              "analysis = \"dam_break\"\nlength_scale = 0.1\n[[output.reference]]\n"
              "name = \"exp\"\nfile = \"no_such_reference.csv\"\n";
  r = run_fluid(write_case("noref", text) + " --out " + out_dir("noref"), "noref");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("no_such_reference.csv"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, NaNInTheStateStopsTheRunAndKeepsTheOutput) {
  // A NaN in the input is bad input...
  auto text = kBase;
  text.replace(0, 0, "gravity = [0.0, 0.0, nan]\n");
  auto r = run_fluid(write_case("naninput", text) + " --out " + out_dir("naninput"), "naninput");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("gravity"), std::string::npos) << r.err;
  // ... and one that arises in the state (c^2 overflows: P = inf * 0) is a run-time failure
  // (the [limits] that would refuse its 1e200 steps up front lifted: the NaN is the point).
  r = run_fluid(write_case("nan", kBase) + " --out " + out_dir("nan") +
                    " --set fluid.sound_speed=1e200 --set limits.max_steps=1e300"
                    " --set limits.max_eta_hours=1e300",
                "nan");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("non-finite state"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  const auto summary = mps_test::read_text(out_dir("nan") + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed: non-finite"), std::string::npos) << summary;
  EXPECT_NE(mps_test::read_text(out_dir("nan") + "/timeseries.csv").find("t,dt"),
            std::string::npos);
}

TEST(FluidCli, AParticleLeavingTheDomainStopsTheRun) {
  auto text = kBase;
  text.replace(text.find("spacing = 0.02"), 0, "velocity = [0.0, 0.0, 20.0]\n");
  const auto r = run_fluid(write_case("leave", text) + " --out " + out_dir("leave") +
                               " --set fluid.domain_max=[0.2,0.2,0.25] --set end_time=0.1",
                           "leave");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("left the domain"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(mps_test::read_text(out_dir("leave") + "/summary.json").find("left the domain"),
            std::string::npos);
}

// ---- bad scenes refused before they run (issue 19) ----

TEST(FluidCli, ASceneTooBigIsRefusedBeforeAllocating) {
  // coarsen = 0.01 makes the 75 particles 75 million and the walls' cells 1e-5 m 8e12 cells:
  // both refused at once with the numbers and the key to change, instead of allocating until
  // the memory runs out.
  auto r = run_fluid(
      write_case("huge", kBase) + " --out " + out_dir("huge") + " --set coarsen=0.01", "huge");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--set coarsen=0.01: fluid: about 7.5e+07 particles need about"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("GB, above the limit of"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("limits.max_memory_gb"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("raise coarsen"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  r = run_fluid(write_case("hugewall", kBase) + " --out " + out_dir("hugewall") +
                    " --set fluid.wall[0].cell_size=1e-5",
                "hugewall");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("ghost cells need about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("raise fluid.wall[0].cell_size"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // The limit is a case key: tight, it refuses the small scene; generous, the scene runs.
  r = run_fluid(write_case("limit", kBase) + " --out " + out_dir("limit") +
                    " --set limits.max_memory_gb=0.0001",
                "limit");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("above the limit of 0.0001 GB (limits.max_memory_gb)"), std::string::npos)
      << r.err;
  r = run_fluid(write_case("limitok", kBase) + " --out " + out_dir("limitok") +
                    " --set limits.max_memory_gb=1",
                "limitok");
  EXPECT_EQ(r.rc, 0) << r.err;
}

TEST(FluidCli, RunningOutOfMemoryIsOneLineNotAnAbort) {
  // The estimate let through (limit raised), the address space capped at 250 MB, below what
  // the scene needs (600,000 particles, about 450 MB): std::bad_alloc becomes a run-time error
  // line, exit 1. (A short end_time: were the cap not reached, the run would end at once.)
  // The child inherits the soft limit; this process gets its own back afterwards.
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_AS, &saved), 0);
  rlimit capped = saved;
  capped.rlim_cur = 250ul << 20;
  if (saved.rlim_max != RLIM_INFINITY && saved.rlim_max < capped.rlim_cur) GTEST_SKIP();
  ASSERT_EQ(setrlimit(RLIMIT_AS, &capped), 0);
  const auto r =
      run_fluid(write_case("oom", kBase) + " --out " + out_dir("oom") +
                    " --set limits.max_memory_gb=1000" + " --set fluid.region[0].spacing=0.001",
                "oom");
  setrlimit(RLIMIT_AS, &saved);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("fluid_mps: error: out of memory (std::bad_alloc)"), std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, WaterOutsideTheTankIsRefused) {
  // The region beside the tank: the default domain would grow to hold it and the water fall.
  auto r = run_fluid(write_case("outside", kBase) + " --out " + out_dir("outside") +
                         " --set fluid.region[0].min=[0.5,0.0,0.0]" +
                         " --set fluid.region[0].max=[0.6,0.06,0.1]",
                     "outside");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("fluid.region[0]: particle at (0.51, 0.01, 0.01) lies outside the tank "
                       "fluid.wall[0]"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // Below the floor, carved out of the floor's cells: still outside.
  r = run_fluid(write_case("below", kBase) + " --out " + out_dir("below") +
                    " --set fluid.region[0].min=[0.0,0.0,-0.2]" +
                    " --set fluid.region[0].max=[0.1,0.06,-0.1]" +
                    " --set fluid.region[0].carve_walls=true",
                "below");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("lies outside the tank fluid.wall[0]"), std::string::npos) << r.err;
  // An explicit domain that leaves water out.
  r = run_fluid(write_case("domain", kBase) + " --out " + out_dir("domain") +
                    " --set fluid.domain_max=[0.1,0.06,0.05]",
                "domain");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("fluid.domain_max = (0.1, 0.06, 0.05): the fluid particle at"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, WallCellsTooLargeAreRefused) {
  // Ten times the tank: refused against the particles' reach (k l = 2.9 x 0.02 m) ...
  auto r = run_fluid(write_case("bigcell", kBase) + " --out " + out_dir("bigcell") +
                         " --set fluid.wall[0].cell_size=1.0",
                     "bigcell");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("fluid.wall[0].cell_size = 1 m: larger than the particles' reach k l = "
                       "0.058 m"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // ... and, within the reach (k = 3.1: 0.062 m), against the tank's inner size (0.06 m across).
  r = run_fluid(write_case("tankcell", kBase) + " --out " + out_dir("tankcell") +
                    " --set fluid.radius_factor=3.1 --set fluid.wall[0].cell_size=0.0615",
                "tankcell");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("fluid.wall[0].cell_size = 0.0615 m: larger than the tank's inner size "
                       "(0.1, 0.06, 0.2) m"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, AMisspelledRequiredKeyIsNamedWithItsTypo) {
  auto text = kBase;
  text.replace(0, 8, "end_tim");  // "end_time" -> "end_tim"
  const auto r = run_fluid(write_case("typo", text) + " --out " + out_dir("typo"), "typo");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find(".toml:1: missing key 'end_time' (found 'end_tim': a typo?)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(FluidCli, CouplingTyposAreRefusedInAnUncoupledRun) {
  const auto r = run_fluid(
      write_case("ctypo", kBase + "[coupling]\nexchange_evry = 2\n") + " --out " + out_dir("ctypo"),
      "ctypo");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("unknown key 'coupling.exchange_evry' (did you mean "
                       "'coupling.exchange_every'?)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // A bad value there too, though nothing is coupled.
  const auto v = run_fluid(
      write_case("cval", kBase + "[coupling]\nexchange_every = 0\n") + " --out " + out_dir("cval"),
      "cval");
  EXPECT_EQ(v.rc, 2) << v.err;
  EXPECT_NE(v.err.find("coupling.exchange_every = 0"), std::string::npos) << v.err;
}

TEST(FluidScenes, PrescribedMotionWallPushesTheWater) {
  // A piston (a box moved through the hexahedral-body API) advancing into the water at 0.2 m/s:
  // the water resists, so the fluid force on the piston points against its motion.
  const std::string text = R"(end_time = 0.05
[fluid]
sound_speed = 10.0
artificial_viscosity = 0.1
[[fluid.region]]
min = [0.1, 0.0, 0.0]
max = [0.3, 0.06, 0.1]
spacing = 0.02
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0, 0.0]
max = [0.3, 0.06, 0.2]
[[fluid.wall]]
name = "piston"
shape = "box"
min = [0.04, 0.0, 0.0]
max = [0.1, 0.06, 0.14]
motion = "translate"
velocity = [0.2, 0.0, 0.0]
[output]
frame_interval = 0.0
average_last = 0.5
)";
  const auto r = run_fluid(write_case("piston", text) + " --out " + out_dir("piston"), "piston");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto summary = mps_test::read_text(out_dir("piston") + "/summary.json");
  const double fx = mps_test::json_array_item(summary, "piston", "force_avg_N", 0);
  std::printf("piston force x %.3f N\n", fx);
  EXPECT_LT(fx, 0.0);
  // Its ghost cells moved with it: the walls frames carry every cell of both walls.
  EXPECT_NE(mps_test::read_text(out_dir("piston") + "/walls.xdmf").find("Xdmf"), std::string::npos);
}

TEST(FluidScenes, MixingResolutionsBreaksNothing) {
  // A two-level column (10 mm on top of 20 mm) collapses: coarse and fine particles mix
  // (GUIDE section 2). The run must finish with every particle in the tank and no NaN.
  const std::string text = R"(end_time = 0.25
[fluid]
sound_speed = 15.0
artificial_viscosity = 0.05
[[fluid.region]]
min = [0.0, 0.0, 0.1]
max = [0.1, 0.06, 0.2]
spacing = 0.01
[[fluid.region]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.06, 0.1]
spacing = 0.02
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0, 0.0]
max = [0.4, 0.06, 0.3]
condition = "slip"
[output]
analysis = "dam_break"
length_scale = 0.1
frame_interval = 0.0
)";
  const auto r = run_fluid(write_case("mixing", text) + " --out " + out_dir("mixing"), "mixing");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto summary = mps_test::read_text(out_dir("mixing") + "/summary.json");
  const double front = mps_test::json_number(summary, "front_final_over_L");
  std::printf("two-level collapse: front %.2f L after 0.25 s\n", front);
  EXPECT_GT(front, 2.0);  // the surge ran out along the floor
}

TEST(FluidScenes, ShippedCasesReadCleanly) {
  // Every scene in cases/ parses, passes check_all_used() and takes a few steps (coarsened).
  for (const char* c :
       {"hydrostatic/case1", "hydrostatic/case2", "hydrostatic/case3", "dam_break/dam_break"}) {
    const std::string name = std::string(c).substr(std::string(c).find('/') + 1);
    const auto r = run_fluid(std::string(FSI_SOURCE_DIR) + "/cases/" + c + ".toml --out " +
                                 out_dir(name) + " --set coarsen=4 --set end_time=0.002",
                             name);
    EXPECT_EQ(r.rc, 0) << c << ": " << r.err;
  }
}
