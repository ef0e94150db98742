// Bad input is a one-line error naming the key and its value, before any mesh is built.
#include "structure_fem/structure_config.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "cantilever_case.hpp"
#include "fsi/error.hpp"

using fsi::CaseFile;

namespace {
std::string error_of(const std::string& text, const std::vector<std::string>& set = {}) {
  try {
    auto c = CaseFile::parse(text, "case.toml", set);
    fsi::fem::read_structure_config(c);
  } catch (const fsi::InputError& e) {
    return e.what();
  }
  return "";
}
const std::string kGood = fem_test::cantilever_case({});
}  // namespace

TEST(StructureConfig, ReadsTheCantileverCase) {
  auto c = CaseFile::parse(kGood, "case.toml");
  const auto s = fsi::fem::read_structure_config(c);
  EXPECT_EQ(s.geometry.degree, 2);
  EXPECT_EQ(s.geometry.cells[2], 8);
  EXPECT_EQ(s.fixed.ids, std::vector<int>{4});
  EXPECT_EQ(s.wetted.ids, (std::vector<int>{0, 1, 2, 3, 5}));
  ASSERT_EQ(s.watch.size(), 1u);
  EXPECT_EQ(s.watch[0].name, "tip");
  EXPECT_NO_THROW(c.check_all_used());
}

TEST(StructureConfig, NonPositiveModulusOrDensityIsNamed) {
  auto e = error_of(kGood, {"structure.youngs_modulus=0.0"});
  EXPECT_NE(e.find("structure.youngs_modulus"), std::string::npos) << e;
  EXPECT_NE(e.find("must be > 0"), std::string::npos) << e;
  e = error_of(kGood, {"structure.density=-2500.0"});
  EXPECT_NE(e.find("structure.density"), std::string::npos) << e;
  EXPECT_NE(e.find("-2500"), std::string::npos) << e;
}

TEST(StructureConfig, IncompressiblePoissonRatioIsRejected) {
  std::string text = kGood;
  text.replace(text.find("poisson_ratio = 0.0"), 19, "poisson_ratio = 0.5");
  const auto e = error_of(text);
  EXPECT_NE(e.find("structure.poisson_ratio = 0.5"), std::string::npos) << e;
  EXPECT_NE(e.find("case.toml:"), std::string::npos) << e;  // the file and line, too
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(StructureConfig, NoFixedFaceIsAnError) {
  auto e = error_of(kGood, {"structure.fixed=[]"});
  EXPECT_NE(e.find("no fixed face"), std::string::npos) << e;
  std::string text = kGood;
  text.replace(text.find("fixed = [\"z-\"]\n"), 15, "");
  e = error_of(text);
  EXPECT_NE(e.find("no fixed face"), std::string::npos) << e;
}

TEST(StructureConfig, UnknownFaceMaterialAndIntegratorAreNamed) {
  EXPECT_NE(error_of(kGood, {"structure.fixed=[\"bottom\"]"}).find("'bottom'"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"structure.material=\"rubber\""}).find("known: linear_elastic"),
            std::string::npos);
  EXPECT_NE(error_of(kGood, {"structure.integrator=\"rk4\""}).find("structure.integrator"),
            std::string::npos);
  EXPECT_NE(error_of(kGood, {"structure.element_order=3"}).find("structure.element_order"),
            std::string::npos);
  EXPECT_NE(
      error_of(kGood, {"structure.geometry.cells=[2, 0, 8]"}).find("structure.geometry.cells"),
      std::string::npos);
  EXPECT_NE(error_of(kGood, {"structure.time_step_safety=1.5"}).find("time_step_safety"),
            std::string::npos);
}

TEST(StructureConfig, UnknownKeyIsCaughtWithASuggestion) {
  std::string text = kGood;
  text.replace(text.find("density = "), 10, "densty = 1.0\ndensity = ");
  auto c = CaseFile::parse(text, "case.toml");
  fsi::fem::read_structure_config(c);
  try {
    c.check_all_used();
    FAIL() << "no error";
  } catch (const fsi::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown key 'structure.densty'"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'structure.density'"), std::string::npos) << m;
  }
}

TEST(StructureConfig, CoarsenDividesTheCellCounts) {
  auto c =
      CaseFile::parse(kGood, "case.toml", {"coarsen=2", "structure.geometry.cells=[3, 37, 20]"});
  const auto s = fsi::fem::read_structure_config(c);
  EXPECT_EQ(s.geometry.cells[0], 2);  // 1.5 rounds to 2
  EXPECT_EQ(s.geometry.cells[1], 19);
  EXPECT_EQ(s.geometry.cells[2], 10);
}

TEST(StructureConfig, GeometryCoarsenFalseKeepsTheMesh) {
  // A coupled scene's fluid resolution study holds the plate's mesh fixed
  // (cases/dam_break_elastic).
  auto c = CaseFile::parse(
      kGood, "case.toml",
      {"coarsen=2", "structure.geometry.cells=[3, 37, 20]", "structure.geometry.coarsen=false"});
  const auto s = fsi::fem::read_structure_config(c);
  EXPECT_EQ(s.geometry.cells[0], 3);
  EXPECT_EQ(s.geometry.cells[1], 37);
  EXPECT_EQ(s.geometry.cells[2], 20);
}

TEST(StructureConfig, OutputIntervalsFollowTheFluidsWithoutTheirOwn) {
  // One [output] for both programs of a coupled case: frame_interval / log_interval (the
  // fluid's keys) stand in for interval / timeseries_interval; the structure's own win.
  const std::string text = kGood + "[output]\nframe_interval = 0.04\nlog_interval = 0.002\n";
  auto c = CaseFile::parse(text, "case.toml");
  auto s = fsi::fem::read_structure_config(c);
  EXPECT_EQ(s.frame_interval, 0.04);
  EXPECT_EQ(s.timeseries_interval, 0.002);
  EXPECT_NO_THROW(c.check_all_used());
  auto c2 = CaseFile::parse(text + "interval = 0.1\ntimeseries_interval = 0.01\n", "case.toml");
  s = fsi::fem::read_structure_config(c2);
  EXPECT_EQ(s.frame_interval, 0.1);
  EXPECT_EQ(s.timeseries_interval, 0.01);
  const auto e = error_of(text, {"output.log_interval=-1.0"});
  EXPECT_NE(e.find("output.log_interval"), std::string::npos) << e;
}
