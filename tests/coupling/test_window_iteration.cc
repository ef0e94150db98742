// The implicit scheme's fixed-point iteration (fsi/coupling/window_iteration.hpp) on maps with a
// known fixed point, and the repeat protocol of the endpoints over real ZeroMQ (ipc://, two
// threads): a window repeated until it converges, the structure restoring its state, the
// refusals of a structure that cannot repeat and of repeats out of order.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <random>
#include <string>
#include <thread>

#include "fsi/coupling/fluid_endpoint.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi/coupling/window_iteration.hpp"
#include "fsi/error.hpp"

namespace {

using namespace fsi::coupling;

Settings implicit(Acceleration a, double tol = 1e-8, int max_it = 200) {
  Settings s;
  s.scheme = Scheme::implicit;
  s.acceleration = a;
  s.tolerance = tol;
  s.max_iterations = max_it;
  s.relaxation = 0.5;
  return s;
}

// The added-mass model of a window in one number per node: the structure's answer to assumed
// end positions x is x0 + d - beta (x - x0 - d), the fluid's force (a reaction to the assumed
// motion) pushing back beta times harder than the structure's inertia holds: fixed point
// x* = x0 + d. beta = added mass / structure mass; the staggered scheme (no iteration) diverges
// for beta > 1, constant relaxation for beta > 2 / omega - 1.
struct AddedMassMap {
  std::vector<double> x0, d, beta;
  std::vector<double> operator()(const std::vector<double>& x) const {
    std::vector<double> y(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      y[i] = x0[i] + d[i] - beta[i] * (x[i] - x0[i] - d[i]);
    return y;
  }
};

AddedMassMap map_of(std::size_t n, double beta_lo, double beta_hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  AddedMassMap m;
  for (std::size_t i = 0; i < n; ++i) {
    m.x0.push_back(0.1 * i);
    m.d.push_back(1e-5 * (1 + u(rng)));
    m.beta.push_back(beta_lo + (beta_hi - beta_lo) * u(rng));
  }
  return m;
}

// Passes until converged (or max); the iterate's error against the fixed point.
int solve(WindowIteration& it, const AddedMassMap& f, int max_it, double* err = nullptr) {
  it.start_window(f.x0);
  std::vector<double> x = f.x0;  // the predictor: no motion
  for (;;) {
    const std::vector<double> y = f(x);
    if (it.converged(x, y) || it.iterations() >= max_it) {
      if (err) {
        double e = 0, dn = 0;
        for (std::size_t i = 0; i < y.size(); ++i)
          e += std::pow(y[i] - f.x0[i] - f.d[i], 2), dn += f.d[i] * f.d[i];
        *err = std::sqrt(e / dn);
      }
      it.end_window();
      return it.iterations();
    }
    x = it.next(x, y);
  }
}

TEST(WindowIteration, ConstantRelaxationConvergesBelowItsLimitAndNotAbove) {
  // omega = 0.5: the error shrinks by |1 - omega (1 + beta)| per pass, below 1 for beta < 3.
  WindowIteration a(implicit(Acceleration::constant));
  double err = 1;
  EXPECT_LT(solve(a, map_of(30, 0.5, 1.5, 1), 200, &err), 200);
  EXPECT_LT(err, 1e-7);
  WindowIteration b(implicit(Acceleration::constant));
  EXPECT_EQ(solve(b, map_of(30, 5.0, 6.0, 2), 100, &err), 100);  // |1 - 0.5 x 6| = 2: diverges
  EXPECT_GT(err, 1.0);
}

TEST(WindowIteration, AitkenConvergesWhereConstantRelaxationDiverges) {
  // One ratio for every node: Aitken's secant finds the exact relaxation 1 / (1 + beta).
  WindowIteration a(implicit(Acceleration::aitken));
  double err = 1;
  const int n = solve(a, map_of(30, 99.0, 99.0, 3), 200, &err);
  EXPECT_LE(n, 4);
  EXPECT_LT(err, 1e-7);
}

TEST(WindowIteration, IqnIlsSolvesAnAddedMassOfHundredInFewPassesAndReusesPastWindows) {
  // beta from 10 to 100 over 12 nodes: a linear map, whose inverse Jacobian IQN-ILS assembles
  // from at most 12 columns. With the columns of past windows the next windows need fewer.
  Settings s = implicit(Acceleration::iqn_ils);
  s.reuse_windows = 8;
  WindowIteration it(s);
  const AddedMassMap f = map_of(12, 10.0, 100.0, 4);
  double err = 1;
  const int first = solve(it, f, 200, &err);
  // n + 2 passes in exact arithmetic (a first one, then one column per pass until the 12
  // directions are spanned); one more where the QR filter dropped a nearly dependent column.
  EXPECT_LE(first, 15);
  EXPECT_LT(err, 1e-6);
  AddedMassMap g = f;  // the next window: another displacement, the same fluid
  for (double& di : g.d) di *= -0.7;
  const int second = solve(it, g, 200, &err);
  EXPECT_LE(second, 3) << "first window " << first;
  EXPECT_LT(err, 1e-6);
  // Without reuse, the second window starts from nothing again.
  Settings s0 = s;
  s0.reuse_windows = 0;
  WindowIteration fresh(s0);
  solve(fresh, f, 200);
  EXPECT_GT(solve(fresh, g, 200), second);
}

TEST(WindowIteration, QrFilterDropsColumnsThatAddNoDirection) {
  // A map of rank one in its response: every column after the first is (nearly) parallel to
  // it; the filter drops them instead of solving with a singular matrix, and the iterate stays
  // finite and converges.
  Settings s = implicit(Acceleration::iqn_ils);
  s.reuse_windows = 4;
  WindowIteration it(s);
  AddedMassMap f = map_of(20, 50.0, 50.0, 5);
  double err = 1;
  solve(it, f, 200, &err);
  for (int w = 0; w < 3; ++w) solve(it, f, 200, &err);
  EXPECT_LT(err, 1e-6);
  EXPECT_GT(it.columns_filtered(), 0u);
}

TEST(WindowIteration, ResidualIsRelativeToTheWindowsDisplacement) {
  // A window moving 1 um with an answer 1 nm off the assumption: 1e-3 whatever the positions.
  WindowIteration it(implicit(Acceleration::constant, 2e-3));
  it.start_window({100.0, 5.0});
  EXPECT_TRUE(it.converged({100.0 + 1e-6 - 1e-9, 5.0}, {100.0 + 1e-6, 5.0}));
  EXPECT_NEAR(it.residual(), 1e-3, 1e-6);
  it.start_window({100.0, 5.0});
  EXPECT_FALSE(it.converged({100.0 + 1e-6 - 1e-8, 5.0}, {100.0 + 1e-6, 5.0}));
  // A body at rest converges on round-off, not on a motion it does not make.
  it.start_window({100.0, 5.0});
  EXPECT_TRUE(it.converged({100.0, 5.0}, {100.0, 5.0}));
}

// ---- the repeat protocol over real ZeroMQ ----

Settings pair_settings(const std::string& tag) {
  Settings s = implicit(Acceleration::aitken, 1e-10, 50);
  s.endpoint = "ipc:///tmp/fsi-test-implicit-" + std::to_string(getpid()) + "-" + tag + ".ipc";
  s.end_time = 1.0;
  s.heartbeat_interval = 0.05;
  s.peer_timeout = 2.0;
  s.connect_timeout = 5.0;
  s.step_timeout = 20.0;
  return s;
}

InterfaceLayout one_cell() {
  InterfaceLayout l;
  l.node_count = 8;
  for (std::uint32_t i = 0; i < 8; ++i) l.cells.push_back(i);
  return l;
}

TEST(ImplicitWindows, RepeatedWindowsConvergeAndTheStructureRestoresItsState) {
  // A point mass m per node on a spring k under a fluid force F = -M a_assumed (an added mass
  // M = 20 m: staggered, it would blow up). The fluid assumes end positions, sends the force of
  // that assumption, repeats until the structure's answer agrees; the structure keeps its state
  // at each window's start. Both sides must end at the same step and time, every window
  // converged.
  const Settings s = pair_settings("repeat");
  const double m = 1.0, M = 20.0, k = 400.0, dt = 1e-3;
  const int windows = 50;
  std::string fluid_error, structure_error;
  std::uint64_t fluid_repeats = 0, structure_repeats = 0;
  int unconverged = 0;
  std::thread fluid([&] {
    try {
      FluidEndpoint ep(s, "test_fluid", dt);
      const InterfaceLayout l = ep.handshake();
      const std::size_t n3 = 3 * l.node_count;
      std::vector<double> x, v, xt, vt;
      ASSERT_TRUE(ep.receive_state(x, v));
      WindowIteration it(s);
      for (int w = 0; w < windows; ++w) {
        it.start_window(x);
        std::vector<double> xk(n3);
        for (std::size_t i = 0; i < n3; ++i) xk[i] = x[i] + dt * v[i];
        for (;;) {
          if (it.iterations() > 0) ep.repeat_window();
          std::vector<double> f(n3);  // the reaction to the assumed acceleration
          for (std::size_t i = 0; i < n3; ++i)
            f[i] = -M * 2.0 * (xk[i] - x[i] - dt * v[i]) / (dt * dt);
          ep.send_forces(dt, f, 1);
          ASSERT_TRUE(ep.receive_state(xt, vt));
          if (it.converged(xk, xt)) break;
          if (it.iterations() >= s.max_iterations) {
            ++unconverged;
            break;
          }
          xk = it.next(xk, xt);
        }
        it.end_window();
        x = xt, v = vt;
      }
      fluid_repeats = ep.repeats();
      ep.goodbye();
    } catch (const std::exception& e) {
      fluid_error = e.what();
    }
  });
  std::vector<double> x(24, 0.0), v(24, 0.0);
  for (std::size_t i = 2; i < 24; i += 3) x[i] = 0.01;  // every node displaced 1 cm in z
  try {
    StructureEndpoint ep(s, "test_structure", 0.0);
    ep.set_can_repeat(true);
    ep.handshake(one_cell());
    std::vector<double> f, x_start, v_start;
    double dt_w = 0;
    for (;;) {
      ep.send_state(x, v);
      if (!ep.receive_forces(f, dt_w)) break;
      if (ep.window_repeated())
        x = x_start, v = v_start;
      else
        x_start = x, v_start = v;
      // Velocity Verlet with the force constant over the window (the rigid body's integrator).
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double a = (f[i] - k * x[i]) / m;
        x[i] += dt_w * v[i] + 0.5 * dt_w * dt_w * a;
        v[i] += dt_w * 0.5 * (a + (f[i] - k * x[i]) / m);
      }
    }
    structure_repeats = ep.repeats();
    EXPECT_EQ(ep.step(), static_cast<std::uint64_t>(windows));
    EXPECT_NEAR(ep.time(), windows * dt, 1e-14);  // the sum of the windows' dt
    ep.goodbye();
  } catch (const std::exception& e) {
    structure_error = e.what();
  }
  fluid.join();
  EXPECT_EQ(fluid_error, "");
  EXPECT_EQ(structure_error, "");
  EXPECT_EQ(unconverged, 0);
  EXPECT_GT(fluid_repeats, static_cast<std::uint64_t>(windows));  // the added mass needs repeats
  EXPECT_EQ(fluid_repeats, structure_repeats);
  // The coupled oscillator: w = sqrt(k / (m + M)); after 50 ms the nodes follow the cosine.
  const double w = std::sqrt(k / (m + M)), t = windows * dt;
  EXPECT_NEAR(x[2], 0.01 * std::cos(w * t), 2e-5);
}

TEST(ImplicitWindows, AStructureThatCannotRepeatIsRefusedAtTheHandshake) {
  const Settings s = pair_settings("refuse");
  std::string fluid_error, structure_error;
  bool fluid_input_error = false;
  std::thread fluid([&] {
    try {
      FluidEndpoint ep(s, "test_fluid", 1e-3);
      ep.handshake();
    } catch (const fsi::InputError& e) {
      fluid_input_error = true;
      fluid_error = e.what();
    } catch (const std::exception& e) {
      fluid_error = e.what();
    }
  });
  try {
    StructureEndpoint ep(s, "plain_structure", 0.0);  // no set_can_repeat
    ep.handshake(one_cell());
  } catch (const std::exception& e) {
    structure_error = e.what();
  }
  fluid.join();
  EXPECT_TRUE(fluid_input_error) << fluid_error;  // bad input: exit 2
  EXPECT_NE(fluid_error.find("cannot repeat a window"), std::string::npos) << fluid_error;
  EXPECT_NE(fluid_error.find("plain_structure"), std::string::npos) << fluid_error;
  EXPECT_NE(structure_error.find("cannot repeat a window"), std::string::npos) << structure_error;
}

TEST(ImplicitWindows, RepeatIsRefusedWithTheStaggeredSchemeAndBeforeAnyWindow) {
  Settings s = pair_settings("stag");
  s.scheme = Scheme::staggered;
  FluidEndpoint ep(s, "test_fluid", 1e-3);
  EXPECT_THROW(ep.repeat_window(), fsi::RunError);
  Settings si = pair_settings("first");
  FluidEndpoint ei(si, "test_fluid", 1e-3);
  EXPECT_THROW(ei.repeat_window(), fsi::RunError);  // no window answered yet
}

}  // namespace
