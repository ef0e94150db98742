// What goes wrong between two processes: a peer killed, hung, never started, speaking another
// protocol version, declaring another layout, reading another case, or a stranger writing random
// bytes to the socket. Each must end in a clear error and a non-zero exit within the timeouts,
// never a crash or a hang. Real processes, real ZeroMQ over 127.0.0.1 and ipc://.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <zmq.hpp>

#include "fsi_interface/wire.hpp"
#include "test_support.hpp"

using namespace fsi::test;

namespace {

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// The cases set peer_timeout = 2 s, heartbeat_interval = 0.2 s, connect_timeout = 5 s.
constexpr double kPeerTimeout = 2.0;

std::vector<std::string> long_run() { return {"end_time=1000.0"}; }

TEST(PeerLoss, KillingTheFluidStopsTheStructureWithinTheTimeout) {
  Pair p =
      start_pair("kill_fluid", plate_case(), ipc_endpoint("kf"), {"--work", "0.002"}, long_run());
  sleep_s(1.0);
  ASSERT_EQ(waitpid(p.fluid.pid, nullptr, WNOHANG), 0) << slurp(p.fluid.log);
  const double t0 = now_s();
  kill(p.fluid.pid, SIGKILL);
  wait(p.fluid, 5);
  EXPECT_EQ(wait(p.structure, 10), 1) << slurp(p.structure.log);
  EXPECT_LT(p.structure.exited_at - t0, kPeerTimeout + 1.5);
  const std::string log = slurp(p.structure.log);
  // The closed connection gives it away at once (the silence would after peer_timeout).
  EXPECT_TRUE(
      contains(log, "structure_rigid: error: connection to fluid closed without a goodbye") ||
      contains(log, "structure_rigid: error: fluid silent"))
      << log;
  // What was written so far stays readable.
  EXPECT_GT(csv(p.structure_out() + "/timeseries.csv").size(), 10u);
}

TEST(PeerLoss, KillingTheStructureStopsTheFluidWithinTheTimeout) {
  Pair p = start_pair("kill_structure", plate_case(), ipc_endpoint("ks"), {"--work", "0.002"},
                      long_run());
  sleep_s(1.0);
  const double t0 = now_s();
  kill(p.structure.pid, SIGKILL);
  wait(p.structure, 5);
  EXPECT_EQ(wait(p.fluid, 10), 1) << slurp(p.fluid.log);
  EXPECT_LT(p.fluid.exited_at - t0, kPeerTimeout + 1.5);
  // The closed connection, its silence or a send it no longer takes: whichever comes first.
  const std::string log = slurp(p.fluid.log);
  EXPECT_TRUE(
      contains(log, "fsi_fluid_peer: error: connection to structure closed without a goodbye") ||
      contains(log, "fsi_fluid_peer: error: structure silent") ||
      contains(log, "fsi_fluid_peer: error: could not send a forces message to structure"))
      << log;
}

TEST(PeerLoss, AHungFluidIsReportedToo) {
  Pair p =
      start_pair("hung_fluid", plate_case(), ipc_endpoint("hung"), {"--work", "0.002"}, long_run());
  sleep_s(1.0);
  const double t0 = now_s();
  kill(p.fluid.pid, SIGSTOP);  // alive but silent: no heartbeat any more
  EXPECT_EQ(wait(p.structure, 10), 1) << slurp(p.structure.log);
  EXPECT_LT(p.structure.exited_at - t0, kPeerTimeout + 1.5);
  EXPECT_TRUE(contains(slurp(p.structure.log), "fluid silent")) << slurp(p.structure.log);
  kill(p.fluid.pid, SIGKILL);
  wait(p.fluid, 5);
}

TEST(PeerLoss, ALongFluidStepIsNotADeadFluid) {
  // 2.5 s of work in one step, longer than peer_timeout: the heartbeats keep the run alive.
  Pair p = start_pair("slow_fluid", plate_case(), ipc_endpoint("slow"),
                      {"--work", "2.5", "--dt", "1e-3", "--jitter", "0"}, {"end_time=0.002"});
  EXPECT_EQ(wait(p.structure, 20), 0) << slurp(p.structure.log);
  EXPECT_EQ(wait(p.fluid, 5), 0) << slurp(p.fluid.log);
}

TEST(NeverStarted, AStructureWithoutFluidTimesOut) {
  const std::string dir = out_dir("no_fluid");
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_port());
  Process s = start({bin("structure_rigid"), plate_case(), "--out", dir, "--endpoint", ep, "--set",
                     "coupling.connect_timeout=1.5"},
                    dir + "/structure.log");
  const double t0 = now_s();
  EXPECT_EQ(wait(s, 10), 1);
  EXPECT_LT(s.exited_at - t0, 4.0);
  const std::string log = slurp(s.log);
  EXPECT_TRUE(contains(log, "no fluid at " + ep + " within coupling.connect_timeout")) << log;
  // The failure is in its summary.json too, beside what it wrote (as fluid_mps does).
  const std::string summary = slurp(dir + "/summary.json");
  EXPECT_TRUE(contains(summary, "\"program\": \"structure_rigid\"")) << summary;
  EXPECT_TRUE(contains(summary, "\"status\": \"failed: ")) << summary;
  EXPECT_TRUE(contains(summary, "no fluid at " + ep)) << summary;
}

