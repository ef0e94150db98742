// Comparison of the two sides' handshakes (internal to coupling_lib).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "fsi/coupling/layout.hpp"
#include "fsi_interface/protocol.hpp"

namespace fsi::coupling::detail {

inline std::string real(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// Every field on which `mine` and `theirs` disagree, each naming both sides' values.
inline std::vector<std::string> compare_handshakes(const wire::Handshake& mine,
                                                   const wire::Handshake& theirs,
                                                   const std::string& me, const std::string& peer) {
  std::vector<std::string> out;
  auto differ = [&](const std::string& what, const std::string& a, const std::string& b,
                    const std::string& hint) {
    out.push_back(what + ": " + me + " has " + a + ", " + peer + " has " + b + hint);
  };
  // First: a plane scene and a 3D one do not even share the meaning of a cell.
  if (mine.dimension != theirs.dimension)
    out.push_back("dimension: " + me + " is " + std::to_string(mine.dimension) + "D, " + peer +
                  " is " + std::to_string(theirs.dimension) +
                  "D (both must read the same case's top-level dimension)");
  if (mine.units != theirs.units)
    differ("units", wire::to_string(static_cast<wire::Units>(mine.units)),
           std::to_string(theirs.units), "");
  if (mine.case_hash != theirs.case_hash)
    differ("case hash", hex64(mine.case_hash), hex64(theirs.case_hash),
           " (both must read the same case file with the same --set overrides)");
  if (mine.exchange_every != theirs.exchange_every)
    differ("coupling.exchange_every", std::to_string(mine.exchange_every),
           std::to_string(theirs.exchange_every), "");
  if (mine.end_time != theirs.end_time)
    differ("end_time", real(mine.end_time), real(theirs.end_time), "");
  if (mine.start_step != theirs.start_step)
    out.push_back("fluid and structure checkpoints of different exchanges: " + me +
                  " starts at exchange " + std::to_string(mine.start_step) + ", " + peer +
                  " at exchange " + std::to_string(theirs.start_step) +
                  " (restart both from the same exchange: --restart-at, or fsi run --restart)");
  return out;
}

inline std::string layout_text(std::uint32_t nodes, std::uint32_t cells, std::uint64_t hash) {
  return std::to_string(nodes) + " nodes, " + std::to_string(cells) + " cells, layout hash " +
         hex64(hash);
}

inline std::string join(const std::vector<std::string>& parts) {
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

}  // namespace fsi::coupling::detail
