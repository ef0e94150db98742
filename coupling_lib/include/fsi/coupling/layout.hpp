// The interface layout a structure declares once (docs/CONVENTIONS.md "Interface layout"):
// N nodes and M hexahedral cells of 8 node indices each, VTK order.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fsi::coupling {

struct InterfaceLayout {
  std::uint32_t node_count = 0;
  std::vector<std::uint32_t> cells;  // 8 per cell
  std::uint32_t cell_count() const { return static_cast<std::uint32_t>(cells.size() / 8); }
  /// wire::layout_hash of this layout.
  std::uint64_t hash() const;
  /// Throws RunError unless cells.size() is a multiple of 8 and every index is < node_count.
  /// `who` names the side in the message.
  void check(const std::string& who) const;
};

/// What the handshake told us about the other side.
struct PeerInfo {
  std::string solver;   // its program name
  double own_dt = 0.0;  // its nominal step (s), 0 = not limited
  std::uint32_t exchange_every = 1;
};

/// "0x0123456789abcdef", for messages.
std::string hex64(std::uint64_t v);

}  // namespace fsi::coupling
