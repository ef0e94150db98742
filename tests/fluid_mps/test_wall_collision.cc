// Wall collision (fluid_mps/src/wall_collision.cc): a free-surface particle (P = 0, Eq. 9) gets
// no pressure push from a wall, so without the collision model a fast one flies into it. With
// the model it bounces with the restitution's share of its approach speed, never gets closer
// than the collision distance, and the wall receives the momentum it gave (Eq. 41's balance).
#include <gtest/gtest.h>

#include <cmath>

#include "lattice_helpers.hpp"
#include "mps/hex_body.hpp"
#include "mps/shapes.hpp"
#include "mps/solver.hpp"

using namespace mps;

namespace {
struct Shot {
  double min_z = 1e300, final_vz = 0, wall_impulse_z = 0, mass = 0;
  std::size_t collisions = 0;
};

// Steps the one particle of `s` until it has left the wall's reach (z >= 3 l), has got deeper
// than z_stop into the wall, or 200 steps; force_z() is the z force on the wall it was shot at.
template <class ForceZ>
Shot track(Solver& s, double mass, ForceZ force_z, double z_stop = -1e300) {
  const double l = s.particles().l[0];
  Shot r;
  r.mass = mass;
  for (int k = 0; k < 200 && s.particles().z[0] < 3.0 * l && s.particles().z[0] > z_stop; ++k) {
    const double dt = s.step();
    r.wall_impulse_z += force_z() * dt;
    r.min_z = std::min(r.min_z, s.particles().z[0]);
  }
  r.final_vz = s.particles().vz[0];
  r.collisions = s.wall_collisions();
  return r;
}

// One particle of spacing l shot at -speed along z onto a slab of cells whose top is z = 0,
// over a corner between four cells (x = y = 0: the hardest place) or over a cell's centre.
Shot shoot(double collision_distance, double speed, double cell, double x0 = 0.0) {
  const double l = 0.01;
  Particles p;
  p.add(x0, x0, 2.0 * l, l);
  p.vz[0] = -speed;
  GhostCells cells;
  mps_test::add_cell_slab(cells, cell, -4.0 * cell, 0.0, 6.0 * l);
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.gravity = {0.0, 0.0, 0.0};
  prm.collision_distance = collision_distance;
  prm.restitution = 0.2;
  Solver s(prm, p, {{"floor", false, false}}, cells);
  return track(s, prm.density * l * l * l, [&s] { return s.wall_force(0)[2]; });
}
}  // namespace

TEST(WallCollision, AFastSurfaceParticleBouncesOffAWallAndTheWallFeelsIt) {
  for (double cell : {0.01, 0.02, 0.005})
    for (double x0 : {0.0, 0.5 * cell}) {
      const Shot on = shoot(0.9, 5.0, cell, x0);
      SCOPED_TRACE("cell " + std::to_string(cell) + " x0 " + std::to_string(x0));
      EXPECT_GT(on.collisions, 0u);
      // It stays out of the wall (z > 0 is the fluid side of its surface).
      EXPECT_GT(on.min_z, 0.0);
      // Bounced straight back with the restitution's share of its speed, 0.2 x 5 m/s.
      EXPECT_NEAR(on.final_vz, 1.0, 0.05);
      // Momentum: the wall's impulse is minus the particle's momentum change.
      const double dp = on.mass * (on.final_vz - (-5.0));
      EXPECT_NEAR(on.wall_impulse_z, -dp, 0.02 * dp);
    }
}

TEST(WallCollision, ALatticeAtRestBesideAWallIsLeftAlone) {
  // The collision distance sits below the lattice distance: still water never collides.
  const double l = 0.01;
  Particles p;
  mps_test::add_particle_slab(p, l, 0.0, 0.05, 0.05);
  GhostCells cells;
  mps_test::add_cell_slab(cells, l, -0.04, 0.0, 0.08);
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.gravity = {0.0, 0.0, 0.0};
  prm.collision_distance = 0.9;
  Solver s(prm, p, {{"floor", false, false}}, cells);
  for (int k = 0; k < 5; ++k) s.step();
  EXPECT_EQ(s.wall_collisions(), 0u);
}

TEST(WallCollision, WithoutItTheSameParticleGetsIntoTheWall) {
  const Shot off = shoot(0.0, 5.0, 0.01);
  EXPECT_EQ(off.collisions, 0u);
  EXPECT_LT(off.min_z, 0.0);  // below the wall's surface
}

namespace {
// The same shot at a moving body's cells (a 12 x 12 x 4 hex slab at rest, top z = 0), with a
// static slab far to the side so that the tank's walls exist too.
Shot shoot_body(bool static_only) {
  const double l = 0.01;
  Particles p;
  p.add(0.0, 0.0, 2.0 * l, l);
  p.vz[0] = -5.0;
  GhostCells cells;
  mps_test::add_cell_slab(cells, l, -4.0 * l, 0.0, 3.0 * l, 1.0, 0.0);
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.gravity = {0.0, 0.0, 0.0};
  prm.collision_distance = 0.9;
  prm.collision_static_only = static_only;
  Solver s(prm, p, {{"floor", false, false}}, cells);
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({-0.06, -0.06, -0.04}, {0.12, 0.12, 0.04}, {12, 12, 4}, nodes, hexes);
  const int body = s.add_hex_body("plate", false, nodes, hexes);
  return track(
      s, prm.density * l * l * l, [&s, body] { return s.body_force(body)[2]; }, -0.02);
}
}  // namespace

TEST(WallCollision, StaticOnlyLeavesTheBodiesToThePressureTerms) {
  // fluid.collision_walls = "all": a body's cells stop the particle like a tank wall's.
  const Shot all = shoot_body(false);
  EXPECT_GT(all.collisions, 0u);
  EXPECT_GT(all.min_z, 0.0);
  EXPECT_NEAR(all.final_vz, 1.0, 0.05);
  const double dp = all.mass * (all.final_vz - (-5.0));
  EXPECT_NEAR(all.wall_impulse_z, -dp, 0.02 * dp);
  // "static": the body is not collided with, and a surface particle flies into it.
  const Shot stat = shoot_body(true);
  EXPECT_EQ(stat.collisions, 0u);
  EXPECT_LT(stat.min_z, 0.0);
}

namespace {
// Water (6 x 6 x 5 particles) in a tank whose walls fit it, all moving down at 1 m/s onto the
// floor: its bottom layer (full neighbourhoods, not free surface) is pushed against the floor.
std::size_t slam_collisions(bool surface_only) {
  const double l = 0.01;
  Particles p;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 5; ++k) {
        p.add((i + 0.5) * l, (j + 0.5) * l, (k + 0.5) * l, l);
        p.vz.back() = -1.0;
      }
  GhostCells cells;
  TankShape({0, 0, 0}, {6 * l, 6 * l, 8 * l}, 4 * l).voxelise(l, 0, cells);
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.gravity = {0.0, 0.0, 0.0};
  prm.collision_distance = 0.9;
  prm.collision_surface_only = surface_only;
  Solver s(prm, p, {{"tank", false, false}}, cells);
  for (int k = 0; k < 10; ++k) s.step();
  return s.wall_collisions();
}
}  // namespace

TEST(WallCollision, SurfaceOnlyLeavesTheWaterInsideToThePressureTerms) {
  // fluid.collision_particles = "all": the bottom layer collides with the floor.
  EXPECT_GT(slam_collisions(false), 20u);
  // "surface": those particles are not free surface (Eq. 9), so nothing collides; the free
  // surface (the top layer) is 4 l above the floor.
  EXPECT_EQ(slam_collisions(true), 0u);
}
