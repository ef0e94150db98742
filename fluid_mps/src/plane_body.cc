#include "mps/plane_body.hpp"

#include <stdexcept>
#include <string>

namespace mps {

UnitDepthExtrusion extrude_quads(const std::vector<double>& nodes,
                                 const std::vector<std::uint32_t>& quads) {
  if (nodes.size() % 3 != 0) throw std::invalid_argument("plane nodes are not N x 3");
  if (quads.size() % 4 != 0) throw std::invalid_argument("plane cells are not M x 4 node ids");
  const std::size_t n = nodes.size() / 3;
  for (std::size_t q = 0; q < n; ++q)
    if (nodes[3 * q + 1] != 0.0)
      throw std::invalid_argument("plane node " + std::to_string(q) + " is off y = 0");
  UnitDepthExtrusion e;
  e.nodes = extrude_node_values(nodes, true);
  e.hexes.reserve(2 * quads.size());
  for (std::size_t c = 0; c < quads.size(); c += 4) {
    // Signed area in (x, z) (shoelace). VTK order wants nodes 0-3 counter-clockwise seen from
    // the side of 4-7; with 4-7 at +y, seen from +y, the (x, z) axes appear as a left-handed
    // pair, so a quad counter-clockwise in (x, z) takes its bottom face at +y instead.
    double area2 = 0.0;
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t a = quads[c + k], b = quads[c + (k + 1) % 4];
      if (a >= n || b >= n)
        throw std::invalid_argument("plane cell node id >= node count " + std::to_string(n));
      area2 += nodes[3 * a] * nodes[3 * b + 2] - nodes[3 * b] * nodes[3 * a + 2];
    }
    if (!(area2 != 0.0))
      throw std::invalid_argument("plane cell " + std::to_string(c / 4) + " is degenerate");
    const std::uint32_t lower = area2 > 0 ? static_cast<std::uint32_t>(n) : 0u,
                        upper = area2 > 0 ? 0u : static_cast<std::uint32_t>(n);
    for (int k = 0; k < 4; ++k) e.hexes.push_back(quads[c + k] + lower);
    for (int k = 0; k < 4; ++k) e.hexes.push_back(quads[c + k] + upper);
  }
  return e;
}

std::vector<double> extrude_node_values(const std::vector<double>& plane, bool positions) {
  const std::size_t n = plane.size() / 3;
  std::vector<double> out(2 * plane.size());
  for (std::size_t q = 0; q < n; ++q)
    for (int a = 0; a < 3; ++a) {
      out[3 * q + a] = plane[3 * q + a];
      out[3 * (n + q) + a] = plane[3 * q + a];
    }
  if (positions)
    for (std::size_t q = 0; q < n; ++q) out[3 * q + 1] = -0.5, out[3 * (n + q) + 1] = 0.5;
  return out;
}

std::vector<double> fold_node_forces(const std::vector<double>& extruded) {
  const std::size_t n = extruded.size() / 6;
  std::vector<double> out(3 * n);
  for (std::size_t q = 0; q < n; ++q)
    for (int a = 0; a < 3; ++a) out[3 * q + a] = extruded[3 * q + a] + extruded[3 * (n + q) + a];
  return out;
}

}  // namespace mps
