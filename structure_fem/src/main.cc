// structure_fem: the finite-element structure solver. Standalone it runs a static solve or a
// free / loaded vibration of the elastic body; with --endpoint (fsi run passes it for
// [structure] solver = "fem") the same ElasticBody is the structure of the staggered explicit
// coupling (seed section 4.2, Fig. 5; interface/PROTOCOL.md) over ZeroMQ.
// Usage: structure_fem CASE.toml --out DIR [--set key=value ...] [--endpoint URL]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/checkpoint.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi/stop_signal.hpp"
#include "structure_fem/beam_theory.hpp"
#include "structure_fem/discretization.hpp"
#include "structure_fem/elastic_body.hpp"
#include "structure_fem/frequency.hpp"

namespace {

const char* kHelp =
    R"(usage: structure_fem CASE.toml --out DIR [--set section.key=value ...] [--endpoint URL]
                     [--restart DIR [--restart-at EXCHANGE]]

Finite-element elastic body (deal.II, Q1/Q2 hexahedra, or with dimension = 2 plane strain on
Q1/Q2 quadrilaterals in the x-z plane, per metre of depth; linear elastic or St. Venant-Kirchhoff,
explicit central difference with lumped mass, or a static Newton solve). Reads [structure],
[output], dimension, end_time, gravity and coarsen; see structure_fem/README.md for every key.

Without --endpoint it runs standalone (static, or free / loaded vibration). With --endpoint
(`fsi run` passes it for [structure] solver = "fem") it is the structure of a coupled run
(interface/PROTOCOL.md): it connects to the fluid at URL, declares its interface cells (the
hexahedra within structure.interface_depth of the wetted faces), then per exchange sends the
interface nodes' positions and velocities and advances exactly the fluid's window with the
fluid's nodal forces, subcycling at its own stable step, until end_time. [coupling] keys
(timeouts, exchange_every, trace) as in PROTOCOL.md; [output] keys other than its own belong
to the fluid then.

Writes into DIR: structure.xdmf + frames/*.h5 (ParaView), timeseries.csv (watch-point
displacements and energies), summary.json, case.resolved.toml; coupled also
coupling_forces.csv (per exchange: step, t, dt, fluid steps, substeps, total fluid force
applied Fx Fy Fz at full precision) and coupling_trace.csv when [coupling] trace = true.

options:
  --out DIR          output folder (created)
  --set key=value    override a case-file key, e.g. --set structure.element_order=2
  --endpoint URL     couple to the fluid at this ZeroMQ address (tcp://HOST:PORT, ipc:///path)
  --restart DIR      coupled runs: continue the run in DIR from its newest checkpoint (written
                     when the fluid asks, [output] checkpoint_interval; docs/running.md), or
                     that of --restart-at EXCHANGE (the fluid restarts from the same exchange)
  -h, --help         this text
exit status: 0 success, 2 bad input, 1 run-time failure)";

using fsi::Json;
using fsi::fem::ElasticBody;

// Beam-theory references when the body is a box clamped on one face: bending about the
// thinner of the two transverse directions.
void add_cantilever_reference(const ElasticBody& body, Json& s, double f_measured) {
  const auto& c = body.config();
  if (c.geometry.kind != fsi::fem::GeometrySpec::Kind::box || c.fixed.ids.size() != 1 ||
      c.fixed.ids[0] > 5)
    return;
  const int axis = c.fixed.ids[0] / 2;  // the beam axis is normal to the clamped face
  const int t1 = (axis + 1) % 3, t2 = (axis + 2) % 3;
  // Plane strain: bending in the x-z plane, per metre of depth (beam_theory.hpp).
  const fsi::fem::CantileverBeam b =
      c.dimension == 2
          ? fsi::fem::plane_strain_beam(c.geometry.size[axis], c.geometry.size[2 - axis],
                                        c.youngs_modulus, c.poisson_ratio, c.density)
          : fsi::fem::CantileverBeam{c.geometry.size[axis],
                                     std::min(c.geometry.size[t1], c.geometry.size[t2]),
                                     std::max(c.geometry.size[t1], c.geometry.size[t2]),
                                     c.youngs_modulus,
                                     c.poisson_ratio,
                                     c.density};
  const double f_eb = fsi::fem::euler_bernoulli_frequency(b);
  const double f_t = fsi::fem::timoshenko_frequency(b);
  s.set("euler_bernoulli_frequency_hz", f_eb);
  s.set("reference_frequency_hz", f_t);
  s.set("reference",
        std::string(c.dimension == 2 ? "Timoshenko beam in plane strain (E' = E/(1-nu^2), "
                                       "nu' = nu/(1-nu), shear coefficient 10(1+nu')/(12+11nu'), "
                                       "rotary inertia), clamped-free, no self-weight"
                                     : "Timoshenko beam (shear coefficient 10(1+nu)/(12+11nu), "
                                       "rotary inertia), clamped-free, no self-weight"));
  if (f_measured > 0) {
    s.set("frequency_error_vs_reference", f_measured / f_t - 1);
    s.set("frequency_error_vs_euler_bernoulli", f_measured / f_eb - 1);
  }
  if (c.gravity[axis] != 0)
    s.set("reference_note", std::string("gravity acts along the beam: self-weight changes the "
                                        "frequency, which the reference does not include"));
}

// The fluid force of each exchange as the structure applied it: the total (summed in node
// order, the order in which the fluid sums what it sends) at full precision (%.17g, where
// timeseries.csv has 9 digits), so that it can be compared with the fluid's account to
// round-off. One row per exchange, flushed: a run that stops leaves it readable.
class CouplingForceLog {
 public:
  explicit CouplingForceLog(const std::string& path)
      : path_(path), f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw fsi::RunError("cannot write " + path);
    std::fputs("step,t,dt,fluid_steps,substeps,Fx,Fy,Fz\n", f_);
    std::fflush(f_);
  }
  /// A restarted run: the rows up to its checkpoint (`bytes`), then this run's.
  CouplingForceLog(const std::string& path, std::uintmax_t bytes) : path_(path) {
    std::error_code ec;
    if (std::filesystem::file_size(path, ec) < bytes || ec)
      throw fsi::InputError(path + ": shorter than the checkpoint recorded");
    std::filesystem::resize_file(path, bytes, ec);
    f_ = std::fopen(path.c_str(), "a");
    if (!f_) throw fsi::RunError("cannot write " + path);
  }
  long bytes() const { return std::ftell(f_); }
  ~CouplingForceLog() { std::fclose(f_); }
  CouplingForceLog(const CouplingForceLog&) = delete;
  CouplingForceLog& operator=(const CouplingForceLog&) = delete;
  void row(std::uint64_t step, double t, double dt, std::uint32_t fluid_steps, int substeps,
           const double* F) {
    std::fprintf(f_, "%llu,%.17g,%.17g,%u,%d,%.17g,%.17g,%.17g\n",
                 static_cast<unsigned long long>(step), t, dt, fluid_steps, substeps, F[0], F[1],
                 F[2]);
    if (std::fflush(f_) != 0) throw fsi::RunError("cannot write " + path_);
  }

 private:
  std::string path_;
  std::FILE* f_;
};

int run(int argc, char** argv) {
  fsi::fem::MpiSession mpi(argc, argv);
  const auto cl = fsi::parse_command_line(argc, argv, {"--endpoint", "--restart", "--restart-at"});
  // A stop signal is noted from the start (a long static preload included) and ends the run at
  // the next step with its summary (issue 34).
  fsi::install_stop_signals();
  if (cl.help) {
    std::cout << kHelp << "\n";
    return 0;
  }
  // --endpoint makes the run coupled; without it structure_fem runs standalone as always.
  const bool coupled = cl.opts.count("--endpoint") > 0;
  auto c = fsi::CaseFile::load(cl.case_path, cl.overrides);
  ElasticBody body(c);
  fsi::coupling::Settings settings;
  c.mark_used("fluid");
  if (coupled) {
    settings = fsi::coupling::read_settings(c, cl.opts.at("--endpoint"));
    c.mark_used("output");  // structure_fem has read its keys; the others are the fluid's
  } else {
    fsi::coupling::check_coupling_section(c);  // refused here too: a typo is a typo
  }
  const int ckpt_keep = static_cast<int>(c.get_int("output.checkpoint_keep", 2));
  c.require(ckpt_keep >= 0, "output.checkpoint_keep", "must be >= 0 (0: keep all)");
  c.check_all_used();
  const auto& cfg = body.config();
  // A restart reads (and so checks) its checkpoint before anything in the folder is touched.
  fsi::CheckpointMeta ckpt_meta{"structure_fem", fsi::restart_hash(c), 1, 0, 0};
  std::optional<fsi::State> restart;
  if (!cl.restart_dir.empty()) {
    if (!coupled)
      throw fsi::InputError("--restart: structure_fem restarts coupled runs (with --endpoint)");
    const std::int64_t at = fsi::restart_index(cl);
    // One thread (deal.II's limit is set to 1 by MpiSession).
    restart = fsi::read_checkpoint(fsi::find_checkpoint(cl.out_dir, "structure_fem", at), ckpt_meta,
                                   false);
  }
  if (coupled) {
    c.require(cfg.analysis == "dynamic", "structure.analysis",
              "a coupled run is dynamic (\"static\" runs standalone only, without --endpoint)");
    c.require(body.n_interface_cells() > 0, "structure.wetted",
              "a coupled body needs wetted faces: they define its interface cells");
  }

  fsi::make_output_dir(cl.out_dir);
  Json s;
  s.set("program", std::string("structure_fem"));
  s.set("analysis", cfg.analysis);
  s.set("material", cfg.material);
  s.set("element_order", std::int64_t(cfg.geometry.degree));
  s.set("cells", std::int64_t(body.n_cells()));
  s.set("nodes", std::int64_t(body.n_nodes()));
  s.set("dimension", std::int64_t(cfg.dimension));
  s.set("mass_kg", body.mass());
  if (cfg.dimension == 2)
    s.set(fsi::kPerDepthKey,
          std::string("plane strain in the x-z plane: mass_kg, the loads, the fluid forces "
                      "(coupling_forces.csv, max_fluid_force_N) and the energies "
                      "(timeseries.csv) are per metre of depth along y"));
  s.set("interface_nodes", std::int64_t(body.n_interface_nodes()));
  s.set("interface_cells", std::int64_t(body.n_interface_cells()));
  // A failure from here on leaves a summary.json saying why (as fluid_mps does), beside what
  // was written so far.
  try {
    fsi::write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());

    std::vector<std::string> cols = {"t"};
    for (const auto& w : cfg.watch)
      for (const char* ax : {"_ux", "_uy", "_uz"}) cols.push_back(w.name + ax);
    for (const char* e : {"kinetic", "strain", "external_work", "damping_work", "energy_balance"})
      cols.push_back(e);
    fsi::CsvWriter csv = restart ? fsi::CsvWriter(cl.out_dir + "/timeseries.csv", cols,
                                                  restart->integer("run/timeseries_bytes"))
                                 : fsi::CsvWriter(cl.out_dir + "/timeseries.csv", cols);
    auto record = [&](std::vector<double>* watch_out) {
      std::vector<double> row = {body.time()};
      const auto w = body.watch_displacements();
      row.insert(row.end(), w.begin(), w.end());
      const auto e = body.energies();
      row.insert(row.end(), {e.kinetic, e.strain, e.external_work, e.damping_work, e.balance()});
      csv.row(row);
      if (watch_out) *watch_out = w;
    };

    const double t0 = fsi::wall_seconds();

    if (cfg.analysis == "static") {
      const auto r = body.solve_static();
      record(nullptr);
      body.write_frame(cl.out_dir);
      s.set("newton_iterations", std::int64_t(r.iterations));
      s.set("relative_residual", r.residual);
      Json w;
      const auto d = body.watch_displacements();
      for (std::size_t i = 0; i < cfg.watch.size(); ++i)
        w.set(cfg.watch[i].name, std::vector<double>(d.begin() + 3 * i, d.begin() + 3 * i + 3));
      s.set("watch_displacement_m", w);
      s.set("wall_time_s", fsi::wall_seconds() - t0);
      s.set("status", std::string("ok"));
      fsi::write_summary(cl.out_dir, s);
      return 0;
    }

    // ---- dynamic run ----
    s.set("time_step_s", body.stable_time_step());  // at the start; re-estimated as it bends

    // Coupled: handshake with the interface layout (docs/CONVENTIONS.md): the interface nodes
    // and the interface hexahedra in VTK order (plane strain: quadrilaterals, VTK_QUAD); the fluid
    // builds its moving wall cells from them (seed section 3.2, Eq. 29-40). own_dt tells the fluid
    // our nominal (sub)step.
    std::unique_ptr<fsi::coupling::StructureEndpoint> ep;
    std::unique_ptr<CouplingForceLog> force_log;
    fsi::coupling::PeerInfo peer;
    if (coupled) {
      fsi::coupling::InterfaceLayout layout;
      layout.node_count = static_cast<std::uint32_t>(body.n_interface_nodes());
      layout.dimension = static_cast<std::uint32_t>(cfg.dimension);  // 2D: quadrilaterals
      layout.cells = body.interface_cells();
      force_log =
          restart ? std::make_unique<CouplingForceLog>(
                        cl.out_dir + "/coupling_forces.csv",
                        static_cast<std::uintmax_t>(restart->integer("run/coupling_forces_bytes")))
                  : std::make_unique<CouplingForceLog>(cl.out_dir + "/coupling_forces.csv");
      // own_dt: the stable step of the initial state, as the run declared it when it started.
      ep = std::make_unique<fsi::coupling::StructureEndpoint>(
          settings, "structure_fem", body.stable_time_step(), cl.out_dir + "/coupling_trace.csv");
      // keep_window_start / restore_window_start: declared when the case runs the implicit
      // scheme, the loop that goes back on a repeat.
      ep->set_can_repeat(settings.scheme == fsi::coupling::Scheme::implicit);
      if (restart) {
        body.load_state(*restart, cl.out_dir);
        ep->resume(static_cast<std::uint64_t>(restart->integer("run/step")),
                   restart->real("run/time"));
      }
      try {
        peer = ep->handshake(layout);
      } catch (const std::exception& e) {
        ep->fail(e.what());
        throw;
      }
      std::fprintf(stderr,
                   "structure_fem: coupled with %s at %s: %u interface nodes, %u cells, own step "
                   "%.3g s\n",
                   peer.solver.c_str(), settings.endpoint.c_str(), layout.node_count,
                   layout.cell_count(), body.stable_time_step());
    }
    const double end_time = coupled ? settings.end_time : cfg.end_time;

    fsi::Progress progress("structure_fem", end_time);
    std::vector<double> ts;  // every step (coupled: every exchange), for the frequency
    std::vector<std::vector<double>> signal(3 * cfg.watch.size());
    auto sample = [&](const std::vector<double>& w) {
      ts.push_back(body.time());
      for (std::size_t k = 0; k < w.size(); ++k) signal[k].push_back(w[k]);
    };
    double e0 = body.energies().balance();
    double e_scale = std::max(std::abs(e0), 1e-300), drift = 0;
    double next_frame = cfg.frame_interval, next_row = cfg.timeseries_interval;
    std::vector<double> w;
    double step_wall = 0, coupling_wall = 0, max_force = 0, wall_before = 0;
    // The checkpoint the fluid asked for: the state about to be sent (exchange ep->step()).
    auto save_checkpoint = [&]() {
      fsi::State st;
      body.save_state(st);
      st.put_int("run/step", static_cast<std::int64_t>(ep->step()));
      st.put_real("run/time", ep->time());
      st.put("run/figures",
             std::vector<double>{e0, e_scale, drift, next_frame, next_row, step_wall, coupling_wall,
                                 max_force, wall_before + fsi::wall_seconds() - t0});
      st.put("run/sample_t", ts);
      for (std::size_t k = 0; k < signal.size(); ++k)
        st.put("run/sample_" + std::to_string(k), signal[k]);
      st.put_int("run/timeseries_bytes", static_cast<std::int64_t>(csv.bytes()));
      st.put_int("run/coupling_forces_bytes", force_log->bytes());
      ckpt_meta.index = static_cast<std::int64_t>(ep->step());
      ckpt_meta.time = ep->time();
      fsi::write_checkpoint(cl.out_dir, ckpt_meta, std::move(st), ckpt_keep);
    };
    if (restart) {
      const auto& st = *restart;
      const auto& fig = st.get<double>("run/figures", 9);
      e0 = fig[0], e_scale = fig[1], drift = fig[2], next_frame = fig[3], next_row = fig[4];
      step_wall = fig[5], coupling_wall = fig[6], max_force = fig[7], wall_before = fig[8];
      ts = st.get<double>("run/sample_t");
      for (std::size_t k = 0; k < signal.size(); ++k)
        signal[k] = st.get<double>("run/sample_" + std::to_string(k), ts.size());
      std::fprintf(stderr, "structure_fem: restarted at exchange %lld, t = %.9g s\n",
                   static_cast<long long>(st.integer("run/step")), st.real("run/time"));
    } else {
      record(&w);
      sample(w);
      body.write_frame(cl.out_dir);
    }
    const std::size_t n3 = 3 * body.n_interface_nodes();
    std::vector<double> xi(n3), vi(n3), f(n3);
    // What a step leaves in the output (watch signal, rows, frames, progress): after each step,
    // or, with the implicit scheme, once the state is final (the next window's first forces or
    // the fluid's goodbye), since a repeated window takes its state back.
    auto after_step = [&]() {
      w = body.watch_displacements();
      sample(w);
      if (cfg.timeseries_interval == 0 || body.time() >= next_row - 1e-12) {
        record(nullptr);
        const auto en = body.energies();
        e_scale = std::max(e_scale, std::max(en.kinetic + en.strain, std::abs(en.external_work)));
        drift = std::max(drift, std::abs(en.balance() - e0));
        next_row += cfg.timeseries_interval;
      }
      if (cfg.frame_interval > 0 && body.time() >= next_frame - 1e-12) {
        body.write_frame(cl.out_dir);
        next_frame += cfg.frame_interval;
      }
      progress.update(coupled ? std::int64_t(ep->step()) : std::int64_t(body.steps()), body.time());
    };
    const bool implicit = coupled && settings.scheme == fsi::coupling::Scheme::implicit;
    bool pending = false;  // implicit: the state last sent awaits the fluid's verdict
    struct {
      std::uint64_t n = 0;
      double tn = 0, dt = 0, F[3] = {0, 0, 0};
      std::uint32_t fluid_steps = 0;
      int substeps = 0;
    } last;  // the pass that led to the state last sent (its force log row)
    auto commit = [&]() {
      force_log->row(last.n, last.tn, last.dt, last.fluid_steps, last.substeps, last.F);
      max_force = std::max(max_force, std::sqrt(last.F[0] * last.F[0] + last.F[1] * last.F[1] +
                                                last.F[2] * last.F[2]));
      after_step();
      pending = false;
    };
    try {
      for (;;) {
        fsi::throw_if_stopped();  // Ctrl-C / SIGTERM between two steps: summary, one line
        if (implicit) {
          // The implicit scheme (PROTOCOL.md "Implicit windows"): the same exchange, and a
          // window the fluid repeats starts again from the state kept at its start.
          body.interface_positions(xi.data());
          body.interface_velocities(vi.data());
          const double wc = fsi::wall_seconds();
          const double tn = ep->time();
          ep->send_state(xi, vi);
          double dt = 0;
          const bool more = ep->receive_forces(f, dt);
          coupling_wall += fsi::wall_seconds() - wc;
          if (!more || !ep->window_repeated()) {
            if (pending) commit();
            if (!more) break;
            body.keep_window_start();
            last.n = ep->step() - 1, last.tn = tn;
          } else {
            body.restore_window_start();
          }
          last.dt = dt, last.fluid_steps = ep->fluid_steps_last();
          for (int d = 0; d < 3; ++d) last.F[d] = 0;
          for (std::size_t i = 0; i < n3; ++i) last.F[i % 3] += f[i];
          body.set_interface_forces(f.data());
          const double ws = fsi::wall_seconds();
          last.substeps = body.advance(dt);
          step_wall += fsi::wall_seconds() - ws;
          pending = true;
          continue;
        }
        if (coupled) {
          // The staggered explicit step (PROTOCOL.md "Time stepping"; seed Fig. 5): state n out,
          // the forces of the window [T^n, T^n + dt] in, then advance exactly dt with them.
          const std::uint64_t n = ep->step();
          const double tn = ep->time();
          body.interface_positions(xi.data());
          body.interface_velocities(vi.data());
          const double wc = fsi::wall_seconds();
          ep->send_state(xi, vi);
          double dt = 0;
          const bool more = ep->receive_forces(f, dt);
          coupling_wall += fsi::wall_seconds() - wc;
          if (!more) break;  // the fluid ended the run (after our state at end_time)
          double F[3] = {0, 0, 0};
          for (std::size_t i = 0; i < n3; ++i) F[i % 3] += f[i];
          max_force = std::max(max_force, std::sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]));
          body.set_interface_forces(f.data());  // nodal loads (the reaction of Eq. 41), held
          const double ws = fsi::wall_seconds();
          const int substeps = body.advance(dt);
          step_wall += fsi::wall_seconds() - ws;
          force_log->row(n, tn, dt, ep->fluid_steps_last(), substeps, F);
        } else {
          if (!(body.time() < cfg.end_time * (1 - 1e-12))) break;
          const double h = std::min(body.stable_time_step(), cfg.end_time - body.time());
          const double ws = fsi::wall_seconds();
          body.advance(h);
          step_wall += fsi::wall_seconds() - ws;
        }
        after_step();
        if (coupled && ep->checkpoint_requested()) save_checkpoint();
      }
      if (coupled) ep->goodbye();
    } catch (const std::exception& e) {
      if (ep) ep->fail(e.what());  // the fluid learns why at once, not after its timeout
      throw;
    }
    if (cfg.frame_interval == 0) body.write_frame(cl.out_dir);

    // First frequency from the watch signal with the largest swing.
    double best_amp = 0, freq = 0;
    int periods = 0;
    std::string which;
    for (std::size_t k = 0; k < signal.size(); ++k) {
      const auto [lo, hi] = std::minmax_element(signal[k].begin(), signal[k].end());
      if (*hi - *lo > best_amp) {
        best_amp = *hi - *lo;
        const auto est = fsi::fem::crossing_frequency(ts, signal[k]);
        freq = est.frequency;
        periods = est.periods;
        which = cfg.watch[k / 3].name + (k % 3 == 0 ? "_ux" : k % 3 == 1 ? "_uy" : "_uz");
      }
    }
    s.set("steps", std::int64_t(body.steps()));
    s.set("end_time_s", body.time());
    // Every segment of a restarted run.
    s.set("wall_time_s", wall_before + fsi::wall_seconds() - t0);
    s.set("restarted", restart.has_value());
    s.set("wall_time_per_step_ms", 1e3 * step_wall / std::max<long>(1, body.steps()));
    s.set("energy_drift", drift / e_scale);
    if (!which.empty()) {
      s.set("frequency_signal", which);
      s.set("frequency_periods", std::int64_t(periods));
      s.set("first_frequency_hz", periods >= 2 ? Json::Value(freq) : Json::Value(nullptr));
      s.set("amplitude_m", 0.5 * best_amp);
    }
    if (coupled) {
      // Where an exchange's time goes: the structure's own steps vs the coupling (send, wait
      // for and receive the fluid's forces, which includes the fluid's own computing time).
      const auto st = ep->stats();
      const auto exchanges = static_cast<std::int64_t>(ep->step());
      const double per = 1e3 / double(std::max<std::int64_t>(1, exchanges));
      s.set("fluid_solver", peer.solver);
      s.set("endpoint", settings.endpoint);
      s.set("exchanges", exchanges);
      s.set("end_time_reached", ep->time());
      s.set("max_fluid_force_N", max_force);
      s.set("structure_wall_per_exchange_ms", step_wall * per);
      s.set("coupling_wall_per_exchange_ms", coupling_wall * per);
      s.set("coupling_wait_s", st.wait_s);
      s.set("coupling_bytes_sent", static_cast<std::int64_t>(st.bytes_sent));
      s.set("coupling_bytes_received", static_cast<std::int64_t>(st.bytes_received));
    }
    add_cantilever_reference(body, s, periods >= 2 ? freq : 0.0);
    s.set("status", std::string("ok"));
    fsi::write_summary(cl.out_dir, s);
    return 0;
  } catch (const std::exception& e) {
    s.set("status", std::string("failed: ") + e.what());
    fsi::write_summary(cl.out_dir, s);
    throw;
  }
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("structure_fem", run, argc, argv); }
