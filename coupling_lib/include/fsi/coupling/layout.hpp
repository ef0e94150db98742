// The interface layout a structure declares once (docs/CONVENTIONS.md "Interface layout"):
// N nodes and M hexahedral cells of 8 node indices each, VTK order; in a plane scene
// (dimension 2, the x-z plane) M quadrilaterals of 4, VTK_QUAD order (interface/PROTOCOL.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fsi::coupling {

struct InterfaceLayout {
  std::uint32_t node_count = 0;
  std::vector<std::uint32_t> cells;  // nodes_per_cell() per cell
  std::uint32_t dimension = 3;       // the scene's: 3 hexahedra, 2 quadrilaterals
  std::uint32_t nodes_per_cell() const { return dimension == 2 ? 4u : 8u; }
  std::uint32_t cell_count() const {
    return static_cast<std::uint32_t>(cells.size() / nodes_per_cell());
  }
  /// wire::layout_hash of this layout.
  std::uint64_t hash() const;
  /// Throws RunError unless the dimension is 2 or 3, cells.size() is a multiple of
  /// nodes_per_cell() and every index is < node_count. `who` names the side in the message.
  void check(const std::string& who) const;
};

/// What the handshake told us about the other side.
struct PeerInfo {
  std::string solver;           // its program name
  std::uint32_t dimension = 3;  // the scene's (both sides agree, or the handshake refuses)
  double own_dt = 0.0;          // its nominal step (s), 0 = not limited
  std::uint32_t exchange_every = 1;
};

/// "0x0123456789abcdef", for messages.
std::string hex64(std::uint64_t v);

}  // namespace fsi::coupling
