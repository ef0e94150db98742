// One side of a coupling connection: a ZeroMQ PAIR socket over tcp:// or ipc://. Every incoming
// message's framing, protocol version and sequence number is checked; heartbeats go out while
// the side is idle; a peer silent for peer_timeout is reported, never waited on forever.
//
// The solver thread uses the socket directly (under a mutex) for send() and receive(), so an
// exchange costs no extra thread hop: receive() blocks in ZeroMQ's own recv on the data socket
// and does the housekeeping of a wait (heartbeats, connection events, the peer's silence) only
// when nothing came for a tick (20 ms at most). While the solver computes between two calls, a
// watchdog thread takes the mutex every few milliseconds to send heartbeats, read what arrived
// (kept for the next receive()) and check the peer's silence: a solver that computes for minutes
// between two exchanges still looks alive to its peer. While the solver thread is at the socket
// (in a call, or back within a tick) the watchdog stays off it and off the mutex.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fsi_interface/protocol.hpp"

namespace fsi::coupling {

struct ChannelOptions {
  std::string endpoint;       // tcp://... or ipc://...
  bool bind = false;          // bind (fluid) or connect (structure)
  std::string self = "self";  // names for messages: "structure (structure_rigid)"
  std::string peer = "peer";  // "fluid"
  double heartbeat_interval = 0.5;
  double peer_timeout = 5.0;
  double connect_timeout = 30.0;
  std::string trace_path;                          // coupling_trace.csv, empty: no trace
  std::uint16_t version = wire::kProtocolVersion;  // spoken and expected (tests may lie)
};

/// A received data message (never a heartbeat). `payload` stays valid while this object lives.
struct Received {
  wire::Header header;
  const unsigned char* payload = nullptr;
  std::size_t size = 0;
  std::shared_ptr<void> hold;
  wire::MessageType type() const { return static_cast<wire::MessageType>(header.type); }
};

struct ChannelStats {
  std::uint64_t messages_sent = 0, messages_received = 0;
  std::uint64_t bytes_sent = 0, bytes_received = 0;
  double wait_s = 0.0;  // solver-thread time spent blocked in receive()
  // Times the watchdog thread did the housekeeping (heartbeat, reads, the peer's silence): only
  // while the solver thread was away from the socket for more than a tick (computing).
  std::uint64_t watchdog_runs = 0;
};

class Channel {
 public:
  /// Binds or connects and starts the I/O thread. Throws RunError when the address is unusable.
  explicit Channel(ChannelOptions options);
  ~Channel();
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;

  /// Queues a complete message (header + payload, as wire.hpp encodes it); the I/O thread stamps
  /// the sequence number. Throws RunError if the channel has already failed.
  void send(std::vector<unsigned char>&& message);
  /// Same, for the bulk messages: `encode` writes the `bytes` of the message straight into the
  /// transport's buffer (no zero-fill, no copy).
  void send(std::size_t bytes, const std::function<void(unsigned char*)>& encode);
  /// Same, but `encode` may refuse the message by returning false (the endpoints' encoders do
  /// when the copy into the buffer met a NaN or infinity): then nothing is sent, no sequence
  /// number is used, and send_checked returns false.
  bool send_checked(std::size_t bytes, const std::function<bool(unsigned char*)>& encode);
  /// The next data message. Throws RunError naming the peer when the I/O thread found a fault
  /// (malformed message, version mismatch, lost message, silent peer, no peer at all) or when
  /// nothing arrives within `timeout_s` ("waiting for <what>").
  Received receive(double timeout_s, const std::string& what);
  /// Same, with `what` made only when it is needed for a message (the hot path builds no string).
  Received receive(double timeout_s, const std::function<std::string()>& what);
  /// While true, receive() ends with "interrupted while waiting for ..." as soon as a stop
  /// signal has been noted (fsi/stop_signal.hpp), whichever thread the signal reached: the
  /// endpoints set it for the handshake's long wait for a peer that may never come. Off
  /// otherwise: a fluid stopping on a signal still waits for the state that pairs its last
  /// checkpoint.
  void stop_on_signal(bool on);
  /// After our goodbye or error: stop heartbeats and stop watching the peer's silence.
  void closing();
  /// The peer has said goodbye (or sent an error): its silence from now on is no fault.
  void peer_closed();

  const ChannelOptions& options() const;
  ChannelStats stats() const;

 private:
  struct Impl;
  class SolverAtSocket;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fsi::coupling
