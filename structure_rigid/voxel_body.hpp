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

struct VoxelBody {
  double h = 0;                                // voxel edge, m
  std::vector<Eigen::Vector3d> voxels;         // centres of all solid voxels
  coupling::InterfaceLayout layout;            // interface nodes and hexahedra (VTK order)
  std::vector<double> nodes;                   // 3N reference node positions (t = 0)
  std::vector<std::uint32_t> interface_voxel;  // the voxel of each interface cell
  double volume() const { return static_cast<double>(voxels.size()) * h * h * h; }
  Eigen::Vector3d centroid() const;
};

/// Voxels whose centre lies in any of `shapes`, on a grid aligned with the lower corner of their
/// union's bounds (so a box whose edges are multiples of h is represented exactly). A voxel is an
/// interface cell when it lies within `shell_depth` of the outside (Chebyshev layers of h; 0: every
/// voxel). Throws InputError when nothing is solid.
VoxelBody voxelise(const std::vector<std::unique_ptr<Shape>>& shapes, double h, double shell_depth);

}  // namespace fsi::rigid
