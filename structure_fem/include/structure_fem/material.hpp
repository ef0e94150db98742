// Constitutive models of the elastic body, chosen by name from the case file (structure.material).
//
// Every model is written in the total Lagrangian frame: it maps the displacement gradient
// H = du/dX (row-major 3x3, H[3*i+J] = du_i/dX_J) at a quadrature point to the first
// Piola-Kirchhoff stress P, the stored energy density W and the tangent A = dP/dH. The
// internal nodal force is then f_a = integral of P . grad_X N_a over the reference volume, for
// small and large deflection alike (section 4.2 of the seed: "the internal force caused by
// structure deformation").
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace fsi::fem {

class Material {
 public:
  Material(double youngs_modulus, double poisson_ratio);
  virtual ~Material() = default;

  virtual std::string name() const = 0;
  /// First Piola-Kirchhoff stress P[9] from the displacement gradient H[9].
  virtual void first_piola(const double* H, double* P) const = 0;
  /// Stored energy per unit reference volume.
  virtual double energy_density(const double* H) const = 0;
  /// A[81] = dP_iJ / dH_kL, index (3*i+J)*9 + 3*k+L (the Newton tangent).
  virtual void tangent(const double* H, double* A) const = 0;

  double youngs_modulus() const { return E_; }
  double poisson_ratio() const { return nu_; }
  /// Lame constants lambda = E nu / ((1+nu)(1-2nu)), mu = E / (2(1+nu)).
  double lambda() const { return lambda_; }
  double mu() const { return mu_; }
  /// P-wave modulus lambda + 2 mu: sets the fastest wave and so the explicit step.
  double p_wave_modulus() const { return lambda_ + 2 * mu_; }

 protected:
  double E_, nu_, lambda_, mu_;
};

/// Small-strain Hooke's law: sigma = lambda tr(eps) I + 2 mu eps with eps = sym(H); P = sigma.
/// Not frame-indifferent: a rigid rotation produces spurious stress, which is why the large
/// deflection of the dam-break obstacle needs the St. Venant-Kirchhoff model.
class LinearElastic final : public Material {
 public:
  using Material::Material;
  std::string name() const override { return "linear_elastic"; }
  void first_piola(const double* H, double* P) const override;
  double energy_density(const double* H) const override;
  void tangent(const double* H, double* A) const override;
};

/// St. Venant-Kirchhoff: Hooke's law between the Green-Lagrange strain
/// E = (H + H^T + H^T H)/2 and the second Piola-Kirchhoff stress S = lambda tr(E) I + 2 mu E;
/// P = F S with F = I + H. Exact under large rotations, Hookean for small strains.
class SaintVenantKirchhoff final : public Material {
 public:
  using Material::Material;
  std::string name() const override { return "saint_venant_kirchhoff"; }
  void first_piola(const double* H, double* P) const override;
  double energy_density(const double* H) const override;
  void tangent(const double* H, double* A) const override;
};

/// The names make_material accepts.
std::vector<std::string> material_names();
/// Throws InputError for an unknown name (listing the known ones) or non-physical constants.
std::unique_ptr<Material> make_material(const std::string& name, double youngs_modulus,
                                        double poisson_ratio);

}  // namespace fsi::fem
