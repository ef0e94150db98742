// A moving wall body given as interface hexahedra (docs/CONVENTIONS.md "Interface layout"): N
// nodes and M cells of 8 node indices in VTK order. Each hexahedron is one ghost cell: its
// centroid is the integration point, its volume V_c, its velocity the mean of its nodes'. The
// fluid force on a cell (Eq. 41) goes 1/8 to each of its nodes (the trilinear shape functions at
// the centroid), so the nodal forces sum to the body's total force.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mps/ghost_cells.hpp"

namespace mps {

class HexBody {
 public:
  /// nodes: N x 3 positions; hexes: M x 8 node indices. Throws std::invalid_argument for an index
  /// out of range or an inverted / degenerate hexahedron.
  /// `normals` (optional, M x 3): per cell, the unit normal of the nearest wetted surface,
  /// pointing into the fluid (the "mirror" wall pressure uses it; without it the cell gets the
  /// isotropic hydrostatic extrapolation). Kept as given when the body moves.
  HexBody(std::vector<double> nodes, std::vector<std::uint32_t> hexes,
          std::vector<double> normals = {});
  std::size_t nodes() const { return x_.size() / 3; }
  std::size_t cells() const { return hex_.size() / 8; }
  /// New node positions and velocities (N x 3 each), and accelerations (N x 3, or empty: zero).
  void set_state(const std::vector<double>& x, const std::vector<double>& v,
                 const std::vector<double>& a = {});
  /// Mean acceleration of each cell's nodes (M x 3) into `acc` from cell `first` on.
  void fill_accelerations(std::vector<double>& acc, std::size_t first) const;
  /// Writes this body's M ghost cells into `cells` from index `first` on.
  void fill_cells(GhostCells& cells, std::size_t first, std::int32_t wall) const;
  /// Nodal forces (N x 3) from the cells' forces (M x 3, this body's slice).
  void node_forces(const double* cell_force, std::vector<double>& out) const;
  const std::vector<double>& positions() const { return x_; }
  const std::vector<double>& velocities() const { return v_; }
  const std::vector<double>& accelerations() const { return a_; }
  const std::vector<std::uint32_t>& connectivity() const { return hex_; }
  /// Volume of hexahedron `h` at the current node positions (6 tetrahedra about the 0-6 diagonal).
  double volume(std::size_t h) const;

 private:
  std::vector<double> x_, v_, a_;
  std::vector<std::uint32_t> hex_;
  std::vector<double> normals_;
};

/// Nodes and hexahedra of a box [lo, lo + size] split into n[0] x n[1] x n[2] cells, for
/// prescribed-motion bodies voxelised from the case file (and for tests).
void box_hexahedra(const std::array<double, 3>& lo, const std::array<double, 3>& size,
                   const std::array<int, 3>& n, std::vector<double>& nodes,
                   std::vector<std::uint32_t>& hexes);

}  // namespace mps
