// Wall collision (Koshizuka, Nobe & Oka 1998's particle collision, one-sided against walls).
//
// The wall terms of Eq. 34-36 push a particle away from a wall only through pressure: P_i + P_c.
// A free-surface particle (Eq. 9: P_i = 0) in a thin jet or a splash gets almost none
// (P_c = P_i + rho g.(x_c - x_i) is a few pascals), so a fast one can fly into a wall, and
// through a plate thinner than its effective radius (the 12 mm obstacle of seed section 5.3
// against 8 mm particles). The collision model is the classic MPS remedy, here against the
// wall's integration points: after the corrector, the points nearer the particle than
// alpha (l_i + l_p) / 2 (a lattice particle sits (l_i + l_p) / 2 from the nearest point of a
// flat wall, sqrt(3) / 2 l_p from the nearest ones when it lies over a corner between four:
// 0.87 < alpha < 1 catches it before it reaches the surface and leaves a lattice alone) give
// one contact normal, their overlaps' weighted sum of directions. A particle approaching the
// wall along it loses (1 + e) of that approach velocity (relative to the points' weighted
// velocity) and is moved by the velocity change times dt. The momentum the wall gives goes to
// the points' cells by the same weights as their reaction (Eq. 41's bookkeeping), so the
// structure feels the impact.
// Two restrictions (SolverParams): collision_surface_only leaves particles inside the water to
// the pressure terms (the bounce is inelastic, e < 1, and takes energy out of a flow pressed
// against a wall), collision_static_only leaves the bodies to them (a body entering water
// otherwise collides with the surface particles it meets and is braked by them).
#include <algorithm>
#include <cmath>

#include <omp.h>

#include "mps/solver.hpp"

namespace mps {

std::size_t Solver::wall_collision_pass(double dt) {
  if (prm_.collision_distance <= 0.0 || cells_.size() == 0) return 0;
  const std::size_t n = p_.size();
  const double alpha = prm_.collision_distance, e1 = 1.0 + prm_.restitution;
  const double rho = prm_.density;
  // Bodies' cells come after the static ones (add_hex_body): with collision_static_only the
  // points of cells from `last` on are left to the pressure terms alone.
  const std::size_t last = prm_.collision_static_only ? first_moving_cell() : cells_.size();
  std::size_t hits = 0;
#pragma omp parallel reduction(+ : hits)
  {
    double* tf = thread_force_[omp_get_thread_num()].data();
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      if (prm_.collision_surface_only && !p_.surface[i]) continue;
      const double li = p_.l[i];
      // Contact normal and wall velocity: overlap-weighted over the points in contact.
      double nx = 0, ny = 0, nz = 0, wx = 0, wy = 0, wz = 0, ws = 0;
      for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
        const std::int32_t pt = fw_.idx[q], c = wparent_[pt];
        if (static_cast<std::size_t>(c) >= last) continue;
        const double dx = p_.x[i] - wpts_.x[pt], dy = p_.y[i] - wpts_.y[pt],
                     dz = p_.z[i] - wpts_.z[pt];
        const double dcol = 0.5 * alpha * (li + wpts_.l[pt]);
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= dcol * dcol || r2 == 0.0) continue;
        const double r = std::sqrt(r2), w = (dcol - r) / dcol;
        nx += w * dx / r, ny += w * dy / r, nz += w * dz / r;
        wx += w * cells_.vx[c], wy += w * cells_.vy[c], wz += w * cells_.vz[c];
        ws += w;
      }
      const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (ws == 0.0 || nn == 0.0) continue;
      nx /= nn, ny /= nn, nz /= nn;
      wx /= ws, wy /= ws, wz /= ws;
      const double un = (p_.vx[i] - wx) * nx + (p_.vy[i] - wy) * ny + (p_.vz[i] - wz) * nz;
      if (un >= 0.0) continue;  // leaving or sliding: nothing to stop
      const double dv = -e1 * un;
      p_.vx[i] += dv * nx, p_.vy[i] += dv * ny, p_.vz[i] += dv * nz;
      ++hits;
      // The reaction, minus the particle's momentum change per unit time, shared by the same
      // weights as above (the particle is moved only after this loop).
      const double f = prm_.dimension.mass(rho, li) * dv / (dt * ws);
      for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
        const std::int32_t pt = fw_.idx[q], c = wparent_[pt];
        if (static_cast<std::size_t>(c) >= last) continue;
        const double dx = p_.x[i] - wpts_.x[pt], dy = p_.y[i] - wpts_.y[pt],
                     dz = p_.z[i] - wpts_.z[pt];
        const double dcol = 0.5 * alpha * (li + wpts_.l[pt]);
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= dcol * dcol || r2 == 0.0) continue;
        const double w = (dcol - std::sqrt(r2)) / dcol;
        tf[3 * c] -= f * w * nx, tf[3 * c + 1] -= f * w * ny, tf[3 * c + 2] -= f * w * nz;
      }
      p_.x[i] += dt * dv * nx, p_.y[i] += dt * dv * ny, p_.z[i] += dt * dv * nz;
    }
  }
  collisions_ += hits;
  return hits;
}

}  // namespace mps
