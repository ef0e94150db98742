// Round-trip time of one coupling exchange: the structure sends node positions and velocities,
// the fluid answers with nodal forces (StructureEndpoint::send_state + receive_forces against a
// FluidEndpoint in another thread that answers at once), over tcp:// (127.0.0.1) and ipc://.
// This is the coupling's own cost per exchange: fluid work is zero here. Issue 5's target is
// under 200 us for 3,200 interface nodes. BM_RawZmq* measure the same traffic (one frame each way,
// the same byte counts) between bare ZeroMQ sockets: the difference is what the protocol layer
// costs. BM_Paired* run ours and raw alternately, exchange by exchange, so that both see the same
// load: on a shared machine their ratio_* counters are the comparison to trust (two separate
// benchmarks run seconds apart can differ by 50% from other people's jobs alone). min/p10 are the
// fast end of the per-exchange times, p50 the median, slow the share above twice the median.
// cpu_us / switches: process CPU time (every thread) and context switches per exchange.
// BM_CheckThenCopy / BM_CopyChecked: the per-array work of a message, the former two passes (NaN
// search, then copy) against the one-pass copy that checks on the way (wire::copy_doubles_checked).
//
// Per-exchange system calls: `perf stat -e 'syscalls:sys_enter_*' bench_coupling
// --benchmark_filter=BM_RoundTripTcp/3200 --iterations=20000` and divide by 20000.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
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
  struct Summary {
    double min = 0, p10 = 0, p50 = 0, p90 = 0, p99 = 0, mean = 0, slow = 0;
  };
  Summary summary() {
    Summary s;
    if (laps_.empty()) return s;
    std::sort(laps_.begin(), laps_.end());
    const std::size_t n = laps_.size();
    s.min = laps_.front();
    s.p10 = laps_[n / 10];
    s.p50 = laps_[n / 2];
    s.p90 = laps_[n * 9 / 10];
    s.p99 = laps_[n * 99 / 100];
    for (double l : laps_) s.mean += l / static_cast<double>(n);
    // The share of exchanges slower than twice the median: hiccups (the machine's other jobs
    // taking the core, or something of ours such as a housekeeping pass in the way).
    s.slow =
        static_cast<double>(laps_.end() - std::upper_bound(laps_.begin(), laps_.end(), 2 * s.p50)) /
        static_cast<double>(n);
    return s;
  }
  /// The summary as counters named prefix + "min_us", ... ("ours_", "raw_" in the paired runs).
  Summary report(benchmark::State& state, const std::string& prefix = "") {
    const Summary s = summary();
    if (laps_.empty()) return s;
    state.counters[prefix + "min_us"] = s.min;
    state.counters[prefix + "p10_us"] = s.p10;
    state.counters[prefix + "p50_us"] = s.p50;
    state.counters[prefix + "p90_us"] = s.p90;
    state.counters[prefix + "p99_us"] = s.p99;
    state.counters[prefix + "mean_us"] = s.mean;
    state.counters[prefix + "slow"] = s.slow;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point t0_;
  std::vector<double> laps_;
};

// Process CPU time (every thread: solver threads, ZeroMQ I/O threads, watchdogs) and context
// switches, so that the counters can say what one exchange costs the machine, not only its thread.
struct Usage {
  double cpu_s = 0;
  long switches = 0;
  static Usage now() {
    rusage r{};
    getrusage(RUSAGE_SELF, &r);
    Usage u;
    u.cpu_s = static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
    u.switches = r.ru_nvcsw + r.ru_nivcsw;
    return u;
  }
};
void report_usage(benchmark::State& state, const Usage& before) {
  const Usage after = Usage::now();
  const double n = static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
  state.counters["cpu_us"] = 1e6 * (after.cpu_s - before.cpu_s) / n;
  state.counters["switches"] = static_cast<double>(after.switches - before.switches) / n;
}

// Our exchange: a StructureEndpoint here, a FluidEndpoint in a thread that answers at once.
class OursPair {
 public:
  OursPair(std::uint32_t n, const std::string& ep) : n_(n) {
    s_.endpoint = ep;
    s_.end_time = 1.0;
    s_.connect_timeout = 10;
    fsi::coupling::InterfaceLayout layout;
    layout.node_count = n;
    for (std::uint32_t c = 0; c + 8 <= n; c += 8)
      for (std::uint32_t j = 0; j < 8; ++j) layout.cells.push_back(c + j);
    fluid_ = std::thread([this] {
      fsi::coupling::FluidEndpoint f(s_, "bench_fluid", 0.0);
      f.handshake();
      std::vector<double> x, v, forces(3 * std::size_t(n_), 0.5);
      while (f.receive_state(x, v)) f.send_forces(1e-6, forces, 1);
    });
    st_ = std::make_unique<fsi::coupling::StructureEndpoint>(s_, "bench_structure", 0.0);
    st_->handshake(layout);
    x_.assign(3 * std::size_t(n), 1.0);
    v_.assign(3 * std::size_t(n), 0.1);
  }
  ~OursPair() {
    st_->goodbye();
    st_.reset();
    fluid_.join();
  }
  void exchange() {
    st_->send_state(x_, v_);
    st_->receive_forces(f_, dt_);
  }

