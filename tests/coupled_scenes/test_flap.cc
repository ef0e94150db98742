// cases/flap: a piston flap in prescribed motion pushes 0.2 m of water (fluid_mps +
// structure_rigid through `fsi run`, 20 mm particles, two fluid steps per exchange). Checks that
// the water pushes back with its hydrostatic thrust, that the flap does positive work on the
// water (the dynamic force opposes its velocity), of the order of a shallow-water piston's, and
// that per exchange the total force the fluid sent is what the structure applied.
#include <gtest/gtest.h>

#include "scene_support.hpp"

using namespace fsi::scene_test;

TEST(Flap, PushesWaterAndTheForcesSentAreTheForcesApplied) {
  const std::string dir = scene_dir("flap");
  Process p = fsi_run(source("cases/flap/flap.toml"), dir,
                      {"coarsen=2", "end_time=1.5", "coupling.exchange_every=2"});
  ASSERT_EQ(wait(p, 280), 0) << slurp(p.log);
  const auto st = csv(dir + "/structure/timeseries.csv");  // t x y z vx vy vz Fx Fy Fz ...
  const auto sent = csv(dir + "/fluid/forces_sent.csv");   // step t dt fluid_steps Fx Fy Fz
  ASSERT_GT(sent.size(), 100u);
  ASSERT_EQ(st.size(), sent.size() + 1);  // plus the initial state

  // Conservation, per exchange: the total the fluid sent (17 digits) is the total applied
  // (9 digits), at T^{n+1} = T^n + dt; every window but the last holds exchange_every steps.
  for (std::size_t n = 0; n < sent.size(); ++n) {
    ASSERT_EQ(sent[n][0], static_cast<double>(n));
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(st[n + 1][7 + d], sent[n][4 + d], 5.1e-9 * std::abs(sent[n][4 + d]) + 1e-12)
          << "exchange " << n;
    }
    EXPECT_NEAR(st[n + 1][0], sent[n][1] + sent[n][2], 5.1e-9 * st[n + 1][0]);  // 9 digits
    if (n + 1 < sent.size()) {
      EXPECT_EQ(sent[n][3], 2.0);
    }
  }
  EXPECT_EQ(st.back()[0], 1.5);  // the last window ends on end_time exactly

  // After the gravity ramp (0.2 s) and the first half period: mean thrust and mean power,
  // impulse-weighted over the windows (F dt is what the fluid exerted).
  const double rho = 1000, g = 9.8, h = 0.2, w = 0.1, A = 0.03, om = 2 * M_PI * 1.0;
  double T = 0, Fx = 0, P = 0;
  for (std::size_t n = 0; n < sent.size(); ++n) {
    if (sent[n][1] < 0.5) continue;
    const double dt = sent[n][2], v = st[n][4];  // the flap's velocity over the window
    T += dt, Fx += sent[n][4] * dt, P += -sent[n][4] * v * dt;
  }
  Fx /= T, P /= T;
  const double thrust = rho * g * h * h * w / 2;  // 19.6 N
  // Shallow-water piston: p' = rho sqrt(g h) v over the wetted face, mean power
  // rho sqrt(g h) h w <v^2> with <v^2> = (A om)^2 / 2.
  const double power = rho * std::sqrt(g * h) * h * w * (A * om) * (A * om) / 2;
  std::printf(
      "flap: mean Fx %.3f N (hydrostatic %.3f N), mean power into the water %.4f W "
      "(shallow-water piston %.4f W)\n",
      Fx, -thrust, P, power);
  // Measured at 20 mm: -17.1 N (0.87 of the nominal thrust: the top particle layers pack
  // closer than l, the water at the flap stands about 0.5 l lower than laid out, and the
  // "hydrostatic" wall pressure lets vertical walls carry part of the weight next to them,
  // fluid_mps/README.md) and 0.42 W (0.85 of the piston estimate).
  EXPECT_GT(Fx / -thrust, 0.8);
  EXPECT_LT(Fx / -thrust, 1.05);
  EXPECT_GT(P, 0.5 * power);  // the flap pushes the water: positive work, of the right order
  EXPECT_LT(P, 2.0 * power);
  // The water moves: kinetic energy from the flap's work.
  const auto ft = csv(dir + "/fluid/timeseries.csv");
  const int ke = column(dir + "/fluid/timeseries.csv", "kinetic_energy");
  ASSERT_GE(ke, 0);
  EXPECT_GT(ft.back()[ke], 1e-3);
}
