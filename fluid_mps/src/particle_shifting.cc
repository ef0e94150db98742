// Particle shifting (Lind, Xu, Stansby & Rogers 2012; the velocity-scaled diffusion coefficient
// of Skillen, Lind, Stansby & Rogers 2013), in MPS form, down <grad C> ("lind") or down the
// pressure gradient's zero-order error ("consistency"; both vectors: density_pass.cc).
//
// Why: an explicit MPS step moves particles along streamlines, which clusters them in some
// places and opens voids in others; with the seed's summation density (Eq. 16) every such
// irregularity is a pressure fluctuation, and even with a continuity density a disordered
// neighbourhood degrades every operator (Eq. 6-7 are exact only on a regular lattice). Shifting
// moves each particle a little down the gradient of the particle concentration C:
//     dr_i = -A l_i |u_i| dt <grad C>_i,   <grad C>_i = (2 d / n0) sum_j r_ij w_ij / r_ij^2
// over fluid and wall points (density_pass.cc), so walls count as full and push nothing in.
// The |u_i| dt factor makes the shift a fraction of the particle's own displacement, and the
// shift vanishes with the time step. shifting_floor adds a speed U_s = shifting_floor c to
// |u_i|, so that water at rest is regularised too: without it a tank settles into whatever
// packing the start-up left, and with the "consistency" vector (density_pass.cc) that packing
// is what decides how far the pressure is from hydrostatic.
// Free surface: <grad C> there points into the water because the kernel is cut, and a full
// shift would carry the surface outward. Within r_e of an Eq. 9 surface particle (the surface
// particle itself included: Lind et al. 2012's free-surface zone) only the part tangential to
// the surface is kept, dr_t = (I - n n) dr with n = -<grad C> / |<grad C>|. |dr| is capped at
// shifting_max l_i.
// The continuity density is a field carried by the particle: moved by dr it is corrected to
// first order, rho_i += dr.<grad rho>_i with <grad rho>_i = <grad P>_i / c^2 from the corrector
// pass (a hydrostatic column keeps its density profile when a particle shifts vertically).
#include <algorithm>
#include <cmath>

#include "mps/solver.hpp"

namespace mps {

void Solver::shifting_pass(double dt, const std::vector<double>& gx, const std::vector<double>& gy,
                           const std::vector<double>& gz) {
  if (prm_.shifting == SolverParams::Shifting::None || grad_c_.size() != 3 * p_.size()) return;
  const std::size_t n = p_.size();
  const double a = prm_.shifting_coefficient, cap = prm_.shifting_max;
  const bool continuity = prm_.density_model == SolverParams::DensityModel::Continuity;
  const double inv_c2 = 1.0 / (prm_.sound_speed * prm_.sound_speed);
  const double re2 = prm_.radius_factor * prm_.radius_factor;
  const double floor = prm_.shifting_floor * prm_.sound_speed;
  // The displacements are applied after the sweep: the zone test reads the positions of others.
  shift_.resize(3 * n);
  double dmax = 0.0;
#pragma omp parallel for schedule(static) reduction(max : dmax)
  for (std::size_t i = 0; i < n; ++i) {
    const double speed =
        std::sqrt(p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]) + floor;
    const double li = p_.l[i];
    const double cx = grad_c_[3 * i], cy = grad_c_[3 * i + 1], cz = grad_c_[3 * i + 2];
    const double s = -a * li * speed * dt;
    double dx = s * cx, dy = s * cy, dz = s * cz;
    bool near_surface = p_.surface[i] != 0;
    const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], rei2 = re2 * li * li;
    for (auto q = ff_.start[i]; q < ff_.start[i + 1] && !near_surface; ++q) {
      const std::int32_t j = ff_.idx[q];
      if (!p_.surface[j]) continue;
      const double ex = p_.x[j] - xi, ey = p_.y[j] - yi, ez = p_.z[j] - zi;
      near_surface = ex * ex + ey * ey + ez * ez < rei2;
    }
    if (near_surface) {  // keep the tangential part: n = -grad C / |grad C|
      const double c2 = cx * cx + cy * cy + cz * cz;
      if (c2 > 0.0) {
        const double dn = (dx * cx + dy * cy + dz * cz) / c2;
        dx -= dn * cx, dy -= dn * cy, dz -= dn * cz;
      }
    }
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz), dcap = cap * li;
    if (d > dcap) {
      const double f = dcap / d;
      dx *= f, dy *= f, dz *= f;
    }
    dmax = std::max(dmax, std::min(d, dcap));
    shift_[3 * i] = dx, shift_[3 * i + 1] = dy, shift_[3 * i + 2] = dz;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = shift_[3 * i], dy = shift_[3 * i + 1], dz = shift_[3 * i + 2];
    p_.x[i] += dx, p_.y[i] += dy, p_.z[i] += dz;
    if (continuity) p_.rho[i] += (dx * gx[i] + dy * gy[i] + dz * gz[i]) * inv_c2;
  }
  max_shift_ = std::max(max_shift_, dmax);
}

}  // namespace mps
