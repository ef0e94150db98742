// The density pass: everything a particle needs from its neighbourhood at x* before the pressure
// gradient, in one sweep over the candidate lists.
//
//  - n*_i, the particle number density of Eq. 13-16 (fluid, with the virtual split of Eq. 14-15
//    for a coarser neighbour) and Eq. 29-33 (ghost cells), and with it the free surface (Eq. 9);
//  - the pressure: Eq. 10 from n*_i (the seed's summation), or, with the continuity density,
//    P = c^2 (rho_i - rho_0) where rho_i follows
//        D rho_i / Dt = -rho_i <div u>_i + delta c l_i <lap (rho - rho_H)>_i,
//        <div u>_i   = (d / n0) sum_j (u_j - u_i).r_ij w_ij / r_ij^2       (Eq. 6's sum form),
//        <lap f>_i   = (2 d / (lambda0 n0)) sum_j (f_j - f_i) w_ij          (Eq. 7's Laplacian),
//    the second term the density diffusion of delta-SPH (Molteni & Colagrossi 2009) in the MPS
//    Laplacian (as in Jandaghian & Shakibaeinia 2020), with the pair's hydrostatic difference
//    rho_0 g.r_ij / c^2 taken out for the Fourtakas et al. (2019) form, or the pair's linear
//    part (<grad rho>_i + <grad rho>_j) / 2 . r_ij for the Antuono et al. (2010) form (the
//    renormalised gradient of density_gradient.cc). A coarser neighbour j enters through its
//    virtual points (Eq. 14-15) with rho_jvir = rho_j + G_j.o, G_j = rho_0 g / c^2 (the
//    hydrostatic correction of Eq. 19-20) or <grad rho>_j, so the pair term of a virtual point
//    is psi + (G_j - G_i) / 2 . o, the same for each of them but with Antuono's. Ghost cells
//    carry the wall's own velocity into the divergence (a particle moving into a wall
//    compresses, the continuity form's wall repulsion) and nothing into the diffusion: their
//    density is the particle's extrapolated hydrostatically (the Hydrostatic wall pressure), whose
//    Fourtakas difference is zero (a zero-flux wall);
//  - the corrective matrix C_i = M_i^-1 of the corrected gradient over the same points;
//  - the shifting vector s_i: <grad C>_i with the smooth weight of pass_kernels.hpp's
//    shift_weight over fluid and wall points ("lind"), or the zero-order error of the pressure
//    gradient, (d / n0) sum r_ij w_ij / r_ij^2 over exactly Eq. 6's points, the wall points'
//    vectors masked as the pressure pass masks their uniform part ("consistency"). The second
//    is what multiplies P_i in Eq. 6 (and in the corrected form, C_j each): where it is not zero
//    the arrangement itself pushes with the local pressure, so that at rest the particles
//    carry part of their weight by being packed unevenly and the pressure profile steepens to
//    match (a settled 20 mm tank: P 12 % above rho g (H - z) at every depth with "lind").
//    Shifting down it leaves an arrangement in which Eq. 6 is exact for a uniform pressure.
#include <omp.h>

#include "pass_kernels.hpp"

