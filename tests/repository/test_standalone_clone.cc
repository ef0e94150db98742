// The repository stands alone (issue 19): a user gets a clone and nothing beside it. The
// committed HEAD of the source tree is cloned into an empty folder outside it; a scene runs
// there from the clone's case file (the build's fluid_mps) and the clone's report scripts draw
// it against the reference curves the clone carries in reference/. Nothing may come from the
// source tree or from a folder next to it (where the reference curves used to be read from).
//
// What is tested is what was committed: an uncommitted edit is not in the clone.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

// A checkout owned by another user than the one running the tests (a CI runner, a container)
// is still a repository to clone: git's ownership check would otherwise refuse it.
const std::string kGit = "git -c safe.directory='*'";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command, its output into `log`; the exit status (-1 if it did not exit).
int sh(const std::string& cmd, const fs::path& log) {
  const int st = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// The `"file": "..."` strings of summary.json's front_vs_reference.
std::vector<std::string> reference_files(const std::string& json) {
  std::vector<std::string> files;
  const auto block = json.find("\"front_vs_reference\"");
  for (auto k = json.find("\"file\"", block); block != std::string::npos && k != std::string::npos;
       k = json.find("\"file\"", k + 1)) {
    const auto a = json.find('"', json.find(':', k) + 1) + 1;
    files.push_back(json.substr(a, json.find('"', a) - a));
  }
  return files;
}

class StandaloneClone : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string src = FSI_SOURCE_DIR;
    if (sh(kGit + " -C '" + src + "' rev-parse --verify HEAD",
           fs::temp_directory_path() / "fsi_rev.log"))
      GTEST_SKIP() << src << " is not a git checkout: nothing to clone";
    char tmpl[] = "/tmp/fsi_clone_XXXXXX";  // outside the source and build trees
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    top_ = tmpl;
    repo_ = top_ / "repo";
    ASSERT_EQ(sh(kGit + " clone --quiet --no-hardlinks '" + src + "' '" + repo_.string() + "'",
                 top_ / "clone.log"),
              0)
        << read_text(top_ / "clone.log");
  }
  void TearDown() override {
    if (!top_.empty() && !HasFailure()) fs::remove_all(top_);  // kept for a look when it fails
  }
  fs::path top_, repo_;
};

TEST_F(StandaloneClone, DamBreakRunsAndItsReportFindsTheReferencesInTheClone) {
  // Nothing beside the clone: the references can only come from inside it.
  ASSERT_FALSE(fs::exists(top_ / "shared"));
  ASSERT_TRUE(fs::exists(repo_ / "reference" / "SOURCES.md"));

  // A tiny dam break (coarsen 4: 29 mm particles, 250 of them; 0.1 s) from the clone's case file.
  const fs::path run = top_ / "run";
  const std::string fluid = std::string(FSI_BINARY_DIR) + "/bin/fluid_mps";
  ASSERT_EQ(sh("OMP_NUM_THREADS=1 '" + fluid + "' '" +
                   (repo_ / "cases/dam_break/dam_break.toml").string() + "' --out '" +
                   run.string() + "' --set coarsen=4 --set end_time=0.1",
               top_ / "fluid.log"),
            0)
      << read_text(top_ / "fluid.log");

  // Its summary compares the front with both curves, read from the clone's reference/.
  const std::string summary = read_text(run / "summary.json");
  const auto files = reference_files(summary);
  ASSERT_EQ(files.size(), 2u) << summary;
  const std::string ref_dir = fs::weakly_canonical(repo_ / "reference" / "dam_break").string();
  for (const auto& f : files) {
    EXPECT_EQ(fs::weakly_canonical(f).parent_path().string(), ref_dir) << f;
    EXPECT_TRUE(fs::exists(f)) << f;
  }
  EXPECT_NE(summary.find("\"front_rmse_over_L\""), std::string::npos) << summary;

  // The clone's report script draws the run against them.
  const fs::path png = run / "front.png";
  ASSERT_EQ(sh("'" + (repo_ / "scripts/plot_dam_break.py").string() + "' '" + run.string() +
                   "' --png '" + png.string() + "'",
               top_ / "plot.log"),
            0)
      << read_text(top_ / "plot.log");
  EXPECT_GT(fs::file_size(png), 10000u);
}

TEST_F(StandaloneClone, EveryReportScriptsReferenceFileIsInTheClone) {
  // The report scripts that read reference curves themselves (not through a case file): their
  // REF_DIR / REFERENCE constants, loaded from the clone, must name files inside it.
  const std::string py =
      "import os, runpy, sys\n"
      "repo = os.path.realpath(sys.argv[1])\n"
      "paths = []\n"
      "g = runpy.run_path(os.path.join(repo, 'scripts', 'water_entry_report.py'))\n"
      "paths += [os.path.join(g['REF_DIR'], f) for _, f, _ in g['REFS']]\n"
      "g = runpy.run_path(os.path.join(repo, 'scripts', 'dam_break_elastic_report.py'))\n"
      "paths.append(g['REFERENCE'])\n"
      "for p in paths:\n"
      "    p = os.path.realpath(p)\n"
      "    assert p.startswith(os.path.join(repo, 'reference') + os.sep), p + ' is outside the "
      "clone'\n"
      "    assert os.path.isfile(p), p + ' is missing'\n"
      "    print(p)\n";
  std::ofstream(top_ / "check.py") << py;
  ASSERT_EQ(sh("/usr/bin/python3 '" + (top_ / "check.py").string() + "' '" + repo_.string() + "'",
               top_ / "check.log"),
            0)
      << read_text(top_ / "check.log");
  EXPECT_NE(read_text(top_ / "check.log").find("meduri2018_ryzhakov2010_2D.tsv"),
            std::string::npos);
}

}  // namespace
