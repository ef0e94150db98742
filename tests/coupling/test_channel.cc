// The coupling endpoints in one process, two threads (or one endpoint against a bare ZeroMQ
// socket playing the peer), over real ZeroMQ on ipc://: what the hot path of an exchange must
// keep doing now that the waiting solver thread blocks in ZeroMQ's recv itself (issue 5):
// arrays bit for bit, NaN refused on both sides with the node named, heartbeats sent while
// blocked, a silent or vanished peer reported within its timeout.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "fsi/coupling/fluid_endpoint.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi/error.hpp"
#include "fsi_interface/wire.hpp"

namespace {

using fsi::RunError;
using namespace fsi::coupling;
namespace wire = fsi::wire;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Settings settings(const std::string& tag) {
  Settings s;
  s.endpoint = "ipc:///tmp/fsi-test-channel-" + std::to_string(getpid()) + "-" + tag + ".ipc";
  s.end_time = 1.0;
  s.heartbeat_interval = 0.05;
  s.peer_timeout = 0.5;
  s.connect_timeout = 5.0;
  s.step_timeout = 20.0;
  return s;
}

InterfaceLayout layout(std::uint32_t cells) {
  InterfaceLayout l;
  l.node_count = 8 * cells;
  for (std::uint32_t i = 0; i < 8 * cells; ++i) l.cells.push_back(i);
  return l;
}

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// What a thread threw, for the main thread to look at.
struct Outcome {
  bool threw = false;
  std::string what;
  double at = 0;
};
template <class F>
void record(Outcome& o, F&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    o.threw = true;
    o.what = e.what();
  }
  o.at = now_s();
}

