// Ghost cells of the wall boundary model (section 4.1, Eq. 26-40), structure of arrays.
//
// A wall is a set of ghost cells: centre (the integration point x_c), size l_c, volume V_c,
// velocity and the wall it belongs to. Static walls come from voxelised solids (shapes.hpp);
// moving walls are hexahedral bodies whose cells are recomputed from their nodes every step
// (hex_body.hpp). Nothing in the solver assumes a cell is static.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mps/dimension.hpp"

namespace mps {

/// Per-wall properties chosen in the case file.
struct WallInfo {
  std::string name;
  /// Eq. 35 as printed (P_c = P_i, v_c = v_i) is free slip; no-slip uses the wall's own velocity.
  bool no_slip = false;
  bool moving = false;
};

struct GhostCells {
  /// The scene's dimension: in 2D every cell lies at y = 0, V_c is its area (per metre of
  /// depth) and l_c = V_c^(1/2).
  Dimension dim;
  std::vector<double> x, y, z;     // integration point x_c (cell centre / hexahedron centroid)
  std::vector<double> l;           // size l_c = V_c^(1/3) (2D: V_c^(1/2)), chooses Eq. 30 or 31-32
  std::vector<double> volume;      // V_c (2D: the cell's area, m^3 per metre of depth)
  std::vector<double> vx, vy, vz;  // wall velocity at the cell
  std::vector<std::int32_t> wall;  // index into the solver's WallInfo list
  /// Unit normal of the wetted surface nearest to the cell, pointing into the fluid; (0, 0, 0)
  /// where unknown. Used by the "mirror" wall pressure (SolverParams::wall_pressure).
  std::vector<double> nx, ny, nz;

  std::size_t size() const { return x.size(); }
  void add(double cx, double cy, double cz, double vol, std::int32_t wall_id, double nxc = 0.0,
           double nyc = 0.0, double nzc = 0.0);
  /// Removes every cell but keeps the storage (the solver refills its wall views often).
  void clear();
  /// Reserves storage for n cells in every array.
  void reserve(std::size_t n);
  /// Keeps the first n cells (n <= size()) and their storage: the solver drops the moving
  /// bodies' points after its static wall points before re-splitting the bodies.
  void truncate(std::size_t n);
  /// Appends all cells of `o` with their wall ids shifted by `wall_offset`.
  void append(const GhostCells& o, std::int32_t wall_offset = 0);
};

}  // namespace mps