 private:
  std::uint32_t n_;
  fsi::coupling::Settings s_;
  std::thread fluid_;
  std::unique_ptr<fsi::coupling::StructureEndpoint> st_;
  std::vector<double> x_, v_, f_;
  double dt_ = 0;
};

// The floor: the same two messages (state out, forces back, the same byte counts) between two
// bare ZeroMQ PAIR sockets, no protocol, no checks, no copies into solver arrays.
class RawPair {
 public:
  RawPair(std::size_t n, const std::string& ep) : st_(56 + 48 * n) {
    peer_ = std::thread([this, n, ep] {
      zmq::socket_t s(c2_, zmq::socket_type::pair);
      s.bind(ep);
      std::vector<unsigned char> forces(56 + 24 * n);
      for (;;) {
        zmq::message_t m;
        (void)s.recv(m);
        if (m.size() == 1) break;
        s.send(zmq::buffer(forces), zmq::send_flags::none);
      }
    });
    s_.connect(ep);
  }
  ~RawPair() {
    s_.send(zmq::buffer("x", 1), zmq::send_flags::none);
    peer_.join();
  }
  void exchange() {
    s_.send(zmq::buffer(st_), zmq::send_flags::none);
    zmq::message_t m;
    (void)s_.recv(m);
  }

 private:
  zmq::context_t c1_{1}, c2_{1};
  zmq::socket_t s_{c1_, zmq::socket_type::pair};
  std::vector<unsigned char> st_;
  std::thread peer_;
};

int next_endpoint_id() {
  static int id = 0;  // a fresh endpoint for each pair
  return id++;
}

template <class Pair>
void round_trip(benchmark::State& state, bool tcp) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  Pair pair(n, endpoint(tcp, next_endpoint_id()));
  Laps laps;
  const Usage before = Usage::now();
  for (auto _ : state) {
    laps.start();
    pair.exchange();
    laps.stop();
  }
  report_usage(state, before);
  laps.report(state);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(72 * std::size_t(n)));
  state.counters["nodes"] = n;
}

// Ours and raw ZeroMQ alternately, exchange by exchange (the order swapped every iteration), so
// that both see the same load of a shared machine: ratio_p50 / ratio_p10 compare them fairly
// even when the absolute numbers move with other people's jobs. Time: one exchange of each.
void paired(benchmark::State& state, bool tcp) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  OursPair ours(n, endpoint(tcp, next_endpoint_id()));
  RawPair raw(n, endpoint(tcp, next_endpoint_id()));
  Laps ours_laps, raw_laps;
  bool ours_first = true;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) {
      if ((k == 0) == ours_first) {
        ours_laps.start();
        ours.exchange();
        ours_laps.stop();
      } else {
        raw_laps.start();
        raw.exchange();
        raw_laps.stop();
      }
    }
    ours_first = !ours_first;
  }
  const Laps::Summary o = ours_laps.report(state, "ours_"), r = raw_laps.report(state, "raw_");
  state.counters["ratio_min"] = o.min / r.min;
  state.counters["ratio_p10"] = o.p10 / r.p10;
  state.counters["ratio_p50"] = o.p50 / r.p50;
  state.counters["nodes"] = n;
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

void BM_RoundTripTcp(benchmark::State& state) { round_trip<OursPair>(state, true); }
void BM_RoundTripIpc(benchmark::State& state) { round_trip<OursPair>(state, false); }
void BM_RawZmqTcp(benchmark::State& state) { round_trip<RawPair>(state, true); }
void BM_RawZmqIpc(benchmark::State& state) { round_trip<RawPair>(state, false); }
void BM_PairedTcp(benchmark::State& state) { paired(state, true); }
void BM_PairedIpc(benchmark::State& state) { paired(state, false); }

}  // namespace

// `--iterations=N` (ours, not Google Benchmark's): run every benchmark exactly N iterations, so
// that `perf stat` / `strace -c` totals divide into per-exchange counts.
int main(int argc, char** argv) {
  long iterations = 0;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--iterations=", 13) == 0)
      iterations = std::strtol(argv[i] + 13, nullptr, 10);
    else
      args.push_back(argv[i]);
  }
  // 8 nodes (one hexahedron): the fixed cost of an exchange, thread hops and system calls with
  // next to no bytes; only for the paired runs, where it is compared with bare ZeroMQ.
  auto add = [&](const char* name, void (*fn)(benchmark::State&), bool exchange, bool small) {
    auto* b = benchmark::RegisterBenchmark(name, fn);
    if (small || iterations > 0) b->Arg(8);
    b->Arg(3200)->Arg(30000);
    b->Unit(benchmark::kMicrosecond);
    if (exchange) b->UseRealTime();
    if (iterations > 0) b->Iterations(iterations);
  };
  add("BM_RoundTripTcp", BM_RoundTripTcp, true, false);
  add("BM_RoundTripIpc", BM_RoundTripIpc, true, false);
  add("BM_RawZmqTcp", BM_RawZmqTcp, true, false);
  add("BM_RawZmqIpc", BM_RawZmqIpc, true, false);
  add("BM_PairedTcp", BM_PairedTcp, true, true);
  add("BM_PairedIpc", BM_PairedIpc, true, true);
  add("BM_CheckThenCopy", BM_CheckThenCopy, false, false);
  add("BM_CopyChecked", BM_CopyChecked, false, false);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
