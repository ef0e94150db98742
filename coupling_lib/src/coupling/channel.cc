#include "fsi/coupling/channel.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>
#include <zmq.hpp>

#include "fsi/error.hpp"
#include "fsi_interface/wire.hpp"

namespace fsi::coupling {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

const char* type_name(std::uint16_t t) {
  return wire::is_known_type(t) ? wire::to_string(static_cast<wire::MessageType>(t)) : "unknown";
}

// The inproc pipe between the solver thread and the I/O thread; one context per Channel, so the
// name cannot collide with another Channel in the same process.
constexpr const char* kPipe = "inproc://fsi-channel-pipe";

}  // namespace

struct Channel::Impl {
  ChannelOptions opt;
  zmq::context_t ctx{1};
  zmq::socket_t net;       // I/O thread only (after construction)
  zmq::socket_t io_end;    // I/O thread only
  zmq::socket_t solver_end;  // solver thread only
  std::thread io;
  std::mutex mutex;
  std::string fault;  // first fault the I/O thread found; guarded by mutex
  std::atomic<bool> closing{false}, peer_closed{false};
  ChannelStats stats;
  std::ofstream trace;

  void io_loop();
  std::string current_fault() {
    std::lock_guard<std::mutex> lock(mutex);
    return fault;
  }
  void trace_row(const char* dir, const wire::Header& h, const unsigned char* payload,
                 std::size_t n) {
    if (!trace.is_open()) return;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s,%s,%" PRIu64 ",%.17g,%.17g,%zu,%016" PRIx64 "\n", dir,
                  type_name(h.type), h.step, h.time, h.dt, n, wire::fnv1a(payload, n));
    trace << buf << std::flush;
  }
};

Channel::Channel(ChannelOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = std::move(options);
  m.net = zmq::socket_t(m.ctx, zmq::socket_type::pair);
  // Unsent messages (our goodbye) get a second to leave when we close; then we exit regardless.
  m.net.set(zmq::sockopt::linger, 1000);
  // A send that cannot complete within the peer timeout means the peer no longer reads.
  m.net.set(zmq::sockopt::sndtimeo, static_cast<int>(m.opt.peer_timeout * 1000));
  // Refuse absurd sizes before allocating them (a stray or hostile sender): 1 GiB is 22 M nodes.
  m.net.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(1) << 30);
  try {
    if (m.opt.bind)
      m.net.bind(m.opt.endpoint);
    else
      m.net.connect(m.opt.endpoint);
  } catch (const zmq::error_t& e) {
    throw RunError(m.opt.self + ": cannot " + (m.opt.bind ? "bind " : "connect to ") +
                   m.opt.endpoint + ": " + e.what());
  }
  m.io_end = zmq::socket_t(m.ctx, zmq::socket_type::pair);
  m.io_end.bind(kPipe);
  m.solver_end = zmq::socket_t(m.ctx, zmq::socket_type::pair);
  m.solver_end.connect(kPipe);
  if (!m.opt.trace_path.empty()) {
    m.trace.open(m.opt.trace_path);
    if (!m.trace) throw RunError("cannot write " + m.opt.trace_path);
    m.trace << "direction,type,step,time,dt,payload_bytes,payload_fnv1a\n";
  }
  m.io = std::thread([&m] { m.io_loop(); });
}

Channel::~Channel() {
  try {
    impl_->solver_end.send(zmq::message_t(), zmq::send_flags::none);  // empty: stop
  } catch (...) {
  }
  if (impl_->io.joinable()) impl_->io.join();
}

