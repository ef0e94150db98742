#include "structure_fem/material.hpp"

#include <cmath>

#include "fsi/error.hpp"
#include "stress_kernels.hpp"

namespace fsi::fem {

Material::Material(double youngs_modulus, double poisson_ratio)
    : E_(youngs_modulus), nu_(poisson_ratio) {
  if (!(E_ > 0)) throw InputError("Young's modulus must be > 0, got " + std::to_string(E_));
  if (!(nu_ > -1.0 && nu_ < 0.5))
    throw InputError("Poisson's ratio must lie in (-1, 0.5), got " + std::to_string(nu_));
  lambda_ = E_ * nu_ / ((1 + nu_) * (1 - 2 * nu_));
  mu_ = E_ / (2 * (1 + nu_));
}

// ---- linear elastic ----

void LinearElastic::first_piola(const double* H, double* P) const {
  kernels::LinearStress{lambda_, mu_}(H, P);
}

double LinearElastic::energy_density(const double* H) const {
  double P[9];
  first_piola(H, P);
  double w = 0;
  for (int k = 0; k < 9; ++k) w += P[k] * H[k];  // sigma : eps = sigma : H (sigma symmetric)
  return 0.5 * w;
}

void LinearElastic::tangent(const double*, double* A) const {
  for (int i = 0; i < 3; ++i)
    for (int J = 0; J < 3; ++J)
      for (int k = 0; k < 3; ++k)
        for (int L = 0; L < 3; ++L)
          A[(3 * i + J) * 9 + 3 * k + L] =
              lambda_ * (i == J) * (k == L) + mu_ * ((i == k) * (J == L) + (i == L) * (J == k));
}

// ---- St. Venant-Kirchhoff ----

namespace {
// Green-Lagrange strain E = (H + H^T + H^T H) / 2 and S = lambda tr(E) I + 2 mu E.
void svk_stress(const double* H, double lambda, double mu, double* E, double* S) {
  for (int I = 0; I < 3; ++I)
    for (int J = 0; J < 3; ++J) {
      double hth = H[I] * H[J] + H[3 + I] * H[3 + J] + H[6 + I] * H[6 + J];
      E[3 * I + J] = 0.5 * (H[3 * I + J] + H[3 * J + I] + hth);
    }
  const double tr = E[0] + E[4] + E[8];
  for (int k = 0; k < 9; ++k) S[k] = 2 * mu * E[k];
  for (int I = 0; I < 3; ++I) S[4 * I] += lambda * tr;
}
}  // namespace

void SaintVenantKirchhoff::first_piola(const double* H, double* P) const {
  kernels::SvkStress{lambda_, mu_}(H, P);
}

double SaintVenantKirchhoff::energy_density(const double* H) const {
  double E[9], S[9];
  svk_stress(H, lambda_, mu_, E, S);
  const double tr = E[0] + E[4] + E[8];
  double ee = 0;
  for (int k = 0; k < 9; ++k) ee += E[k] * E[k];
  return 0.5 * lambda_ * tr * tr + mu_ * ee;
}

void SaintVenantKirchhoff::tangent(const double* H, double* A) const {
  // dP_iJ/dF_kL = delta_ik S_LJ + lambda F_iJ F_kL + mu F_iL F_kJ + mu (F F^T)_ik delta_JL
  double E[9], S[9], F[9], FFt[9];
  svk_stress(H, lambda_, mu_, E, S);
  for (int k = 0; k < 9; ++k) F[k] = H[k] + (k % 4 == 0 ? 1.0 : 0.0);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      FFt[3 * i + k] =
          F[3 * i] * F[3 * k] + F[3 * i + 1] * F[3 * k + 1] + F[3 * i + 2] * F[3 * k + 2];
  for (int i = 0; i < 3; ++i)
    for (int J = 0; J < 3; ++J)
      for (int k = 0; k < 3; ++k)
        for (int L = 0; L < 3; ++L)
          A[(3 * i + J) * 9 + 3 * k + L] =
              (i == k) * S[3 * L + J] + lambda_ * F[3 * i + J] * F[3 * k + L] +
              mu_ * F[3 * i + L] * F[3 * k + J] + mu_ * FFt[3 * i + k] * (J == L);
}

// ---- selection by name ----

std::vector<std::string> material_names() { return {"linear_elastic", "saint_venant_kirchhoff"}; }

std::unique_ptr<Material> make_material(const std::string& name, double youngs_modulus,
                                        double poisson_ratio) {
  if (name == "linear_elastic")
    return std::make_unique<LinearElastic>(youngs_modulus, poisson_ratio);
  if (name == "saint_venant_kirchhoff")
    return std::make_unique<SaintVenantKirchhoff>(youngs_modulus, poisson_ratio);
  std::string known;
  for (const auto& n : material_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown material '" + name + "' (known: " + known + ")");
}

}  // namespace fsi::fem
