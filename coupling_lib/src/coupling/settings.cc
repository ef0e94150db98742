#include "fsi/coupling/settings.hpp"

#include <cmath>
#include <cstdlib>

#include "fsi/case_file.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"

namespace fsi::coupling {

void check_endpoint(const std::string& url, const std::string& what) {
  bool tcp = url.rfind("tcp://", 0) == 0 && url.size() > 6 && url.find(':', 6) != std::string::npos;
  if (tcp) {
    // The port: a number 1 .. 65535, or "*" (any free one, when binding).
    const std::string port = url.substr(url.rfind(':') + 1);
    char* end = nullptr;
    const long n = std::strtol(port.c_str(), &end, 10);
    if (port != "*" && (port.empty() || *end || n < 1 || n > 65535))
      throw InputError(what + " = \"" + url + "\": port " + port +
                       " is not a TCP port (1 .. 65535)");
  }
  const bool ipc = url.rfind("ipc://", 0) == 0 && url.size() > 6;
  if (!tcp && !ipc)
    throw InputError(what + " = \"" + url +
                     "\": not a ZeroMQ endpoint (use tcp://HOST:PORT or ipc:///path)");
}

namespace {
// The [coupling] keys themselves (not end_time): read and checked the same way whether the run
// is coupled or not, so that a typo in them is refused in an uncoupled run too.
void read_section(const CaseFile& c, Settings& s) {
  s.endpoint = c.get_string("coupling.endpoint", s.endpoint);
  if (c.has("coupling.endpoint"))
    check_endpoint(s.endpoint, c.where("coupling.endpoint") + ": coupling.endpoint");
  const long every = c.get_int("coupling.exchange_every", 1);
  c.require(every >= 1 && every <= 1000000, "coupling.exchange_every", "must be 1 .. 1000000");
  s.exchange_every = static_cast<int>(every);
  s.heartbeat_interval = c.get_positive("coupling.heartbeat_interval", s.heartbeat_interval);
  s.peer_timeout = c.get_positive("coupling.peer_timeout", s.peer_timeout);
  c.require(s.peer_timeout >= 2 * s.heartbeat_interval, "coupling.peer_timeout",
            "must be at least twice coupling.heartbeat_interval (" +
                std::to_string(s.heartbeat_interval) + " s), or a live peer looks dead");
  s.connect_timeout = c.get_positive("coupling.connect_timeout", s.connect_timeout);
  s.step_timeout = c.get_positive("coupling.step_timeout", s.step_timeout);
  s.trace = c.get_bool("coupling.trace", false);

  const std::string scheme = c.get_string("coupling.scheme", "staggered");
  c.require(scheme == "staggered" || scheme == "implicit", "coupling.scheme",
            "\"" + scheme + "\": choose \"staggered\" or \"implicit\"");
  s.scheme = scheme == "implicit" ? Scheme::implicit : Scheme::staggered;
  const char* implicit_keys[] = {"tolerance",  "max_iterations", "acceleration",
                                 "relaxation", "reuse_windows",  "on_divergence"};
  if (s.scheme == Scheme::staggered) {
    // A key of a scheme that is off would be silently ignored: refuse it instead.
    for (const char* k : implicit_keys) {
      const std::string key = std::string("coupling.") + k;
      c.require(!c.has(key), key,
                "belongs to coupling.scheme = \"implicit\" (the scheme is \"staggered\")");
    }
    return;
  }
  s.tolerance = c.get_double("coupling.tolerance", s.tolerance);
  c.require(s.tolerance > 0 && s.tolerance < 1, "coupling.tolerance",
            "must be > 0 and < 1 (a relative residual)");
  const long iters = c.get_int("coupling.max_iterations", s.max_iterations);
  c.require(iters >= 1 && iters <= 1000, "coupling.max_iterations", "must be 1 .. 1000");
  s.max_iterations = static_cast<int>(iters);
  const std::string acc = c.get_string("coupling.acceleration", "iqn-ils");
  c.require(acc == "constant" || acc == "aitken" || acc == "iqn-ils", "coupling.acceleration",
            "\"" + acc + "\": choose \"constant\", \"aitken\" or \"iqn-ils\"");
  s.acceleration = acc == "constant" ? Acceleration::constant
                   : acc == "aitken" ? Acceleration::aitken
                                     : Acceleration::iqn_ils;
  s.relaxation = c.get_double("coupling.relaxation", s.relaxation);
  c.require(s.relaxation > 0 && s.relaxation <= 1, "coupling.relaxation", "must be in (0, 1]");
  // A key of an acceleration that is off would do nothing: refused instead.
  c.require(!c.has("coupling.reuse_windows") || s.acceleration == Acceleration::iqn_ils,
            "coupling.reuse_windows",
            "belongs to coupling.acceleration = \"iqn-ils\" (it is \"" + acc + "\")");
  const long reuse = c.get_int("coupling.reuse_windows", s.reuse_windows);
  c.require(reuse >= 0 && reuse <= 100, "coupling.reuse_windows", "must be 0 .. 100");
  s.reuse_windows = static_cast<int>(reuse);
  const std::string div = c.get_string("coupling.on_divergence", "continue");
  c.require(div == "continue" || div == "stop", "coupling.on_divergence",
            "\"" + div + "\": choose \"continue\" or \"stop\"");
  s.stop_on_divergence = div == "stop";
  // Implicit windows write no checkpoints yet (a checkpoint's state must be a converged one on
  // both sides): refuse the interval rather than write checkpoints that cannot be paired.
  c.require(c.get_double("output.checkpoint_interval", 0.0) <= 0, "output.checkpoint_interval",
            "checkpoints are not written with coupling.scheme = \"implicit\" (use 0)");
}
}  // namespace

void check_coupling_section(const CaseFile& c) {
  Settings s;
  read_section(c, s);
}

Settings read_settings(const CaseFile& c, const std::string& endpoint_override) {
  Settings s;
  read_section(c, s);
  if (!endpoint_override.empty()) {
    check_endpoint(endpoint_override, "--endpoint");
    s.endpoint = endpoint_override;
  }
  s.end_time = c.get_positive("end_time");
  c.require(std::isfinite(s.end_time), "end_time", "must be finite");
  s.case_hash = c.hash();
  // The handshake compares it (PROTOCOL.md): a plane peer and a 3D peer refuse each other.
  s.dimension = read_dimension(c);
  return s;
}

}  // namespace fsi::coupling