void Channel::Impl::io_loop() {
  const double start = now_s();
  double last_recv = start, last_sent = start;
  bool got_any = false, failed = false;
  std::uint64_t seq_out = 0, seq_in = 0;
  const long tick_ms = std::max(1L, std::min(100L, static_cast<long>(opt.heartbeat_interval * 250)));

  auto fail = [&](const std::string& why) {
    failed = true;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (fault.empty()) fault = why;
    }
    // Tell the peer why we stop, so that it reports the reason rather than a timeout.
    if (!closing.exchange(true)) {
      wire::Header h;
      h.type = static_cast<std::uint16_t>(wire::MessageType::error);
      h.version = opt.version;
      h.sequence = seq_out++;
      auto bytes = wire::encode_text(h, 0, opt.self + ": " + why);
      zmq::message_t msg(bytes.data(), bytes.size());
      try {
        (void)net.send(msg, zmq::send_flags::dontwait);
      } catch (...) {
      }
    }
    // Wake the solver thread: an empty message means "read the fault".
    try {
      (void)io_end.send(zmq::message_t(), zmq::send_flags::dontwait);
    } catch (...) {
    }
  };

  auto incoming = [&](zmq::message_t& msg, double t) {
    const auto* data = static_cast<const unsigned char*>(msg.data());
    wire::Header h;
    try {
      h = wire::decode_header(data, msg.size());
    } catch (const wire::FormatError& e) {
      fail("malformed message from " + opt.peer + ": " + e.what());
      return;
    }
    if (h.version != opt.version) {
      fail("protocol version mismatch: " + opt.self + " speaks version " +
           std::to_string(opt.version) + ", " + opt.peer + " speaks version " +
           std::to_string(h.version));
      return;
    }
    if (h.sequence != seq_in) {
      fail(std::string(h.sequence < seq_in ? "duplicated or replayed" : "lost") +
           " message from " + opt.peer + ": " + type_name(h.type) + " with sequence number " +
           std::to_string(h.sequence) + ", expected " + std::to_string(seq_in));
      return;
    }
    ++seq_in;
    got_any = true;
    last_recv = t;
    const auto type = static_cast<wire::MessageType>(h.type);
    if (type == wire::MessageType::heartbeat) return;
    if (type == wire::MessageType::goodbye || type == wire::MessageType::error) peer_closed = true;
    io_end.send(msg, zmq::send_flags::none);
  };

  zmq::pollitem_t items[] = {{net.handle(), 0, ZMQ_POLLIN, 0}, {io_end.handle(), 0, ZMQ_POLLIN, 0}};
  for (;;) {
    try {
      zmq::poll(items, 2, std::chrono::milliseconds(tick_ms));
      if (items[1].revents & ZMQ_POLLIN) {
        zmq::message_t msg;
        (void)io_end.recv(msg, zmq::recv_flags::none);
        if (msg.size() == 0) break;  // the Channel is being destroyed
        if (!failed && msg.size() >= wire::kHeaderBytes) {
          auto* data = static_cast<unsigned char*>(msg.data());
          const auto type = wire::detail::load<std::uint16_t>(data + 6);
          wire::detail::store<std::uint64_t>(data + 40, seq_out);
          if (!net.send(msg, zmq::send_flags::none)) {
            fail("could not send a " + std::string(type_name(type)) + " message to " + opt.peer +
                 " within coupling.peer_timeout = " + seconds(opt.peer_timeout) +
                 " (it does not read: dead or hung)");
          } else {
            ++seq_out;
            last_sent = now_s();
            if (type == static_cast<std::uint16_t>(wire::MessageType::goodbye) ||
                type == static_cast<std::uint16_t>(wire::MessageType::error))
              closing = true;
          }
        }
      }
      if (items[0].revents & ZMQ_POLLIN) {
        while (!failed) {
          zmq::message_t msg;
          if (!net.recv(msg, zmq::recv_flags::dontwait)) break;
          incoming(msg, now_s());
        }
      }
      if (failed) continue;
      const double t = now_s();
      if (!closing && t - last_sent >= opt.heartbeat_interval) {
        wire::Header h;
        h.type = static_cast<std::uint16_t>(wire::MessageType::heartbeat);
        h.version = opt.version;
        h.sequence = seq_out;
        auto bytes = wire::encode_empty(h);
        zmq::message_t msg(bytes.data(), bytes.size());
        // Not connected yet (a bound socket without peer): skip; the sequence stays unused.
        if (net.send(msg, zmq::send_flags::dontwait)) {
          ++seq_out;
          last_sent = t;
        }
      }
      if (!peer_closed) {
        if (got_any && t - last_recv > opt.peer_timeout)
          fail(opt.peer + " silent for " + seconds(t - last_recv) +
               " (coupling.peer_timeout = " + seconds(opt.peer_timeout) +
               "): it died, hangs or the connection broke");
        else if (!got_any && t - start > opt.connect_timeout)
          fail("no " + opt.peer + " at " + opt.endpoint + " within coupling.connect_timeout = " +
               seconds(opt.connect_timeout) + " (did it start? same endpoint?)");
      }
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      if (!failed) fail(std::string("ZeroMQ: ") + e.what());
    } catch (const std::exception& e) {
      if (!failed) fail(e.what());
    }
  }
}

