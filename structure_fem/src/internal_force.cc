#include "structure_fem/internal_force.hpp"

#include <algorithm>
#include <cmath>

#include "stress_kernels.hpp"

namespace fsi::fem {

double FeMesh::volume() const {
  double v = 0;
  for (double w : JxW) v += w;
  return v;
}

namespace {

// The element loop with the node count known at compile time (8 for Q1, 27 for Q2; plane
// strain 4 and 9), so the inner loops unroll and the cell's displacements and forces stay in
// registers / L1. In 2D the gradients' y components are zero (fe_mesh.hpp): the same loop
// yields the plane-strain H, whose y row and column vanish.
// `Op` sees each Gauss point's H and decides what to do with it.
template <int NPC, class Op>
void for_each_gauss_point(const FeMesh& m, const double* u, Op&& op) {
  const int nq = m.qp_per_cell;
  double ue[3 * NPC];  // [component][node]
  for (std::size_t c = 0; c < m.n_cells; ++c) {
    const std::uint32_t* nodes = &m.cell_nodes[c * NPC];
    for (int a = 0; a < NPC; ++a)
      for (int d = 0; d < 3; ++d) ue[d * NPC + a] = u[3 * nodes[a] + d];
    op.begin_cell(c, nodes);
    for (int q = 0; q < nq; ++q) {
      const double* g = &m.grad[((c * nq) + q) * 3 * NPC];  // g[J * NPC + a]
      double H[9];
      for (int i = 0; i < 3; ++i)
        for (int J = 0; J < 3; ++J) {
          double h = 0;
          for (int a = 0; a < NPC; ++a) h += ue[i * NPC + a] * g[J * NPC + a];
          H[3 * i + J] = h;
        }
      op.gauss_point(H, g, m.JxW[c * nq + q]);
    }
    op.end_cell(c, nodes);
  }
}

// Stress is any callable (H, P): the inline kernels, or the virtual Material as a fallback.
template <int NPC, class Stress>
struct ForceOp {
  Stress stress;
  double* f;
  double fe[NPC * 3];
  void begin_cell(std::size_t, const std::uint32_t*) { std::fill(fe, fe + NPC * 3, 0.0); }
  void gauss_point(const double* H, const double* g, double jxw) {
    double P[9];
    stress(H, P);
    for (int k = 0; k < 9; ++k) P[k] *= jxw;
    // fe[i][a] += P_iJ g_J[a]: contiguous in a
    for (int i = 0; i < 3; ++i) {
      const double p0 = P[3 * i], p1 = P[3 * i + 1], p2 = P[3 * i + 2];
      for (int a = 0; a < NPC; ++a)
        fe[i * NPC + a] += p0 * g[a] + p1 * g[NPC + a] + p2 * g[2 * NPC + a];
    }
  }
  void end_cell(std::size_t, const std::uint32_t* nodes) {
    for (int a = 0; a < NPC; ++a)
      for (int d = 0; d < 3; ++d) f[3 * nodes[a] + d] += fe[d * NPC + a];
  }
};

struct VirtualStress {
  const Material* m;
  void operator()(const double* H, double* P) const { m->first_piola(H, P); }
};

struct EnergyOp {
  const Material& mat;
  double sum = 0;
  void begin_cell(std::size_t, const std::uint32_t*) {}
  void gauss_point(const double* H, const double*, double jxw) {
    sum += mat.energy_density(H) * jxw;
  }
  void end_cell(std::size_t, const std::uint32_t*) {}
};

struct VonMisesOp {
  const Material& mat;
  double* vm;
  double acc = 0, w = 0;
  void begin_cell(std::size_t, const std::uint32_t*) { acc = w = 0; }
  void gauss_point(const double* H, const double*, double jxw) {
    double P[9], F[9], s[9];
    mat.first_piola(H, P);
    for (int k = 0; k < 9; ++k) F[k] = H[k] + (k % 4 == 0 ? 1.0 : 0.0);
    const double J = F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
                     F[2] * (F[3] * F[7] - F[4] * F[6]);
    // For the small-strain model P is already the Cauchy stress.
    const bool small = mat.name() == "linear_elastic";
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double v = 0;
        if (small) {
          v = P[3 * i + j];
        } else {
          for (int K = 0; K < 3; ++K) v += P[3 * i + K] * F[3 * j + K];
          v /= J;
        }
        s[3 * i + j] = v;
      }
    const double d1 = s[0] - s[4], d2 = s[4] - s[8], d3 = s[8] - s[0];
    const double sh = s[1] * s[1] + s[2] * s[2] + s[5] * s[5];
    acc += std::sqrt(0.5 * (d1 * d1 + d2 * d2 + d3 * d3) + 3 * sh) * jxw;
    w += jxw;
  }
  void end_cell(std::size_t c, const std::uint32_t*) { vm[c] = w > 0 ? acc / w : 0.0; }
};

template <int NPC, class Stress>
void force_loop_n(const FeMesh& m, const Stress& stress, const double* u, double* f) {
  ForceOp<NPC, Stress> op{stress, f, {}};
  for_each_gauss_point<NPC>(m, u, op);
}

template <class Stress>
void force_loop(const FeMesh& m, const Stress& stress, const double* u, double* f) {
  switch (m.nodes_per_cell) {
    case 4:
      return force_loop_n<4>(m, stress, u, f);
    case 8:
      return force_loop_n<8>(m, stress, u, f);
    case 9:
      return force_loop_n<9>(m, stress, u, f);
    default:
      return force_loop_n<27>(m, stress, u, f);
  }
}

template <class Op>
void dispatch(const FeMesh& m, const double* u, Op& op) {
  switch (m.nodes_per_cell) {
    case 4:
      return for_each_gauss_point<4>(m, u, op);
    case 8:
      return for_each_gauss_point<8>(m, u, op);
    case 9:
      return for_each_gauss_point<9>(m, u, op);
    default:
      return for_each_gauss_point<27>(m, u, op);
  }
}

}  // namespace

void internal_force(const FeMesh& mesh, const Material& material, const double* u, double* f) {
  std::fill(f, f + 3 * mesh.n_nodes, 0.0);
  // The two built-in models run their inline kernels; any other through the virtual call.
  if (dynamic_cast<const SaintVenantKirchhoff*>(&material))
    force_loop(mesh, kernels::SvkStress{material.lambda(), material.mu()}, u, f);
  else if (dynamic_cast<const LinearElastic*>(&material))
    force_loop(mesh, kernels::LinearStress{material.lambda(), material.mu()}, u, f);
  else
    force_loop(mesh, VirtualStress{&material}, u, f);
}

double strain_energy(const FeMesh& mesh, const Material& material, const double* u) {
  EnergyOp op{material};
  dispatch(mesh, u, op);
  return op.sum;
}

void cell_von_mises(const FeMesh& mesh, const Material& material, const double* u, double* vm) {
  VonMisesOp op{material, vm};
  dispatch(mesh, u, op);
}

}  // namespace fsi::fem
