// bench_roundtrip_fluid: the fluid side of the language round-trip benchmark (bench_roundtrip.sh).
// It answers every state at once with the same zero forces and a fixed window, so that what the
// structure times is the exchange alone: its language binding, the protocol layer, ZeroMQ.
//   bench_roundtrip_fluid CASE.toml --endpoint URL --windows N
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/fluid_endpoint.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/error.hpp"

namespace {

int body(int argc, char** argv) {
  using namespace fsi;
  const CommandLine cl = parse_command_line(argc, argv, {"--endpoint", "--windows"});
  if (cl.help)
    return std::puts("usage: bench_roundtrip_fluid CASE.toml --endpoint URL --windows N"), 0;
  const CaseFile c = CaseFile::load(cl.case_path, cl.overrides);
  const auto settings =
      coupling::read_settings(c, cl.opts.count("--endpoint") ? cl.opts.at("--endpoint") : "");
  const long windows = cl.opts.count("--windows") ? std::atol(cl.opts.at("--windows").c_str()) : 0;
  if (windows < 1) throw InputError("--windows N: N >= 1 required");
  coupling::FluidEndpoint ep(settings, "bench_roundtrip_fluid", 0.0);
  const coupling::InterfaceLayout layout = ep.handshake();
  std::vector<double> x, v, f(3 * std::size_t(layout.node_count), 0.0);
  // Windows of end_time / N: the N-th state is the one at end_time, then the goodbye.
  const double dt = settings.end_time / static_cast<double>(windows);
  for (long n = 0; ep.receive_state(x, v) && n < windows; ++n) ep.send_forces(dt, f, 1);
  ep.goodbye();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("bench_roundtrip_fluid", body, argc, argv); }