void Channel::send(std::vector<unsigned char>&& message) {
  Impl& m = *impl_;
  std::string fault = m.current_fault();
  if (!fault.empty()) throw RunError(fault);
  wire::Header h = wire::decode_header(message.data(), message.size());
  m.trace_row("sent", h, message.data() + wire::kHeaderBytes, message.size() - wire::kHeaderBytes);
  ++m.stats.messages_sent;
  m.stats.bytes_sent += message.size();
  // Zero-copy: ZeroMQ frees the buffer when it is done with it.
  auto* heap = new std::vector<unsigned char>(std::move(message));
  zmq::message_t msg(
      heap->data(), heap->size(),
      [](void*, void* hint) { delete static_cast<std::vector<unsigned char>*>(hint); }, heap);
  try {
    m.solver_end.send(msg, zmq::send_flags::none);
  } catch (const zmq::error_t& e) {
    throw RunError(m.opt.self + ": cannot queue a message: " + e.what());
  }
}

Received Channel::receive(double timeout_s, const std::string& what) {
  Impl& m = *impl_;
  const double t0 = now_s();
  zmq::pollitem_t item{m.solver_end.handle(), 0, ZMQ_POLLIN, 0};
  for (;;) {
    const double left = timeout_s - (now_s() - t0);
    int rc = 0;
    if (left > 0) {
      try {
        rc = zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<long>(left * 1000) + 1));
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) throw RunError(m.opt.self + ": interrupted while waiting for " + what);
        throw RunError(std::string("ZeroMQ: ") + e.what());
      }
    }
    if (rc > 0) break;
    if (now_s() - t0 >= timeout_s) {
      m.stats.wait_s += now_s() - t0;
      throw RunError("timed out after " + seconds(timeout_s) + " waiting for " + what + " from " +
                     m.opt.peer);
    }
  }
  auto msg = std::make_shared<zmq::message_t>();
  (void)m.solver_end.recv(*msg, zmq::recv_flags::none);
  m.stats.wait_s += now_s() - t0;
  if (msg->size() == 0) throw RunError(m.current_fault());
  Received r;
  const auto* data = static_cast<const unsigned char*>(msg->data());
  r.header = wire::decode_header(data, msg->size());
  r.payload = data + wire::kHeaderBytes;
  r.size = msg->size() - wire::kHeaderBytes;
  r.hold = msg;
  m.trace_row("received", r.header, r.payload, r.size);
  ++m.stats.messages_received;
  m.stats.bytes_received += msg->size();
  return r;
}

void Channel::closing() { impl_->closing = true; }
void Channel::peer_closed() { impl_->peer_closed = true; }
const ChannelOptions& Channel::options() const { return impl_->opt; }
ChannelStats Channel::stats() const { return impl_->stats; }

}  // namespace fsi::coupling
