// fsi_fluid_peer: a stand-in fluid speaking the coupling protocol, for tests and for trying a
// structure solver without fluid_mps. It plays the fluid's part of the staggered scheme exactly
// (FluidEndpoint, adaptive-looking steps, exchange_every windows averaged by ForceWindow), but its
// "fluid" is a deterministic force model per node:
//   zero     no force
//   random   uniform in [-scale, scale] per node, component and fluid step (SplitMix64 of --seed)
//   spring   -scale * (x - x0) per node, x0 the first state's positions (a linear spring, N/m)
// It writes forces_sent.csv (per exchange: the total force it sent, summed in node order),
// coupling_trace.csv when [coupling] trace = true, and summary.json.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/fluid_endpoint.hpp"
#include "fsi/coupling/force_window.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"

namespace {

const char* kHelp = R"(usage: fsi_fluid_peer CASE.toml [--out DIR] [--set key=value ...] [options]

A stand-in fluid for the coupling: plays fluid_mps's side of the protocol with a deterministic
force per interface node. Reads end_time and [coupling] from the case; ignores [fluid].

options:
  --endpoint URL          bind this ZeroMQ endpoint (default: [coupling] endpoint)
  --force MODEL           zero | random | spring (default random)
  --scale F               force scale: N (random) or N/m per node (spring) (default 1)
  --seed N                seed of the random model (default 1)
  --dt S                  nominal fluid step, s (default 1e-3)
  --jitter F              step varies as dt (1 + F sin(0.7 j)), like a CFL step (default 0.3)
  --work S                wall seconds of "work" per fluid step (default 0)
  --expect-nodes N        refuse a structure whose layout has another node count
  --protocol-version N    claim protocol version N (tests of the version check)
  --fail-at N             stop with an error at exchange N (tests of failure handling)
  --nan-at N              put a NaN into the forces of exchange N (tests of the NaN check)
)";

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double option(const fsi::CommandLine& cl, const std::string& name, double fallback) {
  auto it = cl.opts.find(name);
  if (it == cl.opts.end()) return fallback;
  try {
    std::size_t used = 0;
    double v = std::stod(it->second, &used);
    if (used != it->second.size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw fsi::InputError(name + " " + it->second + ": not a number");
  }
}

int body(int argc, char** argv) {
  using namespace fsi;
  CommandLine cl = parse_command_line(
      argc, argv,
      {"--endpoint", "--force", "--scale", "--seed", "--dt", "--jitter", "--work", "--expect-nodes",
       "--protocol-version", "--fail-at", "--nan-at"});
  if (cl.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  CaseFile c = CaseFile::load(cl.case_path, cl.overrides);
  auto endpoint = cl.opts.count("--endpoint") ? cl.opts.at("--endpoint") : std::string();
  coupling::Settings settings = coupling::read_settings(c, endpoint);
  // The peer plays the fluid but simulates none: the sections of the real solvers are not ours.
  c.mark_used("fluid");
  c.mark_used("structure");
  c.mark_used("output");
  c.mark_used("coarsen");
  c.mark_used("gravity");
  c.check_all_used();

  const std::string model = cl.opts.count("--force") ? cl.opts.at("--force") : "random";
  if (model != "zero" && model != "random" && model != "spring")
    throw InputError("--force " + model + ": unknown model (zero, random, spring)");
  const double scale = option(cl, "--scale", 1.0);
  const auto seed = static_cast<std::uint64_t>(option(cl, "--seed", 1));
  const double dt0 = option(cl, "--dt", 1e-3);
  const double jitter = option(cl, "--jitter", 0.3);
  const double work = option(cl, "--work", 0.0);
  if (!(dt0 > 0)) throw InputError("--dt must be > 0");
  if (!(jitter >= 0 && jitter < 1)) throw InputError("--jitter must be in [0, 1)");
  coupling::LayoutExpectation expect;
  expect.node_count = static_cast<std::uint32_t>(option(cl, "--expect-nodes", 0));
  const auto version = static_cast<std::uint16_t>(option(cl, "--protocol-version", 0));
  const double fail_at = option(cl, "--fail-at", -1);
  const double nan_at = option(cl, "--nan-at", -1);

  make_output_dir(cl.out_dir);
  write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());
  coupling::FluidEndpoint ep(settings, "fsi_fluid_peer", dt0, cl.out_dir + "/coupling_trace.csv",
                             expect, version);
  const coupling::InterfaceLayout layout = ep.handshake();
  const std::size_t n3 = 3 * std::size_t(layout.node_count);
  std::fprintf(stderr, "fsi_fluid_peer: coupled with %s: %u nodes, %u cells, exchange every %d\n",
               ep.peer().solver.c_str(), layout.node_count, layout.cell_count(),
               settings.exchange_every);

  // Full precision (%.17g): the tests compare these totals with what the structure applied.
  std::FILE* sent = std::fopen((cl.out_dir + "/forces_sent.csv").c_str(), "w");
  if (!sent) throw RunError("cannot write " + cl.out_dir + "/forces_sent.csv");
  std::fputs("step,t,dt,fluid_steps,Fx,Fy,Fz\n", sent);
  std::vector<double> x, v, x0, xj(n3), f(n3, 0.0);
  coupling::ForceWindow window(n3);
  const double end = settings.end_time;
  std::uint64_t fluid_step = 0;
  bool first = true;
  const double t_start = wall_seconds();
  try {
    while (ep.receive_state(x, v)) {
      if (first) x0 = x, first = false;
      if (fail_at >= 0 && static_cast<double>(ep.step()) >= fail_at)
        throw RunError("injected failure at exchange " + std::to_string(ep.step()) +
                       " (--fail-at)");
      if (ep.time() >= end * (1 - 1e-12)) break;  // the final state arrived: the run is over
      window.reset();
      for (int j = 0; j < settings.exchange_every; ++j) {
        // An adaptive-looking step that never overshoots end_time.
        double dt = dt0 * (1 + jitter * std::sin(0.7 * static_cast<double>(fluid_step)));
        const double left = end - (ep.time() + window.dt());
        const bool last = dt >= left;
        if (last) dt = left;
        // Walls sit at x^n and move with v^n during the window (the fluid's view, PROTOCOL.md).
        const double tau = window.dt();
        for (std::size_t i = 0; i < n3; ++i) xj[i] = x[i] + v[i] * tau;
        if (model == "random") {
          for (std::size_t i = 0; i < n3; ++i) {
            const std::uint64_t r = splitmix64(seed ^ splitmix64(fluid_step * n3 + i));
            f[i] = scale * (2.0 * (static_cast<double>(r >> 11) * 0x1.0p-53) - 1.0);
          }
        } else if (model == "spring") {
          for (std::size_t i = 0; i < n3; ++i) f[i] = -scale * (xj[i] - x0[i]);
        }
        // A plane scene's fluid acts in the x-z plane (PROTOCOL.md): no force along y.
        if (layout.dimension == 2)
          for (std::size_t i = 1; i < n3; i += 3) f[i] = 0;
        if (work > 0) std::this_thread::sleep_for(std::chrono::duration<double>(work));
        window.add(dt, f);
        ++fluid_step;
        if (last) break;
      }
      std::vector<double> mean = window.mean();
      if (nan_at >= 0 && static_cast<double>(ep.step()) >= nan_at)
        mean[3 * (n3 / 6)] = std::nan("");
      double total[3] = {0, 0, 0};
      for (std::size_t i = 0; i < n3; ++i) total[i % 3] += mean[i];
      std::fprintf(sent, "%llu,%.17g,%.17g,%u,%.17g,%.17g,%.17g\n",
                   static_cast<unsigned long long>(ep.step()), ep.time(), window.dt(),
                   window.steps(), total[0], total[1], total[2]);
      std::fflush(sent);
      ep.send_forces(window.dt(), mean, window.steps());
    }
    ep.goodbye();
  } catch (const std::exception& e) {
    ep.fail(e.what());
    std::fclose(sent);
    throw;
  }
  std::fclose(sent);

  Json s;
  s.set("program", std::string("fsi_fluid_peer"));
  s.set("force_model", model);
  s.set("exchanges", static_cast<std::int64_t>(ep.step()));
  s.set("fluid_steps", static_cast<std::int64_t>(fluid_step));
  s.set("end_time_reached", ep.time());
  s.set("interface_nodes", static_cast<std::int64_t>(layout.node_count));
  s.set("interface_cells", static_cast<std::int64_t>(layout.cell_count()));
  s.set("structure_solver", ep.peer().solver);
  s.set("coupling_wait_s", ep.stats().wait_s);
  s.set("wall_time_s", wall_seconds() - t_start);
  write_summary(cl.out_dir, s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("fsi_fluid_peer", body, argc, argv); }
