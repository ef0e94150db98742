// From boundary ids to what the solver and the fluid need: the fixed degrees of freedom, dead
// face loads as consistent nodal forces, and the interface layout (the hexahedra within a depth
// of the wetted faces and their corner nodes; docs/CONVENTIONS.md "Interface layout").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "structure_fem/fe_mesh.hpp"
#include "structure_fem/structure_config.hpp"

namespace fsi::fem {

struct InterfaceLayout {
  std::vector<std::uint32_t> nodes;  // FE node of each interface node
  std::vector<std::uint32_t> cells;  // 8 (2D: 4) per interface cell: interface node indices (VTK)
  std::vector<std::uint32_t> fe_cells;  // FE cell of each interface cell
};

/// 1 for every dof of a node on a face of `faces`. Throws InputError naming faces.key when an id
/// is not on the mesh boundary.
std::vector<char> fixed_dofs(const FeMesh& mesh, const FaceSet& faces);

/// Adds the nodal forces of a dead load to f (3 per node): node a gets force * A_a / A with
/// A_a the integral of N_a over the loaded faces (exact for a uniform traction).
void add_face_load(const FeMesh& mesh, const FaceLoad& load, std::vector<double>& f);

/// The cells with a corner within `depth` of a wetted face (depth 0: the cells touching it); in
/// 2D the wetted faces are edges and the cells quadrilaterals of 4 corners.
InterfaceLayout select_interface(const FeMesh& mesh, const FaceSet& wetted, double depth);

/// Distance from p to the triangle (a, b, c).
double point_triangle_distance(const std::array<double, 3>& p, const std::array<double, 3>& a,
                               const std::array<double, 3>& b, const std::array<double, 3>& c);

}  // namespace fsi::fem
