// The fluid-structure wire contract: message types, header layout, handshake fields.
//
// Plain C++17, no third-party headers: a solver in any language can implement this contract from
// interface/PROTOCOL.md alone; this header and wire.hpp are its C++ expression. Every multi-byte
// field is little-endian. Every message starts with the 48-byte Header and carries the coupling
// step index and the time, so that a lost, duplicated or reordered message is caught, not absorbed
// (GUIDE section 3; the seed's staggered scheme, section 4.2 and Fig. 5).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fsi::wire {

/// "FSIC" as the first four bytes of every message.
constexpr std::uint32_t kMagic = 0x43495346u;
/// Bumped on any change of a layout below; peers with different versions refuse each other.
/// Version 2 (checkpoint and restart): the handshake carries start_step, the forces' fluid_steps
/// word the checkpoint request (kCheckpointRequest). Version 3 (plane scenes, issue 17): the
/// handshake carries the scene's dimension, and a 2D layout's cells are quadrilaterals of 4 nodes.
/// Version 4 (implicit coupling, issue 32): the handshake carries the sender's capabilities
/// (kCanRepeatWindow), the forces' fluid_steps word the repeat flag (kRepeatWindow).
constexpr std::uint16_t kProtocolVersion = 4;
constexpr std::size_t kHeaderBytes = 48;

enum class MessageType : std::uint16_t {
  hello = 1,      // structure -> fluid: handshake, declares the interface layout
  welcome = 2,    // fluid -> structure: handshake answer (acceptance)
  state = 3,      // structure -> fluid: node positions and velocities at (step, time)
  forces = 4,     // fluid -> structure: nodal forces for the window [time, time + dt]
  heartbeat = 5,  // either way, while idle: "I am alive"
  goodbye = 6,    // either way: the run is over (normal end)
  error = 7,      // either way: the sender stops on an error; payload is the message text
};

inline const char* to_string(MessageType t) {
  switch (t) {
    case MessageType::hello:
      return "hello";
    case MessageType::welcome:
      return "welcome";
    case MessageType::state:
      return "state";
    case MessageType::forces:
      return "forces";
    case MessageType::heartbeat:
      return "heartbeat";
    case MessageType::goodbye:
      return "goodbye";
    case MessageType::error:
      return "error";
  }
  return "unknown";
}
inline bool is_known_type(std::uint16_t t) { return t >= 1 && t <= 7; }

/// Unit systems; only SI (m, kg, s, N) exists. Carried so that a solver in other units is refused.
enum class Units : std::uint32_t { si = 1 };
inline const char* to_string(Units u) { return u == Units::si ? "SI (m, kg, s, N)" : "unknown"; }

/// The fixed header. Byte offsets: magic 0, version 4, type 6, step 8, time 16, dt 24,
/// payload_bytes 32, sequence 40.
struct Header {
  std::uint32_t magic = kMagic;
  std::uint16_t version = kProtocolVersion;
  std::uint16_t type = 0;
  std::uint64_t step = 0;           // coupling step index n (exchange count, starts at 0)
  double time = 0.0;                // T^n, s
  double dt = 0.0;                  // forces: window length T^{n+1} - T^n; hello/welcome: own step
  std::uint64_t payload_bytes = 0;  // bytes after the header
  std::uint64_t sequence = 0;       // per sender, 0, 1, 2, ... over all messages incl. heartbeats
};

/// Handshake payload of hello (structure -> fluid) and welcome (fluid -> structure).
/// Byte offsets within the payload: units 0, node_count 4, cell_count 8, exchange_every 12,
/// case_hash 16, layout_hash 24, own_dt 32, end_time 40, start_step 48, dimension 56,
/// capabilities 60, name_length 64, name bytes 68.., then (hello only) cell_count *
/// nodes_per_cell(dimension) uint32 node indices.
struct Handshake {
  std::uint32_t units = static_cast<std::uint32_t>(Units::si);
  std::uint32_t node_count = 0;
  std::uint32_t cell_count = 0;
  std::uint32_t exchange_every = 1;  // fluid steps per exchange ([coupling] exchange_every)
  std::uint64_t case_hash = 0;       // CaseFile::hash() of the resolved case
  std::uint64_t layout_hash = 0;     // layout_hash(node_count, cells)
  double own_dt = 0.0;               // sender's nominal step (s); 0 = not limited
  double end_time = 0.0;             // s
  /// The exchange the sender starts at: 0, or the exchange of the checkpoint it restarted from
  /// (both sides must restart from the same exchange).
  std::uint64_t start_step = 0;
  /// The scene's dimension (the case's top-level `dimension`): 3, or 2 for a plane scene in the
  /// x-z plane. Both sides must agree; it also sets the nodes per interface cell.
  std::uint32_t dimension = 3;
  /// What the sender can do beyond the staggered exchange (bits: kCanRepeatWindow).
  std::uint32_t capabilities = 0;
  std::string solver;                // the sender's program name, for messages
  std::vector<std::uint32_t> cells;  // hello only: nodes_per_cell(dimension) node ids per cell
};

/// Nodes of an interface cell: 8 (VTK hexahedron) in 3D; 4 (VTK quadrilateral, in the x-z
/// plane, counter-clockwise seen from -y) in 2D. 0 for any other dimension.
constexpr std::uint32_t nodes_per_cell(std::uint32_t dimension) {
  return dimension == 3 ? 8u : dimension == 2 ? 4u : 0u;
}

/// Forces payload: the top bit of the fluid_steps word asks the structure to checkpoint the state
/// it sends next (the fluid checkpoints on receiving it: the pair is of the same exchange).
constexpr std::uint32_t kCheckpointRequest = 0x80000000u;
/// Forces payload: bit 30 of the fluid_steps word says that these forces redo window n (the
/// header's step): the structure goes back to the state it held when window n's first forces
/// arrived, advances again with these, and sends state n+1 anew (the implicit coupling,
/// PROTOCOL.md "Implicit windows").
constexpr std::uint32_t kRepeatWindow = 0x40000000u;
/// The bits of the fluid_steps word that are flags, not the count.
constexpr std::uint32_t kFluidStepsFlags = kCheckpointRequest | kRepeatWindow;
/// Handshake capability: the sender can repeat a window (a structure: keep the state of the
/// window's start and go back to it on kRepeatWindow; the fluid drives the iteration).
constexpr std::uint32_t kCanRepeatWindow = 0x1u;

/// FNV-1a (64 bit) over bytes, the hash used for layouts and traces.
inline std::uint64_t fnv1a(const void* data, std::size_t n,
                           std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

/// Hash of an interface layout: FNV-1a over the little-endian bytes of node_count, cell_count and
/// the connectivity. Two sides agree on it only when they agree on every node index (the
/// dimension is compared on its own).
inline std::uint64_t layout_hash(std::uint32_t node_count, const std::vector<std::uint32_t>& cells,
                                 std::uint32_t cell_nodes = 8) {
  auto mix32 = [](std::uint64_t h, std::uint32_t v) {
    unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                          static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
    return fnv1a(b, 4, h);
  };
  std::uint64_t h = mix32(14695981039346656037ull, node_count);
  h = mix32(h, static_cast<std::uint32_t>(cells.size() / cell_nodes));
  for (std::uint32_t c : cells) h = mix32(h, c);
  return h;
}

}  // namespace fsi::wire
