// DraftProbe (output.analysis = "floating") on a synthetic lattice: water 0.24 m deep in 20 mm
// layers, hydrostatic pressure with its zero at a chosen head, a body whose bottom is at 0.16 m.
#include <gtest/gtest.h>

#include <cmath>

#include "fsi/error.hpp"
#include "mps/draft_probe.hpp"

namespace {

struct Scene {
  mps::Particles p;
  std::vector<double> nodes;  // the body's 8 corners
};

Scene lattice(double head, double rho_g) {
  Scene s;
  const double l = 0.02;
  for (int i = 0; i < 50; ++i)
    for (int k = 0; k < 12; ++k) {
      const double x = (i + 0.5) * l, z = (k + 0.5) * l;
      if (x > 0.4 && x < 0.6 && z > 0.16) continue;  // the body's submerged part
      s.p.add(x, 0.05, z, l);
      s.p.p.back() = rho_g * (head - z);
      s.p.surface.back() = k == 11 ? 1 : 0;
    }
  for (double x : {0.4, 0.6})
    for (double y : {0.0, 0.1})
      for (double z : {0.16, 0.32}) s.nodes.insert(s.nodes.end(), {x, y, z});
  return s;
}

}  // namespace

TEST(DraftProbe, FreeSurfaceHeadAndAverages) {
  const double rho_g = 9800;
  Scene s = lattice(0.245, rho_g);
  mps::DraftProbe probe(0.1, 1.0);
  // Before the averaging window: sampled, not averaged.
  auto v = probe.sample(s.p, s.nodes, 0.5, rho_g);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v[0], 0.24, 1e-12);  // top layer centre 0.23 + l / 2
  EXPECT_NEAR(v[1], 0.16, 1e-12);
  EXPECT_NEAR(v[2], 0.08, 1e-12);
  EXPECT_EQ(probe.mean_draft(), 0.0);
  // In the window: two samples, the second with the body 0.01 m lower.
  probe.sample(s.p, s.nodes, 1.0, rho_g);
  for (std::size_t q = 2; q < s.nodes.size(); q += 3) s.nodes[q] -= 0.01;
  probe.sample(s.p, s.nodes, 1.5, rho_g);
  EXPECT_NEAR(probe.mean_draft(), 0.085, 1e-12);
  fsi::Json j;
  probe.summarise(j, 0.08);
  const std::string t = j.dump();
  auto num = [&](const std::string& k) {
    const auto at = t.find("\"" + k + "\"");
    return at == std::string::npos ? std::nan("")
                                   : std::strtod(t.c_str() + t.find(':', at) + 1, nullptr);
  };
  EXPECT_NEAR(num("draft_m"), 0.085, 1e-9);
  EXPECT_NEAR(num("draft_rel_error"), 0.0625, 1e-9);
  // The hydrostatic line through the non-surface particles: zero at the head, slope rho g.
  EXPECT_NEAR(num("surface_z_from_pressure_m"), 0.245, 1e-9);
  EXPECT_NEAR(num("draft_from_pressure_m"), 0.245 - 0.155, 1e-9);
  EXPECT_NEAR(num("pressure_slope_over_rho_g"), 1.0, 1e-9);
}

TEST(DraftProbe, ParticlesNearTheBodyAreNotTheFreeSurface) {
  Scene s = lattice(0.24, 9800);
  // A splash on the body's flank (within the margin) must not raise the surface.
  s.p.add(0.38, 0.05, 0.30, 0.02);
  mps::DraftProbe probe(0.1, 0.0);
  EXPECT_NEAR(probe.sample(s.p, s.nodes, 0.0, 9800)[0], 0.24, 1e-12);
  // A body as wide as the tank leaves no free surface to measure: a clear error.
  mps::DraftProbe wide(1.0, 0.0);
  EXPECT_THROW(wide.sample(s.p, s.nodes, 0.0, 9800), fsi::RunError);
}
