#include "fsi/coupling/settings.hpp"

#include <cmath>

#include "fsi/case_file.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"

namespace fsi::coupling {

void check_endpoint(const std::string& url, const std::string& what) {
  const bool tcp =
      url.rfind("tcp://", 0) == 0 && url.size() > 6 && url.find(':', 6) != std::string::npos;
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
