// Round-trip time of one coupling exchange: the structure sends node positions and velocities,
// the fluid answers with nodal forces (StructureEndpoint::send_state + receive_forces against a
// FluidEndpoint in another thread that answers at once), over tcp:// (127.0.0.1) and ipc://.
// This is the coupling's own cost per exchange: fluid work is zero here. Issue 5's target is
// under 200 us for 3,200 interface nodes. BM_RawZmq* measure the same traffic between bare ZeroMQ
// sockets in the same run: the difference is what the protocol layer costs. Compare the two within
// one run (the ratio is what carries over between machines); on a loaded machine the counters
// min_us and p10_us (the fast end of the per-exchange times) say more than the mean.
// BM_CheckThenCopy / BM_CopyChecked: the per-array work of a message, the former two passes (NaN
// search, then copy) against the one-pass copy that checks on the way (wire::copy_doubles_checked).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "fsi/coupling/fluid_endpoint.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi_interface/wire.hpp"

namespace {

std::string endpoint(bool tcp, int id) {
  if (tcp) return "tcp://127.0.0.1:" + std::to_string(47000 + (getpid() % 1000) * 10 + id % 10);
  return "ipc:///tmp/fsi-bench-" + std::to_string(getpid()) + "-" + std::to_string(id) + ".ipc";
}

// Each iteration's own wall time, kept so that the counters can give the fast end of the
// distribution as well: on a shared machine the mean and median carry other processes' load,
// while p10 and min show what the path itself costs when it gets a core.
class Laps {
 public:
  void start() { t0_ = std::chrono::steady_clock::now(); }
  void stop() {
    laps_.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0_).count());
  }
  void report(benchmark::State& state) {
    if (laps_.empty()) return;
    std::sort(laps_.begin(), laps_.end());
    state.counters["min_us"] = laps_.front();
    state.counters["p10_us"] = laps_[laps_.size() / 10];
    state.counters["p50_us"] = laps_[laps_.size() / 2];
  }

 private:
  std::chrono::steady_clock::time_point t0_;
  std::vector<double> laps_;
};

void round_trip(benchmark::State& state, bool tcp) {
  static int counter = 0;  // a fresh endpoint for each run of this function
  const auto n = static_cast<std::uint32_t>(state.range(0));
  fsi::coupling::Settings s;
  s.endpoint = endpoint(tcp, counter++);
  s.end_time = 1.0;
  s.connect_timeout = 10;
  fsi::coupling::InterfaceLayout layout;
  layout.node_count = n;
  for (std::uint32_t c = 0; c + 8 <= n; c += 8)
    for (std::uint32_t j = 0; j < 8; ++j) layout.cells.push_back(c + j);

  std::thread fluid([&] {
    fsi::coupling::FluidEndpoint f(s, "bench_fluid", 0.0);
    f.handshake();
    std::vector<double> x, v, forces(3 * std::size_t(n), 0.5);
    while (f.receive_state(x, v)) f.send_forces(1e-6, forces, 1);
  });
  {
    fsi::coupling::StructureEndpoint st(s, "bench_structure", 0.0);
    st.handshake(layout);
    std::vector<double> x(3 * std::size_t(n), 1.0), v(3 * std::size_t(n), 0.1), f;
    double dt = 0;
    Laps laps;
    for (auto _ : state) {
      laps.start();
      st.send_state(x, v);
      st.receive_forces(f, dt);
      laps.stop();
    }
    st.goodbye();
    laps.report(state);
  }
  fluid.join();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(72 * std::size_t(n)));
  state.counters["nodes"] = n;
}

// The floor: the same two messages (state out, forces back) between two bare ZeroMQ PAIR
// sockets, no protocol, no checks, no copies into solver arrays.
void raw_round_trip(benchmark::State& state, bool tcp) {
  static int counter = 5;
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const std::string ep = endpoint(tcp, counter++);
  zmq::context_t c1(1), c2(1);
  std::thread peer([&] {
    zmq::socket_t s(c2, zmq::socket_type::pair);
    s.bind(ep);
    std::vector<unsigned char> forces(56 + 24 * n);
    for (;;) {
      zmq::message_t m;
      (void)s.recv(m);
      if (m.size() == 1) break;
      s.send(zmq::buffer(forces), zmq::send_flags::none);
    }
  });
  zmq::socket_t s(c1, zmq::socket_type::pair);
  s.connect(ep);
  std::vector<unsigned char> st(56 + 48 * n);
  Laps laps;
  for (auto _ : state) {
    laps.start();
    s.send(zmq::buffer(st), zmq::send_flags::none);
    zmq::message_t m;
    (void)s.recv(m);
    laps.stop();
  }
  laps.report(state);
  s.send(zmq::buffer("x", 1), zmq::send_flags::none);
  peer.join();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(72 * n));
}

// The per-array work of one message, for 3N doubles (N = range(0)): the former path (an
// early-exit isfinite loop, then the copy) against the copy that checks on the way.
void BM_CheckThenCopy(benchmark::State& state) {
  const std::size_t n3 = 3 * static_cast<std::size_t>(state.range(0));
  std::vector<double> a(n3, 1.25), b(n3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fsi::wire::first_non_finite(a.data(), n3));
    std::memcpy(b.data(), a.data(), 8 * n3);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * 8 * n3));
}
void BM_CopyChecked(benchmark::State& state) {
  const std::size_t n3 = 3 * static_cast<std::size_t>(state.range(0));
  std::vector<double> a(n3, 1.25), b(n3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fsi::wire::copy_doubles_checked(b.data(), a.data(), n3));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * 8 * n3));
}

void BM_RoundTripTcp(benchmark::State& state) { round_trip(state, true); }
void BM_RoundTripIpc(benchmark::State& state) { round_trip(state, false); }
void BM_RawZmqTcp(benchmark::State& state) { raw_round_trip(state, true); }
void BM_RawZmqIpc(benchmark::State& state) { raw_round_trip(state, false); }

}  // namespace

BENCHMARK(BM_RoundTripTcp)->Arg(3200)->Arg(30000)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RoundTripIpc)->Arg(3200)->Arg(30000)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RawZmqTcp)->Arg(3200)->Arg(30000)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RawZmqIpc)->Arg(3200)->Arg(30000)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckThenCopy)->Arg(3200)->Arg(30000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CopyChecked)->Arg(3200)->Arg(30000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
