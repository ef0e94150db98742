#include "fsi/coupling/channel.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>
#include <zmq.hpp>

#include "fsi/error.hpp"
#include "fsi/stop_signal.hpp"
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

bool is_final(std::uint16_t type) {
  return type == static_cast<std::uint16_t>(wire::MessageType::goodbye) ||
         type == static_cast<std::uint16_t>(wire::MessageType::error);
}

// Binding an ipc:// endpoint replaces a socket file that another process is listening on (ZeroMQ
// unlinks it first), so a second fluid would silently take over the first one's structure; a
// tcp:// port refuses a second bind by itself. An exclusive flock on "<path>.lock", held for as
// long as the socket is bound, gives ipc:// the same refusal. The lock file is left in place:
// removing it while another process may be opening it would let two holders coexist. The
// kernel releases the lock when the process ends, however it ends.
class IpcBindLock {
 public:
  IpcBindLock() = default;
  IpcBindLock(const IpcBindLock&) = delete;
  IpcBindLock& operator=(const IpcBindLock&) = delete;
  ~IpcBindLock() {
    if (fd_ >= 0) close(fd_);
  }
  void acquire(const std::string& self, const std::string& endpoint) {
    if (endpoint.rfind("ipc://", 0) != 0 || endpoint == "ipc://*") return;
    const std::string path = endpoint.substr(6) + ".lock";
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw RunError(self + ": cannot bind " + endpoint + ": cannot create its lock file " + path +
                     ": " + std::strerror(errno));
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      close(fd_);
      fd_ = -1;
      throw RunError(self + ": cannot bind " + endpoint +
                     (err == EWOULDBLOCK ? ": another process is bound to it (it holds " + path +
                                               "); give each run its own endpoint"
                                         : ": cannot lock " + path + ": " + std::strerror(err)));
    }
  }

 private:
  int fd_ = -1;
};

}  // namespace

struct Channel::Impl {
  ChannelOptions opt;
  IpcBindLock bind_lock;  // first member, so it is released after the socket has closed
  zmq::context_t ctx{1};
  zmq::socket_t net;
  zmq::socket_t monitor;  // ZeroMQ's connection events of `net`
  std::thread watchdog;
  std::mutex sleep_mutex;  // the watchdog's sleep; `stop` is guarded by it
  std::condition_variable wake;
  bool stop = false;
  // Whether the solver thread is at the socket: inside send/receive, or back from one less than a
  // watchdog tick ago (steady-clock seconds). Read by the watchdog without the mutex, so that
  // it stays off a socket the solver thread is using (see watch()).
  std::atomic<bool> solver_inside{false};
  std::atomic<double> solver_left{0.0};

  // Everything below is guarded by `mutex`, held by whichever thread uses the socket.
  std::mutex mutex;
  std::deque<std::shared_ptr<zmq::message_t>> inbox;  // data messages read, not yet received
  std::string fault;                                  // the first fault found
  double start = now_s(), last_recv = 0, last_sent = 0, lost_at = -1;
  std::int64_t peer_fd = -1;  // the connection of our peer (first completed ZMTP handshake)
  std::int64_t last_fd = -1;  // the latest connection accepted or made
  bool got_any = false, closing = false, peer_closed = false;
  std::uint64_t seq_out = 0, seq_in = 0;
  ChannelStats stats;
  std::ofstream trace;
  double tick_s = 0.05;
  long tick_ms = 50;            // the watchdog's period
  bool stop_on_signal = false;  // Channel::stop_on_signal
  long wait_tick_ms = 20;       // the longest blocking recv in receive() between two housekeepings
  int rcvtimeo_ms = -1;         // ZMQ_RCVTIMEO now set on `net` (-1: ZeroMQ's default, blocking)

