#include "fsi/coupling/layout.hpp"

#include <cinttypes>
#include <cstdio>

#include "fsi/error.hpp"
#include "fsi_interface/protocol.hpp"

namespace fsi::coupling {

std::uint64_t InterfaceLayout::hash() const {
  return wire::layout_hash(node_count, cells, nodes_per_cell());
}

void InterfaceLayout::check(const std::string& who) const {
  if (dimension != 2 && dimension != 3)
    throw RunError(who + ": interface layout of dimension " + std::to_string(dimension) +
                   " (2 or 3)");
  const std::size_t npc = nodes_per_cell();
  if (cells.size() % npc != 0)
    throw RunError(who + ": interface connectivity of " + std::to_string(cells.size()) +
                   " indices is not a multiple of " + std::to_string(npc) +
                   (dimension == 2 ? " (2D: quadrilaterals)" : ""));
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (cells[i] >= node_count)
      throw RunError(who + ": interface cell " + std::to_string(i / npc) + " names node " +
                     std::to_string(cells[i]) + ", there are " + std::to_string(node_count));
}

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, v);
  return buf;
}

}  // namespace fsi::coupling
