// The renormalised density gradient of the Antuono et al. (2010, 2012) density diffusion
// (fluid.density_diffusion = "antuono"), one sweep before the density pass.
//
// delta-SPH diffuses psi_ij = (rho_j - rho_i) - (<grad rho>_i + <grad rho>_j) / 2 . r_ij, which
// is zero for any linear density field, hydrostatic or not, where the Fourtakas et al. (2019)
// form removes only the hydrostatic part rho_0 g.r_ij / c^2. The gradient has to be first-order
// exact for that, so it is the MPS gradient of Eq. 6's difference form renormalised by the
// moment matrix over the same points,
//     <grad rho>_i = M_i^-1 sum_j (rho_j - rho_i) r_ij w_ij / r_ij^2,
//     M_i          =        sum_j r_ij (x) r_ij w_ij / r_ij^2,
// over the fluid neighbours alone (the walls carry no density of their own: the diffusion has no
// wall flux) at x*, from the density of the step's start. A coarser neighbour enters at its
// centre with its volume ratio: M_i is built over the same points, so the gradient stays exact
// for a linear field whatever points it uses. Where M_i is near singular (a splash with a few
// neighbours) the hydrostatic gradient rho_0 g / c^2 stands in, i.e. the Fourtakas form there.
#include <algorithm>
#include <cmath>

#include "mps/solver.hpp"

namespace mps {

void Solver::density_gradient_pass() {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor;
  const bool plane = prm_.dimension.plane();
  const Vec3 g = gravity_now();
  const double c2 = prm_.sound_speed * prm_.sound_speed;
  const double hx = prm_.density * g[0] / c2, hy = prm_.density * g[1] / c2,
               hz = prm_.density * g[2] / c2;
  rho_grad_.resize(3 * n);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], li = p_.l[i], rhoi = p_.rho[i];
    const int lev = p_.level[i];
    const double rei = k * li, rei2 = rei * rei, rfloor = prm_.r_floor_fraction * li;
    double m[6] = {0, 0, 0, 0, 0, 0}, bx = 0, by = 0, bz = 0;
    for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
      const std::int32_t j = ff_.idx[q];
      const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= rei2) continue;
      const double r = std::max(std::sqrt(r2), rfloor);
      const double s = (rei / r - 1.0) * vol_ratio_[lev * nl + p_.level[j]] / (r * r);
      m[0] += s * dx * dx, m[1] += s * dy * dy, m[2] += s * dz * dz;
      m[3] += s * dx * dy, m[4] += s * dx * dz, m[5] += s * dy * dz;
      const double f = s * (p_.rho[j] - rhoi);
      bx += f * dx, by += f * dy, bz += f * dz;
    }
    // M^-1 b by cofactors (as the corrective matrix of density_pass.cc; in 2D the y row and
    // column are the identity's). The determinant is compared with that of an isotropic M of
    // the same trace (so the test does not depend on the kernel's scale): below a tenth of it
    // the neighbourhood is too one-sided for a gradient.
    const double a = m[0], b = plane ? 1.0 : m[1], c = m[2], d = m[3], e = m[4], f = m[5];
    const double c00 = b * c - f * f, c11 = a * c - e * e, c22 = a * b - d * d;
    const double c01 = e * f - d * c, c02 = d * f - b * e, c12 = d * e - a * f;
    const double det = a * c00 + d * c01 + e * c02;
    const double trace = plane ? a + c : a + b + c, dimr = plane ? 2.0 : 3.0;
    const double ref = std::pow(trace / dimr, dimr);  // det of the isotropic M of that trace
    double* gi = &rho_grad_[3 * i];
    if (!(trace > 0.0) || !(det > 0.1 * ref)) {
      gi[0] = hx, gi[1] = hy, gi[2] = hz;
      continue;
    }
    const double inv = 1.0 / det;
    gi[0] = (c00 * bx + c01 * by + c02 * bz) * inv;
    gi[1] = plane ? 0.0 : (c01 * bx + c11 * by + c12 * bz) * inv;
    gi[2] = (c02 * bx + c12 * by + c22 * bz) * inv;
  }
}

}  // namespace mps