  void watch();
  void pump(double t);
  void keep_alive(double t);
  void watch_peer(double t);
  void incoming(std::shared_ptr<zmq::message_t> msg, double t);
  void connection_events(double t);
  void fail(const std::string& why);
  bool send_now(zmq::message_t& msg, bool wait);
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
  m.tick_ms = std::max(1L, std::min(100L, static_cast<long>(m.opt.heartbeat_interval * 250)));
  m.wait_tick_ms = std::min(m.tick_ms, 20L);
  m.tick_s = 1e-3 * static_cast<double>(m.tick_ms);
  m.last_recv = m.last_sent = m.start;
  m.solver_left = m.start;
  m.net = zmq::socket_t(m.ctx, zmq::socket_type::pair);
  // Unsent messages (our goodbye) get a second to leave when we close; then we exit regardless.
  m.net.set(zmq::sockopt::linger, 1000);
  // A send that cannot complete within the peer timeout means the peer no longer reads.
  m.net.set(zmq::sockopt::sndtimeo, static_cast<int>(m.opt.peer_timeout * 1000));
  // Refuse absurd sizes before allocating them (a stray or hostile sender): 1 GiB is 22 M nodes.
  m.net.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(1) << 30);
  // Connection events: a peer that exits or crashes closes its connection, which we see at once
  // rather than after peer_timeout of silence.
  if (zmq_socket_monitor(m.net.handle(), "inproc://fsi-channel-monitor",
                         ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_CONNECTED | ZMQ_EVENT_HANDSHAKE_SUCCEEDED |
                             ZMQ_EVENT_DISCONNECTED) != 0)
    throw RunError(m.opt.self + ": cannot monitor the ZeroMQ socket");
  m.monitor = zmq::socket_t(m.ctx, zmq::socket_type::pair);
  m.monitor.connect("inproc://fsi-channel-monitor");
  if (m.opt.bind) m.bind_lock.acquire(m.opt.self, m.opt.endpoint);
  try {
    if (m.opt.bind)
      m.net.bind(m.opt.endpoint);
    else
      m.net.connect(m.opt.endpoint);
  } catch (const zmq::error_t& e) {
    throw RunError(m.opt.self + ": cannot " + (m.opt.bind ? "bind " : "connect to ") +
                   m.opt.endpoint + ": " + e.what());
  }
  if (!m.opt.trace_path.empty()) {
    m.trace.open(m.opt.trace_path);
    if (!m.trace) throw RunError("cannot write " + m.opt.trace_path);
    m.trace << "direction,type,step,time,dt,payload_bytes,payload_fnv1a\n";
  }
  // The watchdog takes no stop signal (Ctrl-C, SIGTERM, SIGHUP): they reach the solver's own
  // thread, whose blocking receive then ends at once with "interrupted while waiting for ..."
  // (EINTR) instead of waiting out its timeout while the signal landed here. The new thread
  // inherits the mask in force when it is made.
  sigset_t stop, old;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop, &old);
  m.watchdog = std::thread([&m] { m.watch(); });
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
}

void Channel::stop_on_signal(bool on) { impl_->stop_on_signal = on; }

