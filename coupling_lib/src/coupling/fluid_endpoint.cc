#include "fsi/coupling/fluid_endpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fsi/error.hpp"
#include "fsi_interface/wire.hpp"
#include "handshake_check.hpp"
#include "text_message.hpp"

namespace fsi::coupling {

using wire::MessageType;

FluidEndpoint::FluidEndpoint(const Settings& settings, std::string solver, double own_dt,
                             const std::string& trace_path, LayoutExpectation expect,
                             std::uint16_t protocol_version)
    : settings_(settings),
      solver_(std::move(solver)),
      own_dt_(own_dt),
      expect_(expect),
      version_(protocol_version ? protocol_version : wire::kProtocolVersion) {
  ChannelOptions o;
  o.endpoint = settings_.endpoint;
  o.bind = true;
  o.self = "fluid (" + solver_ + ")";
  o.peer = "structure";
  o.heartbeat_interval = settings_.heartbeat_interval;
  o.peer_timeout = settings_.peer_timeout;
  o.connect_timeout = settings_.connect_timeout;
  o.version = version_;
  if (settings_.trace) o.trace_path = trace_path;
  channel_ = std::make_unique<Channel>(o);
}

FluidEndpoint::~FluidEndpoint() {
  if (!channel_ || said_goodbye_ || failed_) return;
  if (peer_goodbye_) {
    try {
      detail::send_text(*channel_, MessageType::goodbye, version_, step_, time_, "finished");
    } catch (...) {
    }
  } else {
    fail("stopped before the end of the run");
  }
}

ChannelStats FluidEndpoint::stats() const { return channel_->stats(); }

void FluidEndpoint::fail(const std::string& why) noexcept {
  if (!channel_ || failed_ || said_goodbye_) return;
  failed_ = true;
  // No structure has said hello: nobody to tell, and a send to no peer would block for
  // peer_timeout (a stopped or refused run would linger that long).
  if (!hello_) return;
  try {
    detail::send_text(*channel_, MessageType::error, version_, step_, time_,
                      channel_->options().self + ": " + why);
    channel_->closing();
  } catch (...) {
  }
}

InterfaceLayout FluidEndpoint::handshake() {
  const std::string& me = channel_->options().self;
  // The wait for a peer that may never come: a stop signal ends it at once.
  channel_->stop_on_signal(true);
  Received r = channel_->receive(settings_.connect_timeout + settings_.peer_timeout,
                                 "the structure's hello");
  channel_->stop_on_signal(false);
  hello_ = true;  // a structure is there (whatever it sent): it is told why we stop
  auto refuse = [&](const std::string& msg) {
    fail(msg);
    throw RunError(msg);
  };
  if (r.type() == MessageType::error) {
    failed_ = true;
    channel_->peer_closed();
    throw RunError("the structure stopped: " + wire::decode_text(r.payload, r.size, nullptr));
  }
  if (r.type() != MessageType::hello)
    refuse(std::string("expected a hello from the structure, got a ") + wire::to_string(r.type()) +
           " message");
  wire::Handshake hello;
  try {
    hello = wire::decode_handshake(r.payload, r.size, true);
  } catch (const wire::FormatError& e) {
    refuse(std::string("malformed hello from the structure: ") + e.what());
  }
  const std::string peer = "structure (" + hello.solver + ")";
  wire::Handshake mine;
  mine.exchange_every = static_cast<std::uint32_t>(settings_.exchange_every);
  mine.case_hash = settings_.case_hash;
  mine.own_dt = own_dt_;
  mine.end_time = settings_.end_time;
  mine.start_step = start_step_;
  mine.dimension = static_cast<std::uint32_t>(settings_.dimension);
  mine.capabilities = wire::kCanRepeatWindow;  // the fluid drives the iteration
  mine.solver = solver_;
  auto problems = detail::compare_handshakes(mine, hello, me, peer);
  const bool cannot_repeat =
      settings_.scheme == Scheme::implicit && !(hello.capabilities & wire::kCanRepeatWindow);
  if (cannot_repeat)
    problems.push_back(
        "coupling.scheme = \"implicit\" repeats each window until it converges, "
        "and " +
        peer +
        " cannot repeat a window (its hello does not declare kCanRepeatWindow; "
        "use coupling.scheme = \"staggered\" with it)");
  layout_.node_count = hello.node_count;
  layout_.dimension = hello.dimension;
  layout_.cells = std::move(hello.cells);
  const std::uint64_t computed = layout_.hash();
  if (computed != hello.layout_hash)
    problems.push_back("interface layout: " + peer + " declares layout hash " +
                       hex64(hello.layout_hash) + ", its connectivity hashes to " +
                       hex64(computed) + " (corrupted hello)");
  try {
    layout_.check(peer);
  } catch (const RunError& e) {
    problems.push_back(e.what());
  }
  const std::uint32_t cells = layout_.cell_count();
  if ((expect_.node_count && expect_.node_count != hello.node_count) ||
      (expect_.cell_count && expect_.cell_count != cells) ||
      (expect_.layout_hash && expect_.layout_hash != computed))
    problems.push_back(
        "interface layout: " + peer + " declares " +
        detail::layout_text(hello.node_count, cells, computed) + ", " + me + " expects " +
        detail::layout_text(expect_.node_count, expect_.cell_count, expect_.layout_hash) +
        " (0 = any)");
  if (!problems.empty() && (mine.start_step != hello.start_step || cannot_repeat)) {
    // Two checkpoints that do not belong together, or a scheme the structure cannot run: bad
    // input (exit 2), not a run-time failure.
    const std::string msg = "handshake refused: " + detail::join(problems);
    fail(msg);
    throw InputError(msg);
  }
  if (!problems.empty()) refuse("handshake refused: " + detail::join(problems));
  peer_ = PeerInfo{hello.solver, hello.dimension, hello.own_dt, hello.exchange_every};

  mine.node_count = layout_.node_count;
  mine.cell_count = cells;
  mine.layout_hash = computed;
  wire::Header h;
  h.version = version_;
  h.type = static_cast<std::uint16_t>(MessageType::welcome);
  h.dt = own_dt_;
  channel_->send(wire::encode_handshake(h, mine, false));
  step_ = start_step_;
  time_ = start_time_;
  return layout_;
}

bool FluidEndpoint::receive_state(std::vector<double>& x, std::vector<double>& v) {
  if (state_received_)
    throw RunError("receive_state: the state of step " + std::to_string(step_) +
                   " was already received; send its forces first");
  Received r = channel_->receive(settings_.step_timeout, [this] {
    return "the state of step " + std::to_string(step_) + " (coupling.step_timeout)";
  });
  auto refuse = [&](const std::string& msg) {
    fail(msg);
    throw RunError(msg);
  };
  switch (r.type()) {
    case MessageType::state: {
      if (r.header.step != step_ || r.header.time != time_)
        refuse("out-of-order state from the structure: step " + std::to_string(r.header.step) +
               " at t = " + detail::real(r.header.time) + ", expected step " +
               std::to_string(step_) + " at t = " + detail::real(time_));
      const std::size_t n3 = 3 * std::size_t(layout_.node_count);
      x.resize(n3);
      v.resize(n3);
      bool finite = false;  // checked while copying out of the message (one pass)
      try {
        wire::decode_state(r.payload, r.size, layout_.node_count, x.data(), v.data(), &finite);
      } catch (const wire::FormatError& e) {
        refuse(std::string("malformed state from the structure: ") + e.what());
      }
      if (!finite) {
        const std::size_t bad =
            std::min(wire::first_non_finite(x.data(), n3), wire::first_non_finite(v.data(), n3));
        refuse("the structure sent a non-finite position or velocity at node " +
               std::to_string(bad / 3) + " (step " + std::to_string(step_) + ")");
      }
      state_received_ = true;
      return true;
    }
    case MessageType::goodbye:
      peer_goodbye_ = true;
      return false;
    case MessageType::error:
      failed_ = true;
      throw RunError("the structure stopped with an error: " +
                     wire::decode_text(r.payload, r.size, nullptr));
    default:
      refuse(std::string("unexpected ") + wire::to_string(r.type()) +
             " message from the structure while waiting for the state of step " +
             std::to_string(step_));
  }
  return false;
}

void FluidEndpoint::send_forces(double dt, const std::vector<double>& forces,
                                std::uint32_t fluid_steps, bool checkpoint) {
  if (!state_received_)
    throw RunError("send_forces before receive_state at step " + std::to_string(step_));
  const std::size_t n3 = 3 * std::size_t(layout_.node_count);
  if (forces.size() != n3)
    throw RunError("send_forces: " + std::to_string(forces.size()) +
                   " force values, the interface needs " + std::to_string(n3));
  auto refuse = [&](const std::string& msg) {
    fail(msg);
    throw RunError(msg);
  };
  if (!(dt > 0) || !std::isfinite(dt))
    refuse("send_forces: window dt = " + detail::real(dt) + " at step " + std::to_string(step_));
  wire::Header h;
  h.version = version_;
  h.type = static_cast<std::uint16_t>(MessageType::forces);
  h.step = step_;
  h.time = time_;
  h.dt = dt;
  // The copy into the message checks finiteness on the way (one pass); a NaN or infinity cancels
  // the message, and only then is the offending node searched for, to name it.
  if (repeat_next_ && dt != window_dt_)
    refuse("send_forces: a repeated window must keep its dt (" + detail::real(window_dt_) +
           " s), got " + detail::real(dt) + " s at step " + std::to_string(step_));
  const bool sent = channel_->send_checked(
      wire::forces_message_bytes(layout_.node_count), [&](unsigned char* msg) {
        bool finite = false;
        wire::encode_forces(msg, h, forces.data(), layout_.node_count, fluid_steps, &finite,
                            checkpoint, repeat_next_);
        return finite;
      });
  if (!sent)
    refuse("non-finite force at interface node " +
           std::to_string(wire::first_non_finite(forces.data(), n3) / 3) + " at step " +
           std::to_string(step_));
  window_time_ = time_;
  window_dt_ = dt;
  repeat_next_ = false;
  ++step_;
  time_ = time_ + dt;
  state_received_ = false;
}

void FluidEndpoint::repeat_window() {
  if (settings_.scheme != Scheme::implicit)
    throw RunError("repeat_window: coupling.scheme is \"staggered\"");
  if (!state_received_ || step_ == start_step_)
    throw RunError("repeat_window: no window answered yet at step " + std::to_string(step_));
  // Back to window n: its forces go again and state n+1 is expected anew. T^n is restored
  // from what was sent, so that T^{n+1} = T^n + dt is the same sum on both sides again.
  --step_;
  time_ = window_time_;
  repeat_next_ = true;
  ++repeats_;
}

void FluidEndpoint::goodbye() {
  if (said_goodbye_ || failed_) return;
  detail::send_text(*channel_, MessageType::goodbye, version_, step_, time_, "finished");
  said_goodbye_ = true;
  channel_->closing();
  try {
    while (!peer_goodbye_) {
      Received r = channel_->receive(settings_.peer_timeout, "the structure's goodbye");
      if (r.type() == MessageType::goodbye || r.type() == MessageType::error) peer_goodbye_ = true;
    }
  } catch (const RunError& e) {
    std::fprintf(stderr, "%s: warning: %s\n", solver_.c_str(), e.what());
  }
}

}  // namespace fsi::coupling
