// A rigid body's volume voxelised into cubic cells of edge h: the solid voxels give mass and
// inertia, the voxels near the surface become the interface hexahedra the fluid sees as moving
// ghost cells (the seed's boundary cells, section 3.2; GUIDE section 3: "a rigid body declares its
// voxelised volume the same way").
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "fsi/coupling/layout.hpp"
#include "shapes.hpp"

namespace fsi::rigid {

/// A rigid body as solid cells: cubic voxels (voxelise) or the hexahedra of a body-fitted mesh
/// (fitted_mesh.hpp). Mass and inertia come from the cells, the fluid sees the interface cells.
struct VoxelBody {
  double h = 0;                         // voxel edge (a fitted mesh: its target size), m
  std::vector<Eigen::Vector3d> voxels;  // centroids of all solid cells
  std::vector<double> volumes;          // volume of each solid cell, m^3 (2D: m^2 x 1 m)
  coupling::InterfaceLayout layout;     // interface nodes and hexahedra (VTK order; 2D quads)
  std::vector<double> nodes;            // 3N reference node positions (t = 0)
  std::vector<std::uint32_t> interface_voxel;  // the solid cell of each interface cell
  double volume() const;
  Eigen::Vector3d centroid() const;  // volume-weighted
  double lowest_z() const;           // lowest interface node, m
};

/// Voxels whose centre lies in any of `shapes`, on a grid aligned with the lower corner of their
/// union's bounds (so a box whose edges are multiples of h is represented exactly). A voxel is an
/// interface cell when it lies within `shell_depth` of the outside (Chebyshev layers of h; 0: every
/// voxel). Throws InputError when nothing is solid.
/// dimension 2 (a plane scene): the shapes' section by the plane y = 0, as squares of edge h in
/// the x-z plane, each 1 m deep (volumes and masses per metre of depth); the interface cells are
/// quadrilaterals (layout.dimension = 2, VTK_QUAD order counter-clockwise seen from -y) on nodes
/// at y = 0, and the surface layers count over the 8 in-plane neighbours.
VoxelBody voxelise(const std::vector<std::unique_ptr<Shape>>& shapes, double h, double shell_depth,
                   int dimension = 3);

}  // namespace fsi::rigid