TEST(BadInput, AStructureTooFineIsRefusedBeforeItsVoxels) {
  // coarsen = 0.001 makes the plate's voxels 2e-5 m: refused with the counts and the key, exit
  // 2, before the grid is allocated and before any fluid is looked for.
  const std::string dir = out_dir("too_fine");
  Process s = start({bin("structure_rigid"), plate_case(), "--out", dir, "--endpoint",
                     ipc_endpoint("fine"), "--set", "coarsen=0.001"},
                    dir + "/structure.log");
  EXPECT_EQ(wait(s, 20), 2) << slurp(s.log);
  const std::string log = slurp(s.log);
  EXPECT_TRUE(contains(log, "structure_rigid: error: --set coarsen=0.001: structure: about "))
      << log;
  EXPECT_TRUE(contains(log, "voxels of 2e-05 m")) << log;
  EXPECT_TRUE(contains(log, "GB, above the limit of")) << log;
  EXPECT_TRUE(contains(log, "raise coarsen or the limit")) << log;
}

TEST(Endpoint, ASecondFluidCannotTakeOverAnIpcEndpointInUse) {
  // Binding ipc:// replaces the socket file of a fluid already listening there, so a second
  // fluid on the same path would take over its structure (tcp:// refuses a second bind by
  // itself). The second fluid is refused with one line; the first runs with its structure.
  const std::string ep = ipc_endpoint("taken");
  const std::string dir = out_dir("ipc_taken");
  const std::vector<std::string> sets = {"--set", "end_time=0.02"};
  std::vector<std::string> first = {bin("fsi_fluid_peer"), plate_case(), "--out",
                                    dir + "/fluid1",       "--endpoint", ep};
  first.insert(first.end(), sets.begin(), sets.end());
  Process f1 = start(first, dir + "/fluid1.log");
  // The first has bound once its log says it waits (or, at the latest, when the lock exists).
  const std::string lock = ep.substr(6) + ".lock";
  const double t0 = now_s();
  while (!std::filesystem::exists(lock) && now_s() - t0 < 20) sleep_s(0.02);
  sleep_s(0.2);
  std::vector<std::string> second = {bin("fsi_fluid_peer"), plate_case(), "--out",
                                     dir + "/fluid2",       "--endpoint", ep};
  second.insert(second.end(), sets.begin(), sets.end());
  Process f2 = start(second, dir + "/fluid2.log");
  EXPECT_EQ(wait(f2, 20), 1) << slurp(f2.log);
  const std::string log2 = slurp(f2.log);
  EXPECT_TRUE(contains(log2, "fsi_fluid_peer: error: ")) << log2;
  EXPECT_TRUE(contains(log2, "cannot bind " + ep + ": another process is bound to it")) << log2;
  EXPECT_EQ(std::count(log2.begin(), log2.end(), '\n'), 1) << log2;
  // The first still owns the endpoint: a structure connecting now runs with it to the end.
  std::vector<std::string> sa = {bin("structure_rigid"), plate_case(), "--out",
                                 dir + "/structure",     "--endpoint", ep};
  sa.insert(sa.end(), sets.begin(), sets.end());
  Process st = start(sa, dir + "/structure.log");
  EXPECT_EQ(wait(st, 30), 0) << slurp(st.log);
  EXPECT_EQ(wait(f1, 30), 0) << slurp(f1.log);
  // Once the first has ended, the endpoint is free again.
  Process f3 = start(second, dir + "/fluid3.log");
  std::vector<std::string> sb = sa;
  sb[3] = dir + "/structure3";
  Process st3 = start(sb, dir + "/structure3.log");
  EXPECT_EQ(wait(f3, 30), 0) << slurp(f3.log);
  EXPECT_EQ(wait(st3, 30), 0) << slurp(st3.log);
}

