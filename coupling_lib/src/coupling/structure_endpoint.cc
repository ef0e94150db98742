#include "fsi/coupling/structure_endpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fsi/error.hpp"
#include "fsi_interface/wire.hpp"
#include "handshake_check.hpp"
#include "text_message.hpp"

namespace fsi::coupling {

using wire::MessageType;

StructureEndpoint::StructureEndpoint(const Settings& settings, std::string solver, double own_dt,
                                     const std::string& trace_path)
    : settings_(settings), solver_(std::move(solver)), own_dt_(own_dt) {
  ChannelOptions o;
  o.endpoint = settings_.endpoint;
  o.bind = false;  // the fluid binds, the structure connects (PROTOCOL.md "Transport")
  o.self = "structure (" + solver_ + ")";
  o.peer = "fluid";
  o.heartbeat_interval = settings_.heartbeat_interval;
  o.peer_timeout = settings_.peer_timeout;
  o.connect_timeout = settings_.connect_timeout;
  if (settings_.trace) o.trace_path = trace_path;
  channel_ = std::make_unique<Channel>(o);
}

StructureEndpoint::~StructureEndpoint() {
  if (!channel_ || said_goodbye_ || failed_) return;
  if (peer_goodbye_) {
    try {
      detail::send_text(*channel_, MessageType::goodbye, wire::kProtocolVersion, step_, time_,
                        "finished");
    } catch (...) {
    }
  } else {
    fail("stopped before the end of the run");
  }
}

ChannelStats StructureEndpoint::stats() const { return channel_->stats(); }

void StructureEndpoint::fail(const std::string& why) noexcept {
  if (!channel_ || failed_ || said_goodbye_) return;
  failed_ = true;
  try {
    detail::send_text(*channel_, MessageType::error, wire::kProtocolVersion, step_, time_,
                      channel_->options().self + ": " + why);
    channel_->closing();
  } catch (...) {
  }
}

PeerInfo StructureEndpoint::handshake(const InterfaceLayout& layout) {
  const std::string& me = channel_->options().self;
  layout.check(me);
  // The solver's cells and the case's dimension (settings) must agree before anything is sent.
  if (static_cast<int>(layout.dimension) != settings_.dimension)
    throw InputError(me + ": its interface layout is " + std::to_string(layout.dimension) +
                     "D, the case's dimension = " + std::to_string(settings_.dimension));
  layout_ = layout;
  wire::Handshake hello;
  hello.dimension = layout.dimension;
  hello.node_count = layout.node_count;
  hello.cell_count = layout.cell_count();
  hello.exchange_every = static_cast<std::uint32_t>(settings_.exchange_every);
  hello.case_hash = settings_.case_hash;
  hello.layout_hash = layout.hash();
  hello.own_dt = own_dt_;
  hello.end_time = settings_.end_time;
  hello.start_step = start_step_;
  hello.capabilities = can_repeat_ ? wire::kCanRepeatWindow : 0u;
  hello.solver = solver_;
  hello.cells = layout.cells;
  wire::Header h;
  h.type = static_cast<std::uint16_t>(MessageType::hello);
  h.dt = own_dt_;
  channel_->send(wire::encode_handshake(h, hello, true));

  // The wait for a peer that may never come: a stop signal ends it at once.
  channel_->stop_on_signal(true);
  Received r = channel_->receive(settings_.connect_timeout + settings_.peer_timeout,
                                 "the handshake answer (welcome)");
  channel_->stop_on_signal(false);
  if (r.type() == MessageType::error) {
    failed_ = true;
    channel_->peer_closed();
    throw RunError("fluid refused the coupling: " + wire::decode_text(r.payload, r.size, nullptr));
  }
  if (r.type() != MessageType::welcome) {
    const std::string msg = std::string("expected a welcome from the fluid, got a ") +
                            wire::to_string(r.type()) + " message";
    fail(msg);
    throw RunError(msg);
  }
  wire::Handshake welcome;
  try {
    welcome = wire::decode_handshake(r.payload, r.size, false);
  } catch (const wire::FormatError& e) {
    fail(std::string("malformed welcome: ") + e.what());
    throw RunError(std::string("malformed welcome from the fluid: ") + e.what());
  }
  const std::string peer = "fluid (" + welcome.solver + ")";
  auto problems = detail::compare_handshakes(hello, welcome, me, peer);
  if (welcome.node_count != hello.node_count || welcome.cell_count != hello.cell_count ||
      welcome.layout_hash != hello.layout_hash)
    problems.push_back(
        "interface layout: " + me + " declares " +
        detail::layout_text(hello.node_count, hello.cell_count, hello.layout_hash) + ", " + peer +
        " has " + detail::layout_text(welcome.node_count, welcome.cell_count, welcome.layout_hash));
  if (!problems.empty()) {
    const std::string msg = "handshake refused: " + detail::join(problems);
    fail(msg);
    // Two checkpoints that do not belong together: bad input (exit 2).
    if (hello.start_step != welcome.start_step) throw InputError(msg);
    throw RunError(msg);
  }
  step_ = start_step_;
  time_ = start_time_;
  return PeerInfo{welcome.solver, welcome.dimension, welcome.own_dt, welcome.exchange_every};
}

void StructureEndpoint::send_state(const std::vector<double>& x, const std::vector<double>& v) {
  const std::size_t n3 = 3 * std::size_t(layout_.node_count);
  if (x.size() != n3 || v.size() != n3)
    throw RunError("send_state: " + std::to_string(x.size()) + " positions and " +
                   std::to_string(v.size()) + " velocities, the interface needs " +
                   std::to_string(n3) + " each");
  send_state(x.data(), v.data());
}

void StructureEndpoint::send_state(const double* x, const double* v) {
  const std::size_t n3 = 3 * std::size_t(layout_.node_count);
  if (state_sent_)
    throw RunError("send_state: the state of step " + std::to_string(step_) + " was already sent");
  wire::Header h;
  h.type = static_cast<std::uint16_t>(MessageType::state);
  h.step = step_;
  h.time = time_;
  // The copy into the message checks finiteness on the way (one pass); a NaN or infinity cancels
  // the message, and only then is the offending node searched for, to name it.
  const bool sent = channel_->send_checked(
      wire::state_message_bytes(layout_.node_count), [&](unsigned char* msg) {
        bool finite = false;
        wire::encode_state(msg, h, x, v, layout_.node_count, &finite);
        return finite;
      });
  if (!sent) {
    const std::size_t bad = std::min(wire::first_non_finite(x, n3), wire::first_non_finite(v, n3));
    const std::string msg = "non-finite position or velocity at interface node " +
                            std::to_string(bad / 3) + " at step " + std::to_string(step_);
    fail(msg);
    throw RunError(msg);
  }
  state_sent_ = true;
}

bool StructureEndpoint::receive_forces(std::vector<double>& forces, double& dt) {
  forces.resize(3 * std::size_t(layout_.node_count));
  return receive_forces(forces.data(), dt);
}

bool StructureEndpoint::receive_forces(double* forces, double& dt) {
  if (!state_sent_)
    throw RunError("receive_forces before send_state at step " + std::to_string(step_));
  Received r = channel_->receive(settings_.step_timeout, [this] {
    return "the forces of step " + std::to_string(step_) + " (coupling.step_timeout)";
  });
  auto refuse = [&](const std::string& msg) {
    fail(msg);
    throw RunError(msg);
  };
  switch (r.type()) {
    case MessageType::forces: {
      bool finite = false;  // checked while copying out of the message (one pass)
      bool repeat = false;
      try {
        fluid_steps_ = wire::decode_forces(r.payload, r.size, layout_.node_count, forces, &finite,
                                           &checkpoint_, &repeat);
      } catch (const wire::FormatError& e) {
        refuse(std::string("malformed forces from the fluid: ") + e.what());
      }
      if (repeat) {
        // The implicit scheme redoes window n: same step, start time and dt as its first pass.
        if (!can_repeat_)
          refuse("the fluid asked to repeat window " + std::to_string(r.header.step) +
                 ", and this structure did not declare that it can (set_can_repeat)");
        if (step_ == start_step_ || r.header.step + 1 != step_ || r.header.time != window_time_ ||
            r.header.dt != window_dt_)
          refuse("out-of-order repeat from the fluid: step " + std::to_string(r.header.step) +
                 " at t = " + detail::real(r.header.time) + " dt = " + detail::real(r.header.dt) +
                 ", the last window was step " + std::to_string(step_ - 1) +
                 " at t = " + detail::real(window_time_) + " dt = " + detail::real(window_dt_));
        --step_;
        time_ = window_time_;
        ++repeats_;
      } else if (r.header.step != step_ || r.header.time != time_) {
        refuse("out-of-order forces from the fluid: step " + std::to_string(r.header.step) +
               " at t = " + detail::real(r.header.time) + ", expected step " +
               std::to_string(step_) + " at t = " + detail::real(time_));
      }
      repeated_ = repeat;
      if (!(r.header.dt > 0))
        refuse("forces of step " + std::to_string(step_) +
               " carry window dt = " + detail::real(r.header.dt) + " (must be > 0)");
      if (!finite)
        refuse("the fluid sent a non-finite force at node " +
               std::to_string(wire::first_non_finite(forces, 3 * std::size_t(layout_.node_count)) /
                              3) +
               " (step " + std::to_string(step_) + ")");
      dt = r.header.dt;
      window_time_ = time_;
      window_dt_ = dt;
      ++step_;
      time_ = time_ + dt;  // T^{n+1} = T^n + dt: the fluid computes the same sum, bit for bit
      state_sent_ = false;
      return true;
    }
    case MessageType::goodbye:
      peer_goodbye_ = true;
      return false;
    case MessageType::error:
      failed_ = true;
      throw RunError("the fluid stopped with an error: " +
                     wire::decode_text(r.payload, r.size, nullptr));
    default:
      refuse(std::string("unexpected ") + wire::to_string(r.type()) +
             " message from the fluid while waiting for the forces of step " +
             std::to_string(step_));
  }
  return false;
}

void StructureEndpoint::goodbye() {
  if (said_goodbye_ || failed_) return;
  detail::send_text(*channel_, MessageType::goodbye, wire::kProtocolVersion, step_, time_,
                    "finished");
  said_goodbye_ = true;
  channel_->closing();
  // Wait for the fluid's goodbye (it may still have a message in flight) so that neither side
  // closes while the other still writes. Its absence is no failure of ours: warn only.
  try {
    while (!peer_goodbye_) {
      Received r = channel_->receive(settings_.peer_timeout, "the fluid's goodbye");
      if (r.type() == MessageType::goodbye || r.type() == MessageType::error) peer_goodbye_ = true;
    }
  } catch (const RunError& e) {
    std::fprintf(stderr, "%s: warning: %s\n", solver_.c_str(), e.what());
  }
}

}  // namespace fsi::coupling
