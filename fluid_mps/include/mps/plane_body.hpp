// A plane (2D) body given as interface quadrilaterals, for dimension = 2: N nodes in the x-z plane
// (y = 0) and M cells of 4 node indices. The solver takes moving walls as hexahedra (HexBody), so
// each quadrilateral becomes the hexahedron one metre deep about y = 0 over it: its volume is the
// quadrilateral's area (per metre of depth), its centroid lies in the plane, its velocity is the
// mean of its corners'. Node n becomes the two hexahedron nodes n (y = -0.5) and N + n
// (y = +0.5); a cell's Eq. 41 force goes 1/8 to each of its 8 nodes, so folding the pair back,
// 1/4 to each corner, gives the nodal forces of the plane body (they sum to its total). This is
// how the fluid meets a 2D structure's interface (the 2D wire layout, interface/PROTOCOL.md v3)
// (the convention of the scene's 2D moving boxes, scene.cc); both run the 3D code path unchanged.
#pragma once

#include <cstdint>
#include <vector>

namespace mps {

struct UnitDepthExtrusion {
  std::vector<double> nodes;         // 2N x 3: the plane nodes at y = -0.5, then at y = +0.5
  std::vector<std::uint32_t> hexes;  // M x 8, VTK order, positive volume whatever the quad's
                                     // orientation in x-z
};

/// Extrudes quads (M x 4 node ids, corners in order around the cell, either sense) over nodes
/// (N x 3, y = 0). Throws std::invalid_argument for a node off the plane, an id out of range
/// or a degenerate quadrilateral.
UnitDepthExtrusion extrude_quads(const std::vector<double>& nodes,
                                 const std::vector<std::uint32_t>& quads);

/// The extruded nodes' values (2N x 3) from the plane nodes' (N x 3): positions get y = -0.5
/// and +0.5, velocities and accelerations (offset = false) are copied.
std::vector<double> extrude_node_values(const std::vector<double>& plane, bool positions);

/// The plane nodes' forces (N x 3) from the extruded nodes' (2N x 3): each pair summed.
std::vector<double> fold_node_forces(const std::vector<double>& extruded);

}  // namespace mps