// A fluid side that answers every state with constant forces until the structure ends the run;
// with `stats` it says goodbye and reports its channel's counters.
std::thread echo_fluid(const Settings& s, std::size_t n3, Outcome& o,
                       ChannelStats* stats = nullptr) {
  return std::thread([&s, n3, &o, stats] {
    record(o, [&] {
      FluidEndpoint f(s, "test_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v, forces(n3, 1.0);
      while (f.receive_state(x, v)) f.send_forces(1e-3, forces, 1);
      if (stats) {
        f.goodbye();
        *stats = f.stats();
      }
    });
  });
}

// ---- a bare ZeroMQ socket playing one side of the protocol ----

struct RawPeer {
  zmq::context_t ctx{1};
  zmq::socket_t sock{ctx, zmq::socket_type::pair};
  std::uint64_t seq = 0;
  explicit RawPeer(const std::string& ep, bool bind) {
    sock.set(zmq::sockopt::linger, 0);
    sock.set(zmq::sockopt::rcvtimeo, 5000);
    if (bind)
      sock.bind(ep);
    else
      sock.connect(ep);
  }
  void send(std::vector<unsigned char> m) {
    wire::detail::store<std::uint64_t>(m.data() + 40, seq++);
    sock.send(zmq::buffer(m), zmq::send_flags::none);
  }
  // The next message that is not a heartbeat; its type must be `type`.
  std::vector<unsigned char> expect(wire::MessageType type) {
    for (;;) {
      zmq::message_t m;
      if (!sock.recv(m)) throw std::runtime_error("raw peer: nothing received");
      const auto* d = static_cast<const unsigned char*>(m.data());
      const wire::Header h = wire::decode_header(d, m.size());
      if (h.type == static_cast<std::uint16_t>(wire::MessageType::heartbeat)) continue;
      if (h.type != static_cast<std::uint16_t>(type))
        throw std::runtime_error(std::string("raw peer: got a ") +
                                 wire::to_string(static_cast<wire::MessageType>(h.type)));
      return std::vector<unsigned char>(d, d + m.size());
    }
  }
};

wire::Handshake handshake_of(const Settings& s, const InterfaceLayout& l, bool with_cells) {
  wire::Handshake hs;
  hs.node_count = l.node_count;
  hs.cell_count = l.cell_count();
  hs.exchange_every = 1;
  hs.case_hash = s.case_hash;
  hs.layout_hash = l.hash();
  hs.end_time = s.end_time;
  hs.solver = "raw_peer";
  if (with_cells) hs.cells = l.cells;
  return hs;
}

std::vector<unsigned char> header_only(wire::MessageType t) {
  wire::Header h;
  h.type = static_cast<std::uint16_t>(t);
  return wire::encode_empty(h);
}

// A raw fluid that binds, answers the hello with a welcome and waits for the state of step 0.
void raw_fluid_handshake(RawPeer& f, const Settings& s, const InterfaceLayout& l) {
  f.expect(wire::MessageType::hello);
  wire::Header h = wire::decode_header(header_only(wire::MessageType::welcome).data(), 48);
  f.send(wire::encode_handshake(h, handshake_of(s, l, false), false));
  f.expect(wire::MessageType::state);
}

// ---- the tests ----

TEST(ChannelExchange, ArraysArriveBitForBitBothWays) {
  const Settings s = settings("bits");
  const InterfaceLayout l = layout(50);
  const std::size_t n3 = 3 * std::size_t(l.node_count);
  const int steps = 20;
  auto values = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<double> a(n3);
    for (double& e : a) {
      std::uint64_t b;
      do b = rng();
      while ((b & 0x7FF0000000000000ull) == 0x7FF0000000000000ull);  // any finite bit pattern
      std::memcpy(&e, &b, 8);
    }
    a[0] = -0.0;
    a[1] = 4.9e-324;
    a[2] = std::numeric_limits<double>::max();
    return a;
  };
  Outcome fo;
  int mismatches = 0;
  std::thread fluid([&] {
    record(fo, [&] {
      FluidEndpoint f(s, "test_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v;
      while (f.receive_state(x, v)) {
        const std::uint64_t k = f.step();
        if (std::memcmp(x.data(), values(3 * k).data(), 8 * n3)) ++mismatches;
        if (std::memcmp(v.data(), values(3 * k + 1).data(), 8 * n3)) ++mismatches;
        f.send_forces(1e-3, values(3 * k + 2), 1);
      }
      f.goodbye();
    });
  });
  Outcome so;
  int force_mismatches = 0;
  record(so, [&] {
    StructureEndpoint st(s, "test_structure", 0.0);
    st.handshake(l);
    std::vector<double> f;
    double dt = 0;
    for (int k = 0; k < steps; ++k) {
      st.send_state(values(3 * k), values(3 * k + 1));
      ASSERT_TRUE(st.receive_forces(f, dt));
      if (std::memcmp(f.data(), values(3 * k + 2).data(), 8 * n3)) ++force_mismatches;
      EXPECT_EQ(dt, 1e-3);
    }
    st.goodbye();
  });
  fluid.join();
  EXPECT_FALSE(so.threw) << so.what;
  EXPECT_FALSE(fo.threw) << fo.what;
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(force_mismatches, 0);
}

TEST(ChannelNaN, ANaNStateIsRefusedBeforeItLeavesAndThePeerIsTold) {
  const Settings s = settings("nanstate");
  const InterfaceLayout l = layout(4);
  const std::size_t n3 = 3 * std::size_t(l.node_count);
  Outcome fo;
  std::thread fluid = echo_fluid(s, n3, fo);
  Outcome so;
  record(so, [&] {
    StructureEndpoint st(s, "test_structure", 0.0);
    st.handshake(l);
    std::vector<double> x(n3, 0.5), v(n3, 0.0), f;
    double dt;
    st.send_state(x, v);
    st.receive_forces(f, dt);
    v[3 * 17 + 2] = std::numeric_limits<double>::infinity();  // node 17, last component
    st.send_state(x, v);
  });
  fluid.join();
  EXPECT_TRUE(so.threw);
  EXPECT_EQ(so.what, "non-finite position or velocity at interface node 17 at step 1");
  EXPECT_TRUE(fo.threw);
  EXPECT_TRUE(contains(fo.what,
                       "the structure stopped with an error: structure (test_structure): "
                       "non-finite position or velocity at interface node 17 at step 1"))
      << fo.what;
}

TEST(ChannelNaN, ANaNForceIsRefusedBeforeItLeaves) {
  const Settings s = settings("nanforce");
  const InterfaceLayout l = layout(4);
  const std::size_t n3 = 3 * std::size_t(l.node_count);
  Outcome fo;
  std::thread fluid([&] {
    record(fo, [&] {
      FluidEndpoint f(s, "test_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v, forces(n3, 1.0);
      forces[3 * 30] = std::nan("");
      f.receive_state(x, v);
      f.send_forces(1e-3, forces, 1);
    });
  });
  Outcome so;
  record(so, [&] {
    StructureEndpoint st(s, "test_structure", 0.0);
    st.handshake(l);
    std::vector<double> x(n3, 0.5), v(n3, 0.0), f;
    double dt;
    st.send_state(x, v);
    st.receive_forces(f, dt);
  });
  fluid.join();
  EXPECT_EQ(fo.what, "non-finite force at interface node 30 at step 0");
  EXPECT_TRUE(contains(so.what,
                       "the fluid stopped with an error: fluid (test_fluid): "
                       "non-finite force at interface node 30 at step 0"))
      << so.what;
}

// A peer that does not use our encoder: the receiving side's fused check catches it.
TEST(ChannelNaN, ANaNStateOnTheWireIsRefusedByTheFluid) {
  const Settings s = settings("wirestate");
  const InterfaceLayout l = layout(2);
  const std::uint32_t n = l.node_count;
  Outcome fo;
  std::thread fluid([&] {
    record(fo, [&] {
      FluidEndpoint f(s, "test_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v;
      f.receive_state(x, v);
    });
  });
  {
    RawPeer st(s.endpoint, false);
    wire::Header h;
    h.type = static_cast<std::uint16_t>(wire::MessageType::hello);
    st.send(wire::encode_handshake(h, handshake_of(s, l, true), true));
    st.expect(wire::MessageType::welcome);
    std::vector<double> x(3 * n, 1.0), v(3 * n, 0.0);
    x[3 * 5 + 1] = -std::numeric_limits<double>::infinity();
    std::vector<unsigned char> m(wire::state_message_bytes(n));
    h.type = static_cast<std::uint16_t>(wire::MessageType::state);
    wire::encode_state(m.data(), h, x.data(), v.data(), n);
    st.send(m);
    fluid.join();
  }
  EXPECT_EQ(fo.what, "the structure sent a non-finite position or velocity at node 5 (step 0)");
}

TEST(ChannelNaN, ANaNForceOnTheWireIsRefusedByTheStructure) {
  const Settings s = settings("wireforce");
  const InterfaceLayout l = layout(2);
  const std::uint32_t n = l.node_count;
  RawPeer fl(s.endpoint, true);
  Outcome so;
  std::thread structure([&] {
    record(so, [&] {
      StructureEndpoint st(s, "test_structure", 0.0);
      st.handshake(l);
      std::vector<double> x(3 * n, 0.5), v(3 * n, 0.0), f;
      double dt;
      st.send_state(x, v);
      st.receive_forces(f, dt);
    });
  });
  raw_fluid_handshake(fl, s, l);
  std::vector<double> f(3 * n, 2.0);
  f[3 * n - 1] = std::nan("");  // node n-1, the very last value of the message
  std::vector<unsigned char> m(wire::forces_message_bytes(n));
  wire::Header h;
  h.type = static_cast<std::uint16_t>(wire::MessageType::forces);
  h.dt = 1e-3;
  wire::encode_forces(m.data(), h, f.data(), n, 1);
  fl.send(m);
  structure.join();
  EXPECT_EQ(so.what,
            "the fluid sent a non-finite force at node " + std::to_string(n - 1) + " (step 0)");
}

// The structure waits in receive_forces (blocked in ZeroMQ's recv) for 3 peer timeouts while the
// fluid "computes": the fluid's watchdog keeps the fluid alive to the structure, and the waiting
// structure must send its own heartbeats from inside receive(), or the fluid's watchdog would
// report it silent.
TEST(ChannelLiveness, ABlockedReceiveKeepsSendingHeartbeats) {
  Settings s = settings("heartbeat");
  s.peer_timeout = 1.0;  // 10 heartbeat intervals: a loaded machine's hiccup is no silence
  s.heartbeat_interval = 0.1;
  const InterfaceLayout l = layout(2);
  const std::size_t n3 = 3 * std::size_t(l.node_count);
  Outcome fo;
  std::thread fluid([&] {
    record(fo, [&] {
      FluidEndpoint f(s, "test_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v, forces(n3, 1.0);
      int k = 0;
      while (f.receive_state(x, v)) {
        if (k++ == 1)
          std::this_thread::sleep_for(std::chrono::duration<double>(3 * s.peer_timeout));
        f.send_forces(1e-3, forces, 1);
      }
      f.goodbye();
    });
  });
  Outcome so;
  ChannelStats stats;
  record(so, [&] {
    StructureEndpoint st(s, "test_structure", 0.0);
    st.handshake(l);
    std::vector<double> x(n3, 0.5), v(n3, 0.0), f;
    double dt;
    for (int k = 0; k < 4; ++k) {
      st.send_state(x, v);
      ASSERT_TRUE(st.receive_forces(f, dt));
    }
    st.goodbye();
    stats = st.stats();
  });
  fluid.join();
  EXPECT_FALSE(so.threw) << so.what;
  EXPECT_FALSE(fo.threw) << fo.what;
  EXPECT_EQ(stats.messages_sent, 6u);  // hello, 4 states, goodbye (heartbeats are not counted)
  EXPECT_GT(stats.wait_s, 3 * s.peer_timeout * 0.9);  // it did wait that long
}

// The watchdog thread is for a solver that is away (computing): while the solver thread exchanges
// back to back, it must stay off the socket and its mutex (taking it as receive() returns delayed
// that exchange and cost futex wake-ups, once per tick), yet step in as soon as the solver
// computes for longer than a tick, with heartbeats that keep the waiting peer from calling it
// silent.
TEST(ChannelLiveness, TheWatchdogStaysOffASocketInUseAndStepsInWhenTheSolverIsAway) {
  Settings s = settings("watchdog");
  s.heartbeat_interval = 0.04;  // watchdog tick: 10 ms
  s.peer_timeout = 0.5;
  const double tick = 0.01, busy = 0.6, away = 1.0;  // away: twice the peer's patience
  const InterfaceLayout l = layout(50);
  const std::size_t n3 = 3 * std::size_t(l.node_count);
  Outcome fo;
  ChannelStats fluid_stats;
  std::thread fluid = echo_fluid(s, n3, fo, &fluid_stats);
  Outcome so;
  ChannelStats fast, after;
  int exchanges = 0;
  double busy_s = 0;
  record(so, [&] {
    StructureEndpoint st(s, "test_structure", 0.0);
    st.handshake(l);
    std::vector<double> x(n3, 0.5), v(n3, 0.0), f;
    double dt;
    const double t0 = now_s();
    while (now_s() - t0 < busy) {  // back to back: the solver thread is always at the socket
      st.send_state(x, v);
      ASSERT_TRUE(st.receive_forces(f, dt));
      ++exchanges;
    }
    busy_s = now_s() - t0;
    fast = st.stats();
    std::this_thread::sleep_for(std::chrono::duration<double>(away));  // computing
    st.send_state(x, v);
    ASSERT_TRUE(st.receive_forces(f, dt));
    after = st.stats();
    st.goodbye();
  });
  fluid.join();
  ASSERT_FALSE(so.threw) << so.what;  // the fluid waited `away` > its peer_timeout: heartbeats
  ASSERT_FALSE(fo.threw) << fo.what;
  const double ticks = busy_s / tick;
  EXPECT_GT(exchanges, 20);
  // Pumping once per tick, as before, gives about `ticks`; a hiccup of the machine a few.
  EXPECT_LT(static_cast<double>(fast.watchdog_runs), ticks / 4)
      << fast.watchdog_runs << " watchdog runs during " << exchanges << " exchanges";
  EXPECT_GT(after.watchdog_runs - fast.watchdog_runs, 5u) << "the watchdog idled while away";
  // The fluid sat in receive_state throughout (also while the structure was away).
  EXPECT_LT(static_cast<double>(fluid_stats.watchdog_runs), (busy_s + away) / tick / 4);
}

// A fluid whose solver loop is stuck after taking the state while its watchdog keeps sending
// heartbeats: the structure gives up after step_timeout, naming what it waited for (the text is
// made only then, not on every receive).
TEST(ChannelLiveness, AStuckPeerIsReportedAfterTheStepTimeoutNamingTheStep) {
  Settings s = settings("stuck");
  s.heartbeat_interval = 0.05;
  s.peer_timeout = 2.0;  // the heartbeats keep it alive: the step timeout must be what fires
  s.step_timeout = 0.5;
  const InterfaceLayout l = layout(2);
  const std::size_t n3 = 3 * std::size_t(l.node_count);
  std::thread fluid([&] {
    try {
      FluidEndpoint f(s, "test_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v, forces(n3, 1.0);
      f.receive_state(x, v);
      f.send_forces(1e-3, forces, 1);
      f.receive_state(x, v);
      std::this_thread::sleep_for(std::chrono::duration<double>(3 * s.step_timeout));
      f.receive_state(x, v);  // the structure's error
    } catch (const std::exception&) {
    }
  });
  Outcome so;
  double t0 = 0;
  record(so, [&] {
    StructureEndpoint st(s, "test_structure", 0.0);
    st.handshake(l);
    std::vector<double> x(n3, 0.5), v(n3, 0.0), f;
    double dt;
    st.send_state(x, v);
    ASSERT_TRUE(st.receive_forces(f, dt));
    st.send_state(x, v);
    t0 = now_s();
    st.receive_forces(f, dt);
  });
  fluid.join();
  EXPECT_TRUE(so.threw);
  EXPECT_TRUE(contains(so.what,
                       "timed out after 0.5 s waiting for the forces of step 1 "
                       "(coupling.step_timeout) from fluid"))
      << so.what;
  EXPECT_GT(so.at - t0, 0.9 * s.step_timeout);
  EXPECT_LT(so.at - t0, s.peer_timeout);
}

// A fluid that handshakes, takes the state and then says nothing, not even heartbeats: the
// structure, blocked in receive_forces, reports it silent within peer_timeout (plus a tick).
TEST(ChannelLiveness, ASilentPeerIsReportedWithinItsTimeout) {
  const Settings s = settings("silent");
  const InterfaceLayout l = layout(2);
  RawPeer fl(s.endpoint, true);
  Outcome so;
  double t0 = 0;
  std::thread structure([&] {
    record(so, [&] {
      StructureEndpoint st(s, "test_structure", 0.0);
      st.handshake(l);
      std::vector<double> x(3 * std::size_t(l.node_count), 0.5), v(x.size(), 0.0), f;
      double dt;
      st.send_state(x, v);
      t0 = now_s();
      st.receive_forces(f, dt);
    });
  });
  raw_fluid_handshake(fl, s, l);
  structure.join();
  EXPECT_TRUE(contains(so.what, "fluid silent for")) << so.what;
  EXPECT_LT(so.at - t0, s.peer_timeout + 0.5);
}

// A fluid whose connection closes (its process ended without a goodbye) while the structure is
// blocked in receive_forces: reported at once, not after the silence of peer_timeout.
TEST(ChannelLiveness, AVanishedPeerIsReportedAtOnce) {
  Settings s = settings("vanished");
  s.peer_timeout = 5.0;  // the closed connection must give it away long before this
  s.heartbeat_interval = 0.5;
  const InterfaceLayout l = layout(2);
  auto fl = std::make_unique<RawPeer>(s.endpoint, true);
  Outcome so;
  std::thread structure([&] {
    record(so, [&] {
      StructureEndpoint st(s, "test_structure", 0.0);
      st.handshake(l);
      std::vector<double> x(3 * std::size_t(l.node_count), 0.5), v(x.size(), 0.0), f;
      double dt;
      st.send_state(x, v);
      st.receive_forces(f, dt);
    });
  });
  raw_fluid_handshake(*fl, s, l);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double t0 = now_s();
  fl.reset();  // closes the socket and its connection
  structure.join();
  EXPECT_TRUE(contains(so.what, "connection to fluid closed without a goodbye")) << so.what;
  EXPECT_LT(so.at - t0, 1.0);  // about 0.1 s (PROTOCOL.md), with room for a loaded machine
}

}  // namespace
