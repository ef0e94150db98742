// The discretised body in plain arrays: what the element loops, the integrator and the Newton
// solver need, precomputed once from deal.II (see discretization.hpp) and constant thereafter
// in the total Lagrangian formulation: reference node positions, cell connectivity, shape
// function gradients grad_X N_a and weights JxW at every quadrature point.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fsi::fem {

/// One boundary face of the mesh: its boundary id, its four corner nodes (in cyclic order, for
/// geometry) and the integral of every nonzero shape function over it (area weights, sum = area).
struct BoundaryFace {
  int boundary_id = 0;
  std::uint32_t corners[4] = {0, 0, 0, 0};
  std::vector<std::uint32_t> nodes;
  std::vector<double> weights;
};

struct FeMesh {
  int degree = 1;           // element order: 1 (8-node) or 2 (27-node Lagrange)
  std::size_t n_nodes = 0;  // FE nodes (vertices, and edge/face/cell nodes for Q2)
  std::size_t n_cells = 0;
  int nodes_per_cell = 0;                   // (degree+1)^3
  int qp_per_cell = 0;                      // (degree+1)^3 Gauss points
  std::vector<double> X;                    // reference node positions, 3 per node
  std::vector<std::uint32_t> cell_nodes;    // nodes_per_cell per cell (deal.II's order)
  std::vector<std::uint32_t> cell_corners;  // 8 per cell: vertex nodes in VTK order
  std::vector<double> grad;         // [cell][q][d][a]: component d of grad_X N_a at Gauss point q
                                    // (contiguous in a, so that the element loops vectorise)
  std::vector<double> JxW;          // [cell][q]
  std::vector<double> node_volume;  // integral of N_a over the body: row sums of the unit-density
                                    // consistent mass matrix (the lumped mass per unit density)
  std::vector<BoundaryFace> boundary_faces;
  double min_vertex_distance = 0;  // smallest cell edge, for reports

  /// Total volume (sum of JxW).
  double volume() const;
};

}  // namespace fsi::fem
