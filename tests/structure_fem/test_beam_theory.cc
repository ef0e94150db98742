// Beam-theory references and the frequency estimator the verification relies on.
#include "structure_fem/beam_theory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "structure_fem/frequency.hpp"

using namespace fsi::fem;

TEST(BeamTheory, EulerBernoulliFrequencyOfTheObstacleIs6058mHz) {
  const CantileverBeam b{0.080, 0.012, 0.146, 1e6, 0.0, 2500};
  EXPECT_NEAR(euler_bernoulli_frequency(b), 6.058, 0.001);  // SOURCES.md
}

TEST(BeamTheory, TimoshenkoTendsToEulerBernoulliForASlenderBeam) {
  const CantileverBeam slender{1.0, 0.002, 0.01, 1e6, 0.0, 2500};
  EXPECT_NEAR(timoshenko_frequency(slender) / euler_bernoulli_frequency(slender), 1.0, 1e-4);
  // The obstacle (h/s = 6.7) is stubby: shear and rotary inertia lower f1 by about 1.4%.
  const CantileverBeam obstacle{0.080, 0.012, 0.146, 1e6, 0.0, 2500};
  const double ratio = timoshenko_frequency(obstacle) / euler_bernoulli_frequency(obstacle);
  EXPECT_LT(ratio, 0.99);
  EXPECT_GT(ratio, 0.98);
}

TEST(BeamTheory, TipDeflections) {
  const CantileverBeam b{0.080, 0.012, 0.146, 1e6, 0.0, 2500};
  const double I = 0.146 * std::pow(0.012, 3) / 12;
  EXPECT_NEAR(euler_bernoulli_tip_deflection(b, 0.01), 0.01 * std::pow(0.08, 3) / (3e6 * I), 1e-15);
  // shear term P L / (k G A) with k = 5/6, G = E/2 for nu = 0
  EXPECT_NEAR(timoshenko_tip_deflection(b, 0.01) - euler_bernoulli_tip_deflection(b, 0.01),
              0.01 * 0.08 / (5.0 / 6 * 0.5e6 * 0.012 * 0.146), 1e-15);
}

TEST(Frequency, MeanCrossingsOfAnOffsetSineWithNoise) {
  std::vector<double> t, x;
  for (int i = 0; i < 5000; ++i) {
    t.push_back(i * 1e-3);
    x.push_back(0.3 + std::sin(2 * M_PI * 3.7 * t.back() + 0.4) +
                0.02 * std::sin(2 * M_PI * 41.0 * t.back()));
  }
  const auto est = crossing_frequency(t, x);
  EXPECT_GE(est.periods, 17);
  EXPECT_NEAR(est.frequency, 3.7, 3.7 * 1e-3);
}

TEST(Frequency, TooShortASignalGivesNoEstimate) {
  std::vector<double> t = {0, 1, 2}, x = {0, 1, 0};
  EXPECT_EQ(crossing_frequency(t, x).frequency, 0.0);
}
