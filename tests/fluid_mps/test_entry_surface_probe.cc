// EntrySurfaceProbe (output.analysis = "water_entry") on a synthetic lattice: water in 10 mm
// layers whose top sits at a chosen level under the body and higher beside it, a square body
// falling onto it.
#include <gtest/gtest.h>

#include <cmath>

#include "fsi/error.hpp"
#include "mps/entry_surface_probe.hpp"

namespace {

// Water 0.5 m wide, 12 layers of 10 mm (top 0.12 m) in 0.2 < x < 0.3, 14 layers elsewhere (the
// sides stand 20 mm higher, as a multi-resolution tank's coarse sides do); one particle thrown
// up above the middle column.
mps::Particles water() {
  mps::Particles p;
  const double l = 0.01;
  for (int i = 0; i < 50; ++i) {
    const double x = (i + 0.5) * l;
    const int layers = x > 0.2 && x < 0.3 ? 12 : 14;
    for (int k = 0; k < layers; ++k) p.add(x, 0.0, (k + 0.5) * l, l);
  }
  p.add(0.255, 0.0, 0.2, l);
  return p;
}

// A body spanning 0.22 < x < 0.28 (and -0.5 < y < 0.5, a unit-depth extrusion), bottom at z.
std::vector<double> body(double z) {
  std::vector<double> n;
  for (double x : {0.22, 0.28})
    for (double y : {-0.5, 0.5})
      for (double zz : {z, z + 0.06}) n.insert(n.end(), {x, y, zz});
  return n;
}

}  // namespace

TEST(EntrySurfaceProbe, LevelUnderTheBodyAndTheContactTime) {
  const mps::Particles p = water();
  mps::EntrySurfaceProbe probe(0.021);  // reach: r_e = 2.1 l
  // Far above: the level is the columns' under the body (0.12), not the sides' (0.14), and the
  // thrown particle (one column of six) does not move the median.
  auto v = probe.sample(p, body(0.30), 0.0);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NEAR(v[0], 0.12, 1e-12);
  EXPECT_NEAR(v[1], 0.30, 1e-12);
  EXPECT_FALSE(probe.contacted());
  // Within reach the level is not taken any more: a surface the body has started to push (here
  // lowered by 5 mm) leaves the undisturbed level as it was.
  mps::Particles pushed = p;
  for (std::size_t i = 0; i < pushed.size(); ++i)
    if (pushed.x[i] > 0.2 && pushed.x[i] < 0.3) pushed.z[i] -= 0.005;
  probe.sample(p, body(0.16), 0.1);       // 0.04 above: still undisturbed
  probe.sample(pushed, body(0.13), 0.2);  // 0.01 above, within reach
  EXPECT_NEAR(probe.undisturbed_level(), 0.12, 1e-12);
  EXPECT_FALSE(probe.contacted());
  // The lowest node crosses 0.12 between t = 0.2 (0.13) and 0.3 (0.10): at 0.2 + 0.1 / 3.
  v = probe.sample(pushed, body(0.10), 0.3);
  ASSERT_TRUE(probe.contacted());
  EXPECT_NEAR(probe.contact_time(), 0.2 + 0.1 / 3.0, 1e-12);
  EXPECT_NEAR(v[0], 0.12, 1e-12);
  // After the contact the level is frozen.
  v = probe.sample(pushed, body(0.05), 0.4);
  EXPECT_NEAR(v[0], 0.12, 1e-12);
  EXPECT_NEAR(v[1], 0.05, 1e-12);
  EXPECT_NEAR(probe.contact_time(), 0.2 + 0.1 / 3.0, 1e-12);
  fsi::Json j;
  probe.summarise(j);
  const std::string t = j.dump();
  EXPECT_NE(t.find("\"water_entry_surface\""), std::string::npos) << t;
  EXPECT_NE(t.find("\"sampled_at_s\": 0.1"), std::string::npos) << t;
}

TEST(EntrySurfaceProbe, ACheckpointContinuesTheSamples) {
  const mps::Particles p = water();
  mps::EntrySurfaceProbe a(0.021), b(0.021);
  a.sample(p, body(0.30), 0.0);
  a.sample(p, body(0.15), 0.1);
  fsi::State st;
  a.save(st, "probes/water_entry");
  b.load(st, "probes/water_entry");
  a.sample(p, body(0.09), 0.2);
  b.sample(p, body(0.09), 0.2);
  ASSERT_TRUE(a.contacted());
  EXPECT_EQ(a.contact_time(), b.contact_time());  // 0.1 + 0.03 / 0.06 x 0.1
  EXPECT_NEAR(b.contact_time(), 0.15, 1e-12);
}

TEST(EntrySurfaceProbe, NoWaterUnderTheBodyIsAClearError) {
  const mps::Particles p = water();
  mps::EntrySurfaceProbe probe(0.021);
  std::vector<double> n = body(0.3);
  for (std::size_t q = 0; q < n.size(); q += 3) n[q] += 1.0;  // beside the tank
  EXPECT_THROW(probe.sample(p, n, 0.0), fsi::RunError);
}