Channel::~Channel() {
  {
    std::lock_guard<std::mutex> lock(impl_->sleep_mutex);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  if (impl_->watchdog.joinable()) impl_->watchdog.join();
  // A peer whose connection has closed reads nothing more: what is still queued for it (our
  // error message) need not hold our exit (and our one-line error) for the linger second.
  if (impl_->lost_at >= 0) impl_->net.set(zmq::sockopt::linger, 0);
}

// The watchdog: while the solver thread is away (computing), keep the connection's side of the
// protocol going. While the solver thread is at the socket it needs no help: receive() does the
// housekeeping of a wait itself, each message it sends or gets keeps the peer informed. The
// watchdog then leaves the mutex alone: taking it (a ZeroMQ read of the monitor and the socket,
// a dozen system calls) right as the solver comes back from receive() made one exchange per tick
// wait for it and cost futex wake-ups on the hot path.
void Channel::Impl::watch() {
  std::unique_lock<std::mutex> sleep(sleep_mutex);
  while (!stop) {
    wake.wait_for(sleep, std::chrono::milliseconds(tick_ms));
    if (stop) break;
    if (solver_inside.load(std::memory_order_acquire)) continue;
    const double t = now_s();
    if (t - solver_left.load(std::memory_order_acquire) < tick_s) continue;
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.watchdog_runs;
    try {
      pump(t);
    } catch (const std::exception& e) {
      fail(std::string("ZeroMQ: ") + e.what());
    }
  }
}

// Marks the solver thread at the socket for the watchdog, for the scope of one send or receive.
class Channel::SolverAtSocket {
 public:
  explicit SolverAtSocket(Impl& m) : m_(m) {
    m_.solver_inside.store(true, std::memory_order_release);
  }
  ~SolverAtSocket() {
    m_.solver_left.store(left_ >= 0 ? left_ : now_s(), std::memory_order_release);
    m_.solver_inside.store(false, std::memory_order_release);
  }
  SolverAtSocket(const SolverAtSocket&) = delete;
  SolverAtSocket& operator=(const SolverAtSocket&) = delete;
  /// The call read the clock on its way out already: the time it leaves (saves a clock read,
  /// 70 ns on a virtual machine; an exchange now makes 6 instead of 12).
  void leaving(double t) { left_ = t; }

 private:
  Impl& m_;
  double left_ = -1;
};

// Sends with the sequence number stamped in; `wait`: block up to the send timeout (data), else
// give up at once (heartbeats on a socket that has no peer yet).
bool Channel::Impl::send_now(zmq::message_t& msg, bool wait) {
  auto* data = static_cast<unsigned char*>(msg.data());
  wire::detail::store<std::uint64_t>(data + 40, seq_out);
  const bool final = is_final(wire::detail::load<std::uint16_t>(data + 6));  // msg empties on send
  for (;;) {
    try {
      if (!net.send(msg, wait ? zmq::send_flags::none : zmq::send_flags::dontwait)) return false;
      break;
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
    }
  }
  ++seq_out;
  last_sent = now_s();
  if (final) closing = true;
  return true;
}

void Channel::Impl::fail(const std::string& why) {
  if (!fault.empty()) return;
  fault = why;
  // Tell the peer why we stop, so that it reports the reason rather than a timeout.
  if (!closing) {
    wire::Header h;
    h.type = static_cast<std::uint16_t>(wire::MessageType::error);
    h.version = opt.version;
    auto bytes = wire::encode_text(h, 0, opt.self + ": " + why);
    zmq::message_t msg(bytes.data(), bytes.size());
    try {
      send_now(msg, false);
    } catch (...) {
    }
    closing = true;
  }
}

void Channel::Impl::incoming(std::shared_ptr<zmq::message_t> msg, double t) {
  const auto* data = static_cast<const unsigned char*>(msg->data());
  wire::Header h;
  try {
    h = wire::decode_header(data, msg->size());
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
    fail(std::string(h.sequence < seq_in ? "duplicated or replayed" : "lost") + " message from " +
         opt.peer + ": " + type_name(h.type) + " with sequence number " +
         std::to_string(h.sequence) + ", expected " + std::to_string(seq_in));
    return;
  }
  ++seq_in;
  got_any = true;
  last_recv = t;
  if (h.type == static_cast<std::uint16_t>(wire::MessageType::heartbeat)) return;
  if (is_final(h.type)) peer_closed = true;
  inbox.push_back(std::move(msg));
}

// ZeroMQ monitor events: two frames, (u16 event, u32 value = fd) and the address.
void Channel::Impl::connection_events(double t) {
  for (;;) {
    zmq::message_t ev, addr;
    if (!monitor.recv(ev, zmq::recv_flags::dontwait)) return;
    if (ev.more()) (void)monitor.recv(addr, zmq::recv_flags::none);
    if (ev.size() < 6) continue;
    const auto* d = static_cast<const unsigned char*>(ev.data());
    std::uint16_t event;
    std::uint32_t fd;
    std::memcpy(&event, d, 2);  // host order: the monitor is in-process
    std::memcpy(&fd, d + 2, 4);
    // A connection's events come in order: accepted/connected (fd), handshake succeeded (no
    // fd), ..., disconnected (fd). Our peer is the first connection whose handshake succeeded.
    if (event == ZMQ_EVENT_ACCEPTED || event == ZMQ_EVENT_CONNECTED) last_fd = fd;
    if (event == ZMQ_EVENT_HANDSHAKE_SUCCEEDED && peer_fd < 0) peer_fd = last_fd;
    // A stranger's connection that PAIR turns away closes too: only our peer's counts.
    if (event == ZMQ_EVENT_DISCONNECTED && fd == peer_fd && lost_at < 0) lost_at = t;
  }
}

// Reads what has arrived, sends a heartbeat when one is due, checks the peer's silence.
void Channel::Impl::pump(double t) {
  connection_events(t);
  while (fault.empty()) {
    auto msg = std::make_shared<zmq::message_t>();
    zmq::recv_result_t r;
    try {
      r = net.recv(*msg, zmq::recv_flags::dontwait);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw;
    }
    if (!r) break;
    incoming(std::move(msg), t);
  }
  if (!fault.empty()) return;
  keep_alive(t);
  watch_peer(t);
}

// A heartbeat when we have sent nothing for heartbeat_interval. Costs one clock comparison when
// none is due, so the receive hot path calls it after every message.
void Channel::Impl::keep_alive(double t) {
  if (closing || t - last_sent < opt.heartbeat_interval) return;
  wire::Header h;
  h.type = static_cast<std::uint16_t>(wire::MessageType::heartbeat);
  h.version = opt.version;
  auto bytes = wire::encode_empty(h);
  zmq::message_t msg(bytes.data(), bytes.size());
  send_now(msg, false);  // no peer connected yet: skipped, the sequence number stays unused
}

// The peer's closed connection, silence or absence, as found by the last connection_events().
void Channel::Impl::watch_peer(double t) {
  if (peer_closed) return;
  // 0.1 s of grace after the connection closed: a goodbye sent just before it is read first.
  if (lost_at >= 0 && t - lost_at > 0.1)
    fail("connection to " + opt.peer + " closed without a goodbye: it exited or crashed");
  else if (got_any && t - last_recv > opt.peer_timeout)
    fail(opt.peer + " silent for " + seconds(t - last_recv) + " (coupling.peer_timeout = " +
         seconds(opt.peer_timeout) + "): it died, hangs or the connection broke");
  else if (!got_any && t - start > opt.connect_timeout)
    fail("no " + opt.peer + " at " + opt.endpoint + " within coupling.connect_timeout = " +
         seconds(opt.connect_timeout) + " (did it start? same endpoint?)");
}

void Channel::send(std::vector<unsigned char>&& message) {
  const std::size_t n = message.size();
  send(n, [&](unsigned char* dst) { std::memcpy(dst, message.data(), n); });
}

void Channel::send(std::size_t bytes, const std::function<void(unsigned char*)>& encode) {
  send_checked(bytes, [&](unsigned char* dst) {
    encode(dst);
    return true;
  });
}

bool Channel::send_checked(std::size_t bytes, const std::function<bool(unsigned char*)>& encode) {
  Impl& m = *impl_;
  SolverAtSocket at(m);
  std::lock_guard<std::mutex> lock(m.mutex);
  if (!m.fault.empty()) throw RunError(m.fault);
  zmq::message_t msg(bytes);
  auto* data = static_cast<unsigned char*>(msg.data());
  if (!encode(data)) return false;  // refused by the encoder: nothing leaves, no sequence used
  const wire::Header h = wire::decode_header(data, bytes);
  m.trace_row("sent", h, data + wire::kHeaderBytes, bytes - wire::kHeaderBytes);
  ++m.stats.messages_sent;
  m.stats.bytes_sent += bytes;
  try {
    // Not one blocking send: a PAIR socket whose peer has gone takes no message, and waiting the
    // whole peer_timeout would hide what the monitor already knows (PROTOCOL.md: a peer that
    // exits is reported within about 0.1 s, also while we are sending to it).
    double t0 = -1;  // when the first try found the pipe full (read only then)
    bool sent = false;
    zmq::pollitem_t mon[] = {{m.monitor.handle(), 0, ZMQ_POLLIN, 0}};
    while (!(sent = m.send_now(msg, false))) {
      const double t = now_s();
      if (t0 < 0) t0 = t;
      m.connection_events(t);
      if (m.lost_at >= 0 && !m.peer_closed) {
        m.fail("connection to " + m.opt.peer + " closed without a goodbye: it exited or crashed");
        break;
      }
      if (t - t0 > m.opt.peer_timeout) break;
      zmq::poll(mon, 1, std::chrono::milliseconds(2));
    }
    if (sent) at.leaving(m.last_sent);
    if (!sent && m.fault.empty())
      m.fail("could not send a " + std::string(type_name(h.type)) + " message to " + m.opt.peer +
             " within coupling.peer_timeout = " + seconds(m.opt.peer_timeout) +
             " (it does not read: dead or hung)");
  } catch (const zmq::error_t& e) {
    m.fail(std::string("ZeroMQ: ") + e.what());
  }
  if (!m.fault.empty()) throw RunError(m.fault);
  return true;
}

// The hot path. The solver thread blocks in a recv on the data socket itself (ZeroMQ's own wait,
// what a bare ZeroMQ program does): no poll set, no monitor read, no drain loop per message, each
// of which costs system calls (ZeroMQ checks its command mailbox with poll() and getpid() on every
// non-blocking call that finds nothing). The recv gives up after at most kWaitTickMs; only then
// is the full housekeeping of a wait done (connection events, heartbeat due, the peer's silence),
// so a closed connection or a silent peer is still found within that tick of its happening.
Received Channel::receive(double timeout_s, const std::string& what) {
  return receive(timeout_s, [&what] { return what; });
}

Received Channel::receive(double timeout_s, const std::function<std::string()>& what) {
  Impl& m = *impl_;
  SolverAtSocket at(m);
  std::lock_guard<std::mutex> lock(m.mutex);
  const double t0 = now_s();
  double t = t0;  // the latest clock reading: after each recv (the hot path reads it twice)
  auto stop = [&](const std::string& why) {
    m.stats.wait_s += now_s() - t0;
    throw RunError(why);
  };
  for (;;) {
    if (!m.inbox.empty()) break;
    if (!m.fault.empty()) stop(m.fault);
    if (m.stop_on_signal && fsi::stop_signal())
      stop(m.opt.self + ": interrupted while waiting for " + what());
    const double left = timeout_s - (t - t0);
    if (left <= 0)
      stop("timed out after " + seconds(timeout_s) + " waiting for " + what() + " from " +
           m.opt.peer);
    try {
      // A lost connection: wake often until its grace (pump) has passed.
      const long tick = m.lost_at >= 0 ? std::min(m.wait_tick_ms, 20L) : m.wait_tick_ms;
      const int ms = static_cast<int>(std::min(tick, static_cast<long>(left * 1000) + 1));
      if (ms != m.rcvtimeo_ms) {
        m.net.set(zmq::sockopt::rcvtimeo, ms);  // an option write, no system call
        m.rcvtimeo_ms = ms;
      }
      auto msg = std::make_shared<zmq::message_t>();
      const zmq::recv_result_t r = m.net.recv(*msg, zmq::recv_flags::none);
      t = now_s();
      if (r) {
        m.incoming(std::move(msg), t);  // checks framing, version, sequence; queues data
        if (m.fault.empty()) m.keep_alive(t);
      } else {
        m.pump(t);  // nothing for a tick: the wait's full housekeeping
      }
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) stop(m.opt.self + ": interrupted while waiting for " + what());
      m.fail(std::string("ZeroMQ: ") + e.what());
    }
  }
  m.stats.wait_s += t - t0;
  at.leaving(t);
  std::shared_ptr<zmq::message_t> msg = std::move(m.inbox.front());
  m.inbox.pop_front();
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

void Channel::closing() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->closing = true;
}
void Channel::peer_closed() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->peer_closed = true;
}
const ChannelOptions& Channel::options() const { return impl_->opt; }
ChannelStats Channel::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace fsi::coupling
