// The [coupling] section of a case file, read identically by both sides of a coupled run.
#pragma once

#include <cstdint>
#include <string>

namespace fsi {
class CaseFile;
}

namespace fsi::coupling {

/// [coupling] scheme. staggered: the seed's explicit exchange (section 4.2, Fig. 5), one pass per
/// window. implicit: each window is repeated by both sides until the interface position the
/// fluid assumed and the one the structure answers agree (PROTOCOL.md "Implicit windows").
enum class Scheme { staggered, implicit };
/// [coupling] acceleration of the implicit scheme's fixed-point iteration (window_iteration.hpp):
/// constant under-relaxation, Aitken's dynamic relaxation, or interface quasi-Newton with an
/// inverse Jacobian from least squares (IQN-ILS, Degroote et al. 2009).
enum class Acceleration { constant, aitken, iqn_ils };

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
  /// [coupling] scheme: "staggered" (default) or "implicit".
  Scheme scheme = Scheme::staggered;
  // ---- the implicit scheme's keys (refused with scheme = "staggered") ----
  /// [coupling] tolerance: a window has converged when the interface residual, the structure's
  /// answer minus the position the fluid assumed, is at most this fraction of the window's
  /// interface displacement (relative, RMS over the nodes).
  double tolerance = 1e-3;
  /// [coupling] max_iterations: passes per window at most; a window that has not converged by
  /// then is counted (summary.json) and, with on_divergence = "stop", ends the run.
  int max_iterations = 50;
  /// [coupling] acceleration: "constant", "aitken" or "iqn-ils" (default).
  Acceleration acceleration = Acceleration::iqn_ils;
  /// [coupling] relaxation: omega of constant relaxation, and the first iteration's omega of
  /// Aitken and of IQN-ILS (0 < omega <= 1).
  double relaxation = 0.5;
  /// [coupling] reuse_windows: IQN-ILS keeps the columns of this many past windows (0: none).
  int reuse_windows = 8;
  /// [coupling] on_divergence: "continue" (accept the last pass, count the window) or "stop"
  /// (end the run with a clear line, exit 1, summary written).
  bool stop_on_divergence = false;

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