namespace mps {

using detail::wall_point;

void Solver::density_pass(double dt) {
  const bool field = prm_.density_model == SolverParams::DensityModel::Continuity ||
                     prm_.shifting != SolverParams::Shifting::None;
  if (prm_.density_diffusion == SolverParams::DensityDiffusion::Antuono) density_gradient_pass();
  if (prm_.gradient_correction)
    field ? density_pass_impl<true, true>(dt) : density_pass_impl<true, false>(dt);
  else
    field ? density_pass_impl<false, true>(dt) : density_pass_impl<false, false>(dt);
}

template <bool kCorrect, bool kField>
void Solver::density_pass_impl(double dt) {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor;
  const Dimension dim = prm_.dimension;
  const double d_eq6 = dim.real();  // d of Eq. 6-7
  const bool normal_terms = prm_.wall_normal_terms;
  const double c2 = prm_.sound_speed * prm_.sound_speed, c2rho = c2 * prm_.density;
  const bool continuity = prm_.density_model == SolverParams::DensityModel::Continuity;
  const double delta =
      prm_.density_diffusion == SolverParams::DensityDiffusion::None ? 0.0 : prm_.diffusion_delta;
  // rho_0 g / c^2: the hydrostatic density gradient that the Fourtakas form takes out.
  const Vec3 g = gravity_now();
  const bool hydro = prm_.density_diffusion == SolverParams::DensityDiffusion::Fourtakas;
  const double hx = hydro ? prm_.density * g[0] / c2 : 0.0,
               hy = hydro ? prm_.density * g[1] / c2 : 0.0,
               hz = hydro ? prm_.density * g[2] / c2 : 0.0;
  // Antuono: each particle's own <grad rho> (density_gradient_pass) in place of h.
  const double* G = prm_.density_diffusion == SolverParams::DensityDiffusion::Antuono && kField
                        ? rho_grad_.data()
                        : nullptr;
  if (kCorrect) corr_.resize(6 * n);
  const bool consistency = prm_.shifting == SolverParams::Shifting::Consistency;
  if (kField) {
    grad_c_.resize(3 * n);
    rho_next_.resize(n);
  }
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], li = p_.l[i];
    const int lev = p_.level[i];
    const double rei = k * li, rei2 = rei * rei, rfloor = prm_.r_floor_fraction * li;
    [[maybe_unused]] const double ui = p_.vx[i], vi = p_.vy[i], wi = p_.vz[i];
    [[maybe_unused]] const double rhoi = p_.rho[i];
    [[maybe_unused]] const double gix = G ? G[3 * i] : hx, giy = G ? G[3 * i + 1] : hy,
                                  giz = G ? G[3 * i + 2] : hz;
    double ni = 0.0;
    double m[6] = {0, 0, 0, 0, 0, 0};
    double div = 0.0, lap = 0.0, cx = 0.0, cy = 0.0, cz = 0.0;  // kField sums
    auto moment = [&m](double ex, double ey, double ez, double s) {
      m[0] += s * ex * ex, m[1] += s * ey * ey, m[2] += s * ez * ez;
      m[3] += s * ex * ey, m[4] += s * ex * ez, m[5] += s * ey * ez;
    };
    for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
      const std::int32_t j = ff_.idx[q];
      const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
      const std::size_t pr = lev * nl + p_.level[j];
      [[maybe_unused]] double du = 0, dv = 0, dw = 0, psi = 0;
      [[maybe_unused]] double ox = 0, oy = 0, oz = 0;  // (G_j - G_i) / 2, Antuono only
      if constexpr (kField) {
        du = p_.vx[j] - ui, dv = p_.vy[j] - vi, dw = p_.vz[j] - wi;
        if (G) {
          const double gjx = G[3 * j], gjy = G[3 * j + 1], gjz = G[3 * j + 2];
          psi = p_.rho[j] - rhoi - 0.5 * ((gix + gjx) * dx + (giy + gjy) * dy + (giz + gjz) * dz);
          ox = 0.5 * (gjx - gix), oy = 0.5 * (gjy - giy), oz = 0.5 * (gjz - giz);
        } else {
          psi = p_.rho[j] - rhoi - (hx * dx + hy * dy + hz * dz);
        }
      }
      if (split_m_[pr] == 1) {  // Eq. 13
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rei2) continue;
        const double r = std::max(std::sqrt(r2), rfloor);
        const double w = (rei / r - 1.0) * vol_ratio_[pr];
        ni += w;
        if constexpr (kCorrect) moment(dx, dy, dz, w / (r * r));
        if constexpr (kField) {
          const double wr = w / (r * r);
          div += (du * dx + dv * dy + dw * dz) * wr;
          lap += psi * w;
          const double ws = consistency ? wr : detail::shift_weight(r, rei) * vol_ratio_[pr];
          cx += dx * ws, cy += dy * ws, cz += dz * ws;
        }
      } else {  // Eq. 14-15
        const double vf = vol_ratio_[pr] / static_cast<double>(split_off_[pr].size());
        for (const auto& o : split_off_[pr]) {
          const double ex = dx + o[0], ey = dy + o[1], ez = dz + o[2];
          const double r2 = ex * ex + ey * ey + ez * ez;
          if (r2 >= rei2) continue;
          const double r = std::max(std::sqrt(r2), rfloor);
          const double w = (rei / r - 1.0) * vf;
          ni += w;
          if constexpr (kCorrect) moment(ex, ey, ez, w / (r * r));
          if constexpr (kField) {
            const double wr = w / (r * r);
            div += (du * ex + dv * ey + dw * ez) * wr;
            // rho_jvir - rho_i - (G_i + G_j) / 2 . (r_ij + o): psi for every o but Antuono's.
            lap += (psi + ox * o[0] + oy * o[1] + oz * o[2]) * w;
            const double ws = consistency ? wr : detail::shift_weight(r, rei) * vf;
            cx += ex * ws, cy += ey * ws, cz += ez * ws;
          }
        }
      }
    }
    // Eq. 29-33: the wall's share of n_i.
    double nw = 0.0;
    const double inv_vi = 1.0 / dim.volume(li);
    [[maybe_unused]] const unsigned keep = kField && normal_terms ? wall_axes_of(i, rei2) : 7u;
    for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
      const std::int32_t pt = fw_.idx[q];
      [[maybe_unused]] const std::int32_t c = wparent_[pt];
      wall_point(wpts_.x[pt] - xi, wpts_.y[pt] - yi, wpts_.z[pt] - zi, rei, rfloor,
                 wpts_.volume[pt] * inv_vi,
                 [&](double ex, double ey, double ez, double inv_r2, double w) {
                   nw += w;
                   if constexpr (kCorrect) moment(ex, ey, ez, w * inv_r2);
                   if constexpr (kField) {
                     const double wr = w * inv_r2;
                     // The particle's own velocity against the wall along the masked
                     // vector (the divergence's counterpart of the gradient's uniform part),
                     // the wall's velocity in full.
                     double mx = ex, my = ey, mz = ez;
                     if (normal_terms) detail::mask_axes(keep, mx, my, mz);
                     div += (cells_.vx[c] * ex + cells_.vy[c] * ey + cells_.vz[c] * ez -
                             (ui * mx + vi * my + wi * mz)) *
                            wr;
                     if (consistency) {  // the pressure pass's uniform wall part
                       cx += mx * wr, cy += my * wr, cz += mz * wr;
                     } else {
                       const double ws = detail::shift_weight(1.0 / std::sqrt(inv_r2), rei) *
                                         wpts_.volume[pt] * inv_vi;
                       cx += ex * ws, cy += ey * ws, cz += ez * ws;
                     }
                   }
                 });
    }
    n_wall_[i] = nw;
    const double ntot = ni + nw, n0 = n0_[lev];
    p_.n[i] = ntot;
    // Eq. 9 (free surface: P = 0) and Eq. 10 (EOS), or the continuity density's EOS.
    const bool surf = ntot < prm_.surface_beta * n0;
    p_.surface[i] = surf ? 1 : 0;
    double pi;
    if constexpr (kField) {
      const double gc = consistency ? d_eq6 / n0 : 1.0 / shift_norm_;
      grad_c_[3 * i] = gc * cx, grad_c_[3 * i + 1] = gc * cy, grad_c_[3 * i + 2] = gc * cz;
      double rho = rhoi;
      if (continuity) {
        const double divu = d_eq6 / n0 * div;
        const double lapr = 2.0 * d_eq6 / (lambda0_[lev] * n0) * lap;
        rho += dt * (-rhoi * divu + delta * prm_.sound_speed * li * lapr);
      }
      rho_next_[i] = rho;  // written back after the pass: the neighbours read rho_j^n
      pi = continuity ? c2 * (rho - prm_.density) : c2rho * (ntot / n0 - 1.0);
    } else {
      pi = c2rho * (ntot / n0 - 1.0);
    }
    // Eq. 9 with the summation. The continuity density does not see the kernel's truncation at
    // the surface (it relaxes to rho_0 there by itself), so its EOS holds up to the surface.
    if (surf && !(kField && continuity)) pi = 0.0;
    if (prm_.clamp_negative_pressure && pi < 0.0) pi = 0.0;
    p_.p[i] = pi;
    if constexpr (kCorrect) {
      double* ci = &corr_[6 * i];
      const double coef = d_eq6 / n0;
      // Inverse of the symmetric M by cofactors; C = I where the neighbourhood is incomplete
      // (a surface particle) or M is near singular. In 2D every r_ij has y = 0, so M_yy = 0:
      // M_yy = 1 makes the cofactors those of the x-z block, C_yy = 1, and det that block's.
      const double a = coef * m[0], b = dim.plane() ? 1.0 : coef * m[1], c = coef * m[2],
                   d = coef * m[3], e = coef * m[4], f = coef * m[5];
      const double c00 = b * c - f * f, c11 = a * c - e * e, c22 = a * b - d * d;
      const double c01 = e * f - d * c, c02 = d * f - b * e, c12 = d * e - a * f;
      const double det = a * c00 + d * c01 + e * c02;
      if (surf || !(det > 0.5)) {
        ci[0] = ci[1] = ci[2] = 1.0, ci[3] = ci[4] = ci[5] = 0.0;
      } else {
        const double inv = 1.0 / det;
        ci[0] = c00 * inv, ci[1] = c11 * inv, ci[2] = c22 * inv;
        ci[3] = c01 * inv, ci[4] = c02 * inv, ci[5] = c12 * inv;
      }
    }
  }
  if (kField && continuity) p_.rho.swap(rho_next_);
}

}  // namespace mps
