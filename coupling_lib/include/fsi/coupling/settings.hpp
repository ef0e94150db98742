// The [coupling] section of a case file, read identically by both sides of a coupled run.
#pragma once

#include <cstdint>
#include <string>

namespace fsi {
class CaseFile;
}

namespace fsi::coupling {

/// Every [coupling] key, with its default and meaning. Both solvers call read_settings() on the
/// same case file, so both agree on every value (and the handshake compares the case hash to be
/// sure).
struct Settings {
  /// [coupling] endpoint: ZeroMQ address, "tcp://HOST:PORT" or "ipc:///path". The fluid binds it,
  /// the structure connects to it. The command-line option --endpoint overrides it (fsi run uses
  /// that to pick a free local endpoint; two hosts: fluid "tcp://*:5555", structure
  /// "tcp://fluidhost:5555").
  std::string endpoint = "tcp://127.0.0.1:5555";
  /// [coupling] exchange_every: fluid steps per exchange (>= 1). The structure then advances the
  /// sum of those fluid steps with their time-averaged force (PROTOCOL.md, "Time stepping").
  int exchange_every = 1;
  /// [coupling] heartbeat_interval (s): an idle side sends a heartbeat this often.
  double heartbeat_interval = 0.5;
  /// [coupling] peer_timeout (s): a peer silent (not even a heartbeat) this long is dead or hung.
  double peer_timeout = 5.0;
  /// [coupling] connect_timeout (s): the peer must have answered the handshake within this time.
  double connect_timeout = 30.0;
  /// [coupling] step_timeout (s): the longest wait for the peer's next step, even while its
  /// heartbeats arrive (catches a peer whose solver loop is stuck but whose I/O thread lives).
  double step_timeout = 600.0;
  /// [coupling] trace: write coupling_trace.csv (every data message with a hash of its payload).
  bool trace = false;

  // Not keys of [coupling]: taken from the case as a whole.
  std::uint64_t case_hash = 0;  // CaseFile::hash()
  double end_time = 0.0;        // top-level end_time
  int dimension = 3;            // top-level dimension (fsi/dimension.hpp): sent in the handshake
};

/// Reads and checks [coupling], end_time and dimension. `endpoint_override` (from --endpoint) wins
/// over the case when not empty. Throws InputError naming the key and value.
Settings read_settings(const CaseFile& c, const std::string& endpoint_override = "");

/// Reads and checks the [coupling] keys alone, for a run that is not coupled: a mistyped or bad
/// [coupling] key is refused there too (check_all_used() then knows every key of the section).
void check_coupling_section(const CaseFile& c);

/// Throws InputError unless `url` is a tcp:// or ipc:// address. `what` names it in the message.
void check_endpoint(const std::string& url, const std::string& what);

}  // namespace fsi::coupling
