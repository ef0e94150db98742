// structure_fem: the finite-element structure solver, standalone (a static solve or a free /
// loaded vibration of the elastic body). The coupled run drives the same ElasticBody over
// ZeroMQ. Usage: structure_fem CASE.toml --out DIR [--set key=value ...]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "structure_fem/beam_theory.hpp"
#include "structure_fem/discretization.hpp"
#include "structure_fem/elastic_body.hpp"
#include "structure_fem/frequency.hpp"

namespace {

const char* kHelp = R"(usage: structure_fem CASE.toml --out DIR [--set section.key=value ...]

Finite-element elastic body (deal.II, Q1/Q2 hexahedra, linear elastic or St. Venant-Kirchhoff,
explicit central difference with lumped mass, or a static Newton solve). Reads [structure],
[output], end_time, gravity and coarsen; see structure_fem/README.md for every key.

Writes into DIR: structure.xdmf + frames/*.h5 (ParaView), timeseries.csv (watch-point
displacements and energies), summary.json, case.resolved.toml.

options:
  --out DIR          output folder (created)
  --set key=value    override a case-file key, e.g. --set structure.element_order=2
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
  fsi::fem::CantileverBeam b{c.geometry.size[axis],
                             std::min(c.geometry.size[t1], c.geometry.size[t2]),
                             std::max(c.geometry.size[t1], c.geometry.size[t2]),
                             c.youngs_modulus,
                             c.poisson_ratio,
                             c.density};
  const double f_eb = fsi::fem::euler_bernoulli_frequency(b);
  const double f_t = fsi::fem::timoshenko_frequency(b);
  s.set("euler_bernoulli_frequency_hz", f_eb);
  s.set("reference_frequency_hz", f_t);
  s.set("reference", std::string("Timoshenko beam (shear coefficient 10(1+nu)/(12+11nu), "
                                 "rotary inertia), clamped-free, no self-weight"));
  if (f_measured > 0) {
    s.set("frequency_error_vs_reference", f_measured / f_t - 1);
    s.set("frequency_error_vs_euler_bernoulli", f_measured / f_eb - 1);
  }
  if (c.gravity[axis] != 0)
    s.set("reference_note", std::string("gravity acts along the beam: self-weight changes the "
                                        "frequency, which the reference does not include"));
}

int run(int argc, char** argv) {
  fsi::fem::MpiSession mpi(argc, argv);
  const auto cl = fsi::parse_command_line(argc, argv, {"--endpoint"});
  if (cl.help) {
    std::cout << kHelp << "\n";
    return 0;
  }
  // `fsi run` passes --endpoint to the structure of a coupled scene. The coupling of this
  // solver (ElasticBody to fsi::coupling::StructureEndpoint) is not wired yet: say so plainly
  // rather than run uncoupled while the fluid waits.
  if (cl.opts.count("--endpoint"))
    throw fsi::InputError("--endpoint " + cl.opts.at("--endpoint") +
                          ": coupled runs of structure_fem are not connected yet; it runs "
                          "standalone (static or free/loaded vibration) only");
  auto c = fsi::CaseFile::load(cl.case_path, cl.overrides);
  ElasticBody body(c);
  c.mark_used("fluid");
  c.mark_used("coupling");
  c.check_all_used();
  const auto& cfg = body.config();

  fsi::make_output_dir(cl.out_dir);
  fsi::write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());

  std::vector<std::string> cols = {"t"};
  for (const auto& w : cfg.watch)
    for (const char* ax : {"_ux", "_uy", "_uz"}) cols.push_back(w.name + ax);
  for (const char* e : {"kinetic", "strain", "external_work", "damping_work", "energy_balance"})
    cols.push_back(e);
  fsi::CsvWriter csv(cl.out_dir + "/timeseries.csv", cols);
  auto record = [&](std::vector<double>* watch_out) {
    std::vector<double> row = {body.time()};
    const auto w = body.watch_displacements();
    row.insert(row.end(), w.begin(), w.end());
    const auto e = body.energies();
    row.insert(row.end(), {e.kinetic, e.strain, e.external_work, e.damping_work, e.balance()});
    csv.row(row);
    if (watch_out) *watch_out = w;
  };

  Json s;
  s.set("program", std::string("structure_fem"));
  s.set("analysis", cfg.analysis);
  s.set("material", cfg.material);
  s.set("element_order", std::int64_t(cfg.geometry.degree));
  s.set("cells", std::int64_t(body.n_cells()));
  s.set("nodes", std::int64_t(body.n_nodes()));
  s.set("mass_kg", body.mass());
  s.set("interface_nodes", std::int64_t(body.n_interface_nodes()));
  s.set("interface_cells", std::int64_t(body.n_interface_cells()));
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
    fsi::write_summary(cl.out_dir, s);
    return 0;
  }

  // ---- dynamic run ----
  s.set("time_step_s", body.stable_time_step());  // at the start; re-estimated as it bends
  fsi::Progress progress("structure_fem", cfg.end_time);
  std::vector<double> ts;  // every step, for the frequency
  std::vector<std::vector<double>> signal(3 * cfg.watch.size());
  auto sample = [&](const std::vector<double>& w) {
    ts.push_back(body.time());
    for (std::size_t k = 0; k < w.size(); ++k) signal[k].push_back(w[k]);
  };
  const double e0 = body.energies().balance();
  double e_scale = std::max(std::abs(e0), 1e-300), drift = 0;
  double next_frame = cfg.frame_interval, next_row = cfg.timeseries_interval;
  std::vector<double> w;
  record(&w);
  sample(w);
  body.write_frame(cl.out_dir);
  double step_wall = 0;
  while (body.time() < cfg.end_time * (1 - 1e-12)) {
    const double h = std::min(body.stable_time_step(), cfg.end_time - body.time());
    const double ws = fsi::wall_seconds();
    body.advance(h);
    step_wall += fsi::wall_seconds() - ws;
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
    progress.update(body.steps(), body.time());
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
  s.set("wall_time_s", fsi::wall_seconds() - t0);
  s.set("wall_time_per_step_ms", 1e3 * step_wall / std::max<long>(1, body.steps()));
  s.set("energy_drift", drift / e_scale);
  if (!which.empty()) {
    s.set("frequency_signal", which);
    s.set("frequency_periods", std::int64_t(periods));
    s.set("first_frequency_hz", periods >= 2 ? Json::Value(freq) : Json::Value(nullptr));
    s.set("amplitude_m", 0.5 * best_amp);
  }
  add_cantilever_reference(body, s, periods >= 2 ? freq : 0.0);
  fsi::write_summary(cl.out_dir, s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("structure_fem", run, argc, argv); }
