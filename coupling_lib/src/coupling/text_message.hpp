// Goodbye and error messages, the two text messages both endpoints send (internal to
// coupling_lib; PROTOCOL.md "Ending a run").
#pragma once

#include <cstdint>
#include <string>

#include "fsi/coupling/channel.hpp"
#include "fsi_interface/wire.hpp"

namespace fsi::coupling::detail {

/// Sends a message of `type` (goodbye or error) carrying `text`, stamped with the endpoint's
/// current step and time.
inline void send_text(Channel& channel, wire::MessageType type, std::uint16_t version,
                      std::uint64_t step, double time, const std::string& text) {
  wire::Header h;
  h.version = version;
  h.type = static_cast<std::uint16_t>(type);
  h.step = step;
  h.time = time;
  channel.send(wire::encode_text(h, 0, text));
}

}  // namespace fsi::coupling::detail
