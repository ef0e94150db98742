// bench_roundtrip_structure: the structure side of the language round-trip benchmark
// (bench_roundtrip.sh), in C++ through the C++ API (--api cpp) or the C API (--api c), the one
// the Python module calls. It times each exchange (send the state, receive the forces) and prints
// the median, the 10th and 90th percentiles and the mean, in microseconds, as bench_roundtrip.py
// prints them for Python.
//   bench_roundtrip_structure CASE.toml --endpoint URL --nodes N --api cpp|c [--warmup W]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi/error.hpp"
#include "fsi_coupling.h"

namespace {

double now_us() {
  return std::chrono::duration<double, std::micro>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void report(const char* what, std::uint32_t nodes, std::vector<double> t) {
  std::sort(t.begin(), t.end());
  double mean = 0;
  for (double x : t) mean += x / static_cast<double>(t.size());
  auto q = [&](double p) {
    return t[static_cast<std::size_t>(p * static_cast<double>(t.size() - 1))];
  };
  std::printf(
      "%-10s nodes %u  exchanges %zu  p50 %.1f us  p10 %.1f us  p90 %.1f us  mean %.1f us\n", what,
      nodes, t.size(), q(0.5), q(0.1), q(0.9), mean);
}

int body(int argc, char** argv) {
  using namespace fsi;
  const CommandLine cl =
      parse_command_line(argc, argv, {"--endpoint", "--nodes", "--api", "--warmup"});
  if (cl.help)
    return std::puts(
               "usage: bench_roundtrip_structure CASE.toml --endpoint URL --nodes N --api cpp|c"),
           0;
  const auto nodes = static_cast<std::uint32_t>(std::atol(cl.opts.at("--nodes").c_str()));
  const std::string api = cl.opts.count("--api") ? cl.opts.at("--api") : "cpp";
  const long warmup = cl.opts.count("--warmup") ? std::atol(cl.opts.at("--warmup").c_str()) : 200;
  if (nodes < 8 || nodes % 8) throw InputError("--nodes N: a multiple of 8");
  std::vector<std::uint32_t> cells(nodes);
  for (std::uint32_t i = 0; i < nodes; ++i) cells[i] = i;  // nodes / 8 separate hexahedra
  std::vector<double> x(3 * std::size_t(nodes), 0.5), v(x.size(), 0.0), f(x.size());
  std::vector<double> times;
  if (api == "cpp") {
    const CaseFile c = CaseFile::load(cl.case_path, cl.overrides);
    const auto settings = coupling::read_settings(c, cl.opts.at("--endpoint"));
    coupling::StructureEndpoint ep(settings, "bench_roundtrip_structure", 0.0);
    ep.handshake({nodes, cells});
    double dt = 0;
    for (long n = 0;; ++n) {
      const double t0 = now_us();
      ep.send_state(x.data(), v.data());
      if (!ep.receive_forces(f.data(), dt)) break;
      if (n >= warmup) times.push_back(now_us() - t0);
    }
    ep.goodbye();
  } else if (api == "c") {
    fsi_structure* s = nullptr;
    auto check = [&](int rc) {
      if (rc < 0) throw RunError(fsi_last_error());
      return rc;
    };
    // The C API reads the solver's usual command line: the benchmark's own options left out.
    std::vector<char*> args;
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--nodes" || a == "--api" || a == "--warmup")
        ++i;
      else
        args.push_back(argv[i]);
    }
    check(fsi_structure_open(static_cast<int>(args.size()), args.data(),
                             "bench_roundtrip_structure", 0.0, &s));
    check(fsi_structure_handshake(s, nodes, cells.data(), nodes / 8));
    double dt = 0;
    for (long n = 0;; ++n) {
      const double t0 = now_us();
      if (check(fsi_structure_exchange(s, x.data(), v.data(), f.data(), &dt)) == FSI_FINISHED)
        break;
      if (n >= warmup) times.push_back(now_us() - t0);
    }
    check(fsi_structure_goodbye(s));
    fsi_structure_close(s);
  } else {
    throw InputError("--api " + api + ": cpp or c");
  }
  report(api == "cpp" ? "C++ API" : "C API", nodes, times);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return fsi::run_main("bench_roundtrip_structure", body, argc, argv);
}