TEST(NeverStarted, AFluidWithoutStructureTimesOut) {
  const std::string dir = out_dir("no_structure");
  Process f = start({bin("fsi_fluid_peer"), plate_case(), "--out", dir, "--endpoint",
                     ipc_endpoint("nostruct"), "--set", "coupling.connect_timeout=1.5"},
                    dir + "/fluid.log");
  EXPECT_EQ(wait(f, 10), 1);
  EXPECT_TRUE(contains(slurp(f.log), "no structure at")) << slurp(f.log);
}

TEST(Handshake, AnotherProtocolVersionIsRefusedNamingBoth) {
  Pair p = start_pair("version", plate_case(), ipc_endpoint("ver"), {"--protocol-version", "99"});
  EXPECT_EQ(wait(p.structure, 10), 1);
  EXPECT_EQ(wait(p.fluid, 10), 1);
  for (const auto* log : {&p.structure.log, &p.fluid.log}) {
    const std::string t = slurp(*log);
    EXPECT_TRUE(contains(t, "protocol version mismatch")) << t;
    // The version this build speaks (3 since the plane scenes of issue 17).
    EXPECT_TRUE(contains(t, "version " + std::to_string(fsi::wire::kProtocolVersion))) << t;
    EXPECT_TRUE(contains(t, "version 99")) << t;
  }
}

TEST(Handshake, AnotherLayoutIsRefusedNamingBoth) {
  Pair p = start_pair("layout", plate_case(), ipc_endpoint("lay"), {"--expect-nodes", "5"});
  EXPECT_EQ(wait(p.structure, 10), 1);
  EXPECT_EQ(wait(p.fluid, 10), 1);
  const std::string t = slurp(p.structure.log);
  EXPECT_TRUE(
      contains(t, "interface layout: structure (structure_rigid) declares 882 nodes, 400 cells"))
      << t;
  EXPECT_TRUE(contains(t, "expects 5 nodes")) << t;
}

TEST(Handshake, AnotherCaseIsRefusedNamingBothHashes) {
  Pair p = start_pair("case_hash", plate_case(), ipc_endpoint("case"), {}, {},
                      {"structure.prescribed.frequency=3.0"});
  EXPECT_EQ(wait(p.structure, 10), 1);
  EXPECT_EQ(wait(p.fluid, 10), 1);
  for (const auto* log : {&p.structure.log, &p.fluid.log}) {
    const std::string t = slurp(*log);
    EXPECT_TRUE(contains(t, "case hash: ")) << t;
    EXPECT_TRUE(contains(t, " has 0x")) << t;
  }
}

TEST(BadState, ANaNForceIsRefusedWithAClearMessage) {
  Pair p = start_pair("nan_force", plate_case(), ipc_endpoint("nan"), {"--nan-at", "20"});
  EXPECT_EQ(wait(p.fluid, 10), 1);
  EXPECT_EQ(wait(p.structure, 10), 1);
  const std::string f = slurp(p.fluid.log), s = slurp(p.structure.log);
  EXPECT_TRUE(
      contains(f, "fsi_fluid_peer: error: non-finite force at interface node 441 at step 20"))
      << f;
  EXPECT_TRUE(contains(s, "structure_rigid: error: the fluid stopped with an error")) << s;
  EXPECT_EQ(csv(p.structure_out() + "/timeseries.csv").size(), 21u);  // kept what it wrote
}

// ---- fuzz: a stranger on the socket ----

std::vector<unsigned char> garbage(std::mt19937_64& rng, int mode) {
  using namespace fsi::wire;
  std::vector<unsigned char> b(rng() % 300);
  for (auto& c : b) c = static_cast<unsigned char>(rng());
  if (mode == 0 || b.size() < kHeaderBytes) return b;
  Header h;
  h.type = static_cast<std::uint16_t>(1 + rng() % 7);
  h.step = rng() % 3;
  h.payload_bytes = b.size() - kHeaderBytes;
  h.sequence = mode == 2 ? rng() % 3 : 0;
  if (mode == 3) h.version = static_cast<std::uint16_t>(rng());
  if (mode == 4) h.payload_bytes = rng();  // lies about its length
  encode_header(b.data(), h);
  return b;
}

