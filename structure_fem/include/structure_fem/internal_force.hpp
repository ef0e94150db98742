// Matrix-free element loops over the discretised body (total Lagrangian): the internal nodal
// force f_a = sum_q P(H_q) . grad_X N_a(q) JxW_q with H_q = sum_b u_b (x) grad_X N_b(q), the
// stored energy and the cell von Mises stress. No global stiffness matrix is ever formed for
// the explicit step; everything constant (gradients, weights) is precomputed in FeMesh.
#pragma once

#include "structure_fem/fe_mesh.hpp"
#include "structure_fem/material.hpp"

namespace fsi::fem {

/// f (3 per node) = internal force at displacement u (3 per node). f is overwritten.
void internal_force(const FeMesh& mesh, const Material& material, const double* u, double* f);

/// Total stored (strain) energy at displacement u.
double strain_energy(const FeMesh& mesh, const Material& material, const double* u);

/// Cell average over the Gauss points of the von Mises equivalent of the Cauchy stress
/// sigma = P F^T / det F. vm has n_cells entries.
void cell_von_mises(const FeMesh& mesh, const Material& material, const double* u, double* vm);

}  // namespace fsi::fem
