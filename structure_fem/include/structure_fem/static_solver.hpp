// Static equilibrium f_int(u) = f_ext by Newton's method with load stepping, for the static
// tip-load and large-deflection (elastica) checks and for a body's initial bent state. The
// consistent tangent K_t = dF_int/du is assembled from the material tangent dP/dH and solved
// with CHOLMOD's supernodal sparse Cholesky (through Eigen), LU where the tangent is indefinite.
#pragma once

#include <vector>

#include "structure_fem/fe_mesh.hpp"
#include "structure_fem/material.hpp"

namespace fsi::fem {

struct NewtonOptions {
  int load_steps = 10;       // the dead load is applied in equal increments
  int max_iterations = 25;   // per load step
  double tolerance = 1e-10;  // on |R| / |f_ext| (free dofs)
};

struct StaticResult {
  int load_steps = 0;
  int iterations = 0;   // total Newton iterations
  double residual = 0;  // final relative residual
};

/// Solves f_int(u) = f_ext on the free dofs (fixed[i] != 0 keeps u[i] as given, normally zero);
/// u holds the start on entry and the solution on return. Throws RunError if Newton diverges.
StaticResult solve_static(const FeMesh& mesh, const Material& material,
                          const std::vector<char>& fixed, const std::vector<double>& f_ext,
                          std::vector<double>& u, const NewtonOptions& options = {});

/// y = K_t(u) x, the tangent at u applied to x (used by tests and the stability estimate).
void apply_tangent(const FeMesh& mesh, const Material& material, const double* u, const double* x,
                   double* y);

}  // namespace fsi::fem
