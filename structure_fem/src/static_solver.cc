#include "structure_fem/static_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <string>

#include "fsi/error.hpp"
#include "structure_fem/internal_force.hpp"

namespace fsi::fem {

namespace {

// Element tangent at every Gauss point, K_(a i)(b k) += sum_JL g_aJ A_iJkL g_bL JxW, handed to
// `sink(c, Ke)` per cell, Ke row-major (3 npc) x (3 npc).
template <class Sink>
void for_each_element_tangent(const FeMesh& m, const Material& mat, const double* u, Sink&& sink) {
  const int npc = m.nodes_per_cell, nq = m.qp_per_cell, ne = 3 * npc;
  std::vector<double> ue(ne), Ke(ne * ne), T(npc * 27), gl(3 * npc);
  double A[81];
  for (std::size_t c = 0; c < m.n_cells; ++c) {
    const std::uint32_t* nodes = &m.cell_nodes[c * npc];
    for (int a = 0; a < npc; ++a)
      for (int d = 0; d < 3; ++d) ue[3 * a + d] = u[3 * nodes[a] + d];
    std::fill(Ke.begin(), Ke.end(), 0.0);
    for (int q = 0; q < nq; ++q) {
      // node-major copy of the gradients, g[3 a + J] (FeMesh stores them component-major)
      const double* gm = &m.grad[(c * nq + q) * npc * 3];
      for (int a = 0; a < npc; ++a)
        for (int J = 0; J < 3; ++J) gl[3 * a + J] = gm[J * npc + a];
      const double* g = gl.data();
      double H[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (int a = 0; a < npc; ++a)
        for (int i = 0; i < 3; ++i)
          for (int J = 0; J < 3; ++J) H[3 * i + J] += ue[3 * a + i] * g[3 * a + J];
      mat.tangent(H, A);
      const double jxw = m.JxW[c * nq + q];
      // T_b[i][J][k] = sum_L A[iJ][kL] g_bL
      for (int b = 0; b < npc; ++b)
        for (int iJ = 0; iJ < 9; ++iJ)
          for (int k = 0; k < 3; ++k)
            T[b * 27 + iJ * 3 + k] =
                (A[iJ * 9 + 3 * k] * g[3 * b] + A[iJ * 9 + 3 * k + 1] * g[3 * b + 1] +
                 A[iJ * 9 + 3 * k + 2] * g[3 * b + 2]) *
                jxw;
      for (int a = 0; a < npc; ++a)
        for (int i = 0; i < 3; ++i) {
          double* row = &Ke[(3 * a + i) * ne];
          for (int b = 0; b < npc; ++b)
            for (int k = 0; k < 3; ++k)
              row[3 * b + k] += g[3 * a] * T[b * 27 + (3 * i) * 3 + k] +
                                g[3 * a + 1] * T[b * 27 + (3 * i + 1) * 3 + k] +
                                g[3 * a + 2] * T[b * 27 + (3 * i + 2) * 3 + k];
        }
    }
    sink(c, nodes, Ke);
  }
}

double norm_free(const std::vector<double>& r, const std::vector<char>& fixed) {
  double s = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (!fixed[i]) s += r[i] * r[i];
  return std::sqrt(s);
}

}  // namespace

void apply_tangent(const FeMesh& mesh, const Material& material, const double* u, const double* x,
                   double* y) {
  std::fill(y, y + 3 * mesh.n_nodes, 0.0);
  const int npc = mesh.nodes_per_cell, ne = 3 * npc;
  for_each_element_tangent(
      mesh, material, u,
      [&](std::size_t, const std::uint32_t* nodes, const std::vector<double>& Ke) {
        for (int r = 0; r < ne; ++r) {
          double s = 0;
          for (int col = 0; col < ne; ++col)
            s += Ke[r * ne + col] * x[3 * nodes[col / 3] + col % 3];
          y[3 * nodes[r / 3] + r % 3] += s;
        }
      });
}

StaticResult solve_static(const FeMesh& mesh, const Material& material,
                          const std::vector<char>& fixed, const std::vector<double>& f_ext,
                          std::vector<double>& u, const NewtonOptions& opt) {
  const std::size_t ndof = 3 * mesh.n_nodes;
  std::vector<long> free_index(ndof, -1);
  long nfree = 0;
  for (std::size_t i = 0; i < ndof; ++i)
    if (!fixed[i]) free_index[i] = nfree++;
  if (nfree == 0) return {};

  std::vector<double> fint(ndof), r(ndof);
  // Residual scale: the load, or the internal force of the start when the load is (nearly)
  // zero (unloading to the rest state).
  internal_force(mesh, material, u.data(), fint.data());
  const double f_norm = std::max({norm_free(f_ext, fixed), norm_free(fint, fixed), 1e-300});
  const int npc = mesh.nodes_per_cell, ne = 3 * npc;
  StaticResult res;
  Eigen::VectorXd rhs(nfree), du(nfree);
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::SparseMatrix<double> K(nfree, nfree);
  // Supernodal Cholesky (CHOLMOD): the tangent of a stable equilibrium is positive definite.
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> ldlt;
  bool pattern_known = false;

  for (int step = 1; step <= opt.load_steps; ++step) {
    const double lambda = double(step) / opt.load_steps;
    double rel = 0, prev_rel = 0;
    int it = 0;
    for (;; ++it) {
      internal_force(mesh, material, u.data(), fint.data());
      for (std::size_t i = 0; i < ndof; ++i) r[i] = lambda * f_ext[i] - fint[i];
      rel = norm_free(r, fixed) / f_norm;
      if (!std::isfinite(rel))
        throw RunError("static solve: residual is not finite at load step " + std::to_string(step));
      if (rel < opt.tolerance) break;
      if (it >= opt.max_iterations)
        throw RunError("static solve: Newton did not converge at load step " +
                       std::to_string(step) + " of " + std::to_string(opt.load_steps) +
                       " (relative residual " + std::to_string(rel) +
                       "); use more structure.load_steps");
      // Modified Newton: the factorisation is kept while it still contracts the residual by
      // 10x per iteration (a small load step, a mildly nonlinear state), and renewed at the
      // start of every load step and whenever convergence slows. Assembly and factorisation
      // dominate the cost of a solve, residuals are cheap.
      const bool refactor = it == 0 || rel > 0.1 * prev_rel;
      prev_rel = rel;
      if (refactor) {
        trip.clear();
        for_each_element_tangent(
            mesh, material, u.data(),
            [&](std::size_t, const std::uint32_t* nodes, const std::vector<double>& Ke) {
              for (int a = 0; a < ne; ++a) {
                const long ra = free_index[3 * nodes[a / 3] + a % 3];
                if (ra < 0) continue;
                for (int b = 0; b < ne; ++b) {
                  const long cb = free_index[3 * nodes[b / 3] + b % 3];
                  if (cb >= 0) trip.emplace_back(ra, cb, Ke[a * ne + b]);
                }
              }
            });
        K.setFromTriplets(trip.begin(), trip.end());
        if (!pattern_known) {
          ldlt.analyzePattern(K);
          pattern_known = true;
        }
        ldlt.factorize(K);
      }
      for (std::size_t i = 0; i < ndof; ++i)
        if (free_index[i] >= 0) rhs[free_index[i]] = r[i];
      if (ldlt.info() == Eigen::Success) {
        du = ldlt.solve(rhs);
      } else {
        // An indefinite tangent (compression beyond a limit point): LU still solves it.
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.compute(K);
        if (lu.info() != Eigen::Success)
          throw RunError("static solve: singular tangent at load step " + std::to_string(step) +
                         " (is the body fixed against rigid motion?)");
        du = lu.solve(rhs);
      }
      for (std::size_t i = 0; i < ndof; ++i)
        if (free_index[i] >= 0) u[i] += du[free_index[i]];
      ++res.iterations;
    }
    res.residual = rel;
    res.load_steps = step;
  }
  return res;
}

}  // namespace fsi::fem
