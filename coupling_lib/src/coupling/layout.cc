#include "fsi/coupling/layout.hpp"

#include <cinttypes>
#include <cstdio>

#include "fsi/error.hpp"
#include "fsi_interface/protocol.hpp"

namespace fsi::coupling {

std::uint64_t InterfaceLayout::hash() const { return wire::layout_hash(node_count, cells); }

void InterfaceLayout::check(const std::string& who) const {
  if (cells.size() % 8 != 0)
    throw RunError(who + ": interface connectivity of " + std::to_string(cells.size()) +
                   " indices is not a multiple of 8");
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (cells[i] >= node_count)
      throw RunError(who + ": interface cell " + std::to_string(i / 8) + " names node " +
                     std::to_string(cells[i]) + ", there are " + std::to_string(node_count));
}

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, v);
  return buf;
}

}  // namespace fsi::coupling
