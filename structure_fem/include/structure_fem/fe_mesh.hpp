// The discretised body in plain arrays: what the element loops, the integrator and the Newton
// solver need, precomputed once from deal.II (see discretization.hpp) and constant thereafter
// in the total Lagrangian formulation: reference node positions, cell connectivity, shape
// function gradients grad_X N_a and weights JxW at every quadrature point.
//
// Plane strain (dimension = 2, issue 17) uses the same arrays and the same element loops: the
// body lies in the x-z plane, every node keeps three displacement components of which u_y is
// held at zero, and grad_X N_a has a zero y component (nothing varies along y). The 3D
// kinematics then give exactly the plane-strain state (eps_yy = eps_xy = eps_yz = 0), and the
// 3D constitutive laws the plane-strain stress, sigma_yy included. Lengths along y are one
// metre of depth: masses, volumes and forces of a 2D body are per metre.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fsi::fem {

/// One boundary face of the mesh: its boundary id, its corner nodes (in cyclic order, for
/// geometry: four of a quadrilateral in 3D, two of a segment in 2D) and the integral of every
/// nonzero shape function over it (area weights, sum = area; in 2D length x 1 m of depth).
struct BoundaryFace {
  int boundary_id = 0;
  int n_corners = 4;
  std::uint32_t corners[4] = {0, 0, 0, 0};
  std::vector<std::uint32_t> nodes;
  std::vector<double> weights;
};

struct FeMesh {
  int dim = 3;              // 3: hexahedra; 2: plane strain, quadrilaterals in the x-z plane
  int degree = 1;           // element order: 1 (8-node) or 2 (27-node Lagrange); 2D: 4, 9 nodes
  std::size_t n_nodes = 0;  // FE nodes (vertices, and edge/face/cell nodes for Q2)
  std::size_t n_cells = 0;
  int nodes_per_cell = 0;                   // (degree+1)^dim
  int qp_per_cell = 0;                      // (degree+1)^dim Gauss points
  std::vector<double> X;                    // reference node positions, 3 per node (2D: y = 0)
  std::vector<std::uint32_t> cell_nodes;    // nodes_per_cell per cell (deal.II's order)
  std::vector<std::uint32_t> cell_corners;  // corners_per_cell() per cell: vertices, VTK order
  std::vector<double> grad;         // [cell][q][d][a]: component d of grad_X N_a at Gauss point q
                                    // (contiguous in a, so that the element loops vectorise;
                                    // d = x, y, z in both dimensions, the y row zero in 2D)
  std::vector<double> JxW;          // [cell][q]
  std::vector<double> node_volume;  // integral of N_a over the body: row sums of the unit-density
                                    // consistent mass matrix (the lumped mass per unit density)
  std::vector<BoundaryFace> boundary_faces;
  double min_vertex_distance = 0;  // smallest cell edge, for reports

  /// 8 (hexahedron) or 4 (quadrilateral).
  int corners_per_cell() const { return dim == 3 ? 8 : 4; }
  /// Total volume (sum of JxW; 2D: the area times 1 m of depth).
  double volume() const;
};

}  // namespace fsi::fem