// Exits with status 1 (an error, not a signal) within `limit` s and says "error:".
void expect_clean_error(Process& p, double limit, const std::string& what) {
  const int code = wait(p, limit);
  const std::string log = slurp(p.log);
  EXPECT_EQ(code, 1) << what << "\n" << log;
  EXPECT_TRUE(contains(log, ": error: ")) << what << "\n" << log;
}

TEST(Fuzz, RandomMessagesToTheStructureGiveErrors) {
  std::mt19937_64 rng(2024);
  zmq::context_t ctx;
  for (int iter = 0; iter < 10; ++iter) {
    const std::string dir = out_dir("fuzz_structure_" + std::to_string(iter));
    const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_port());
    zmq::socket_t sock(ctx, zmq::socket_type::pair);
    sock.set(zmq::sockopt::linger, 0);
    sock.bind(ep);
    Process s = start({bin("structure_rigid"), plate_case(), "--out", dir, "--endpoint", ep},
                      dir + "/structure.log");
    zmq::message_t hello;
    sock.set(zmq::sockopt::rcvtimeo, 5000);
    ASSERT_TRUE(sock.recv(hello)) << "no hello from structure_rigid";
    const int mode = iter % 5;
    auto b = garbage(rng, mode);
    sock.send(zmq::buffer(b.data(), b.size()), zmq::send_flags::none);
    expect_clean_error(s, 8,
                       "mode " + std::to_string(mode) + ", " + std::to_string(b.size()) + " bytes");
  }
}

TEST(Fuzz, RandomMessagesToTheFluidGiveErrors) {
  std::mt19937_64 rng(77);
  zmq::context_t ctx;
  for (int iter = 0; iter < 10; ++iter) {
    const std::string dir = out_dir("fuzz_fluid_" + std::to_string(iter));
    const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_port());
    Process f = start({bin("fsi_fluid_peer"), plate_case(), "--out", dir, "--endpoint", ep},
                      dir + "/fluid.log");
    zmq::socket_t sock(ctx, zmq::socket_type::pair);
    sock.set(zmq::sockopt::linger, 0);
    sock.connect(ep);
    const int mode = iter % 5;
    auto b = garbage(rng, mode);
    sock.send(zmq::buffer(b.data(), b.size()), zmq::send_flags::none);
    expect_clean_error(f, 8,
                       "mode " + std::to_string(mode) + ", " + std::to_string(b.size()) + " bytes");
  }
}

TEST(Fuzz, RawBytesOnTheTcpPortGiveAnErrorOrNothing) {
  // Bytes without ZeroMQ framing: ZeroMQ drops most such connections, but random bytes can pass
  // as an old (ZMTP 1.0) peer's frames and reach the fluid as a message. Either way: a clean
  // error naming what was wrong, or a normal run once the real structure connects.
  std::mt19937_64 rng(5);
  for (int iter = 0; iter < 3; ++iter) {
    const int port = free_port();
    const std::string ep = "tcp://127.0.0.1:" + std::to_string(port);
    const std::string dir = out_dir("fuzz_raw_" + std::to_string(iter));
    const std::vector<std::string> sets = {"--set", "end_time=0.05", "--set",
                                           "coupling.connect_timeout=2.0"};
    std::vector<std::string> fa = {bin("fsi_fluid_peer"), plate_case(), "--out",
                                   dir + "/fluid",        "--endpoint", ep};
    fa.insert(fa.end(), sets.begin(), sets.end());
    Process f = start(fa, dir + "/fluid.log");
    sleep_s(0.3);
    int s = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      std::vector<unsigned char> b(1 + rng() % 2000);
      for (auto& c : b) c = static_cast<unsigned char>(rng());
      (void)!write(s, b.data(), b.size());
    }
    sleep_s(0.2);
    close(s);
    std::vector<std::string> sa = {bin("structure_rigid"), plate_case(), "--out",
                                   dir + "/structure",     "--endpoint", ep};
    sa.insert(sa.end(), sets.begin(), sets.end());
    Process st = start(sa, dir + "/structure.log");
    const int fc = wait(f, 15), sc = wait(st, 15);
    const std::string flog = slurp(f.log), slog = slurp(st.log);
    if (fc == 0) {
      EXPECT_EQ(sc, 0) << slog;
    } else {
      EXPECT_EQ(fc, 1) << flog;
      EXPECT_TRUE(contains(flog, "fsi_fluid_peer: error: ")) << flog;
      EXPECT_EQ(sc, 1) << slog;  // then the structure finds no fluid, and says so
      EXPECT_TRUE(contains(slog, "structure_rigid: error: ")) << slog;
    }
  }
}

}  // namespace
