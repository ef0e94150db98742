// fluid_mps: the explicit multi-resolution MPS fluid solver with ghost-cell walls. Runs on its own
// for scenes without a structure (hydrostatic tank, dam break), or coupled to a structure solver
// over ZeroMQ when the case has a [structure] section or --endpoint is given (CouplingDriver:
// the structure's interface hexahedra become a moving wall body, seed section 4.2). Reads one
// TOML case file, writes frames, timeseries.csv, summary.json and case.resolved.toml into --out.
#include <mpi.h>
#include <omp.h>

#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "coupling_driver.hpp"
#include "fsi/case_file.hpp"
#include "fsi/checkpoint.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi/point_frames.hpp"
#include "fsi/stop_signal.hpp"
#include "mps/draft_probe.hpp"
#include "mps/entry_surface_probe.hpp"
#include "mps/mpi_domain.hpp"
#include "mps/probes.hpp"
#include "mps/scene.hpp"
#include "mps/scheme.hpp"
#include "rank_crew.hpp"

namespace {

// Ctrl-C / SIGTERM (fsi run passes them on): stop at the next step through the error path, so
// that the summary says why, the last frame is written and the structure is told. The one piece
// of process state a signal handler may touch.

const char* kHelp = R"(usage: fluid_mps CASE.toml --out DIR [--set key=value ...] [--endpoint URL]
                [--restart DIR [--restart-at INDEX]]

Explicit multi-resolution MPS (Zheng et al. 2023, sections 2-4.1) with multi-resolution
ghost-cell walls. Runs the scene in CASE.toml until end_time and writes into DIR:
  particles.xdmf + particles/frame_*.h5   particle frames for ParaView (position, velocity,
                                          pressure, number_density, level, free_surface)
  walls.xdmf + walls/frame_*.h5           ghost cells (wall id, volume, force)
  timeseries.csv                          t, dt, energy, wall forces, the scene's figures
  summary.json                            wall time, steps, pair evaluations/s, the figures
  case.resolved.toml                      the case with all --set overrides applied
dimension = 2 (a plane scene in the x-z plane, z up, every y = 0): masses, volumes, energies
and the Eq. 41 wall forces (timeseries.csv force_*, kinetic_energy; summary.json walls,
water_weight_N) are per metre of depth (N/m, m^2, kg/m, J/m); summary.json says so in
"dimension" and "per_metre_of_depth".
Coupled (a [structure] section, or --endpoint): binds the endpoint, takes the structure's
interface hexahedra (2D: quadrilaterals, forces per metre of depth) as a moving wall ("structure"; [fluid] interface_condition = "no_slip"
(default) or "slip"), exchanges every [coupling] exchange_every steps (interface/PROTOCOL.md).
Adds forces_sent.csv (the total force sent per exchange), coupling_trace.csv ([coupling]
trace = true) and the coupling figures in summary.json; output.analysis = "floating" measures
the body's draft against Archimedes (draft_m, draft_expected_m in summary.json);
output.analysis = "water_entry" the free surface a falling body meets (water_entry_surface).
Options:
  --out DIR            output folder (default out/<case name>)
  --set key=value      override a case key, e.g. --set coarsen=2 --set fluid.sound_speed=30
  --endpoint URL       ZeroMQ endpoint to bind (default [coupling] endpoint); implies coupled
  --restart DIR        continue the run in DIR from its newest checkpoint (DIR/checkpoints,
                       written every [output] checkpoint_interval s and on SIGTERM / Ctrl-C);
                       --set end_time=... extends a finished run (docs/running.md)
  --restart-at INDEX   the checkpoint of that step (exchange, coupled) instead of the newest
  -h, --help           this text
Every case key is documented in fluid_mps/README.md and (coupled runs) fluid_mps/COUPLING.md.
OMP_NUM_THREADS sets the thread count.
Exit status: 0 success, 2 bad input, 1 run-time failure (NaN, particle leaving the domain, the
structure failed or went silent).
)";

void write_frames(fsi::PointFrameWriter& pw, const mps::Solver& s) {
  const auto& p = s.particles();
  const std::size_t n = p.size();
  std::vector<double> pos(3 * n);
  std::vector<fsi::PointField> f = {{"velocity", 3, std::vector<double>(3 * n)},
                                    {"pressure", 1, p.p},
                                    {"number_density", 1, p.n},
                                    {"level", 1, std::vector<double>(n)},
                                    {"free_surface", 1, std::vector<double>(n)},
                                    {"spacing", 1, p.l}};
  for (std::size_t i = 0; i < n; ++i) {
    pos[3 * i] = p.x[i], pos[3 * i + 1] = p.y[i], pos[3 * i + 2] = p.z[i];
    f[0].data[3 * i] = p.vx[i], f[0].data[3 * i + 1] = p.vy[i], f[0].data[3 * i + 2] = p.vz[i];
    f[3].data[i] = p.level[i];
    f[4].data[i] = p.surface[i];
  }
  pw.write(s.time(), pos, f);
}

void write_cells(fsi::PointFrameWriter& cw, const mps::Solver& s) {
  const auto& c = s.cells();
  const std::size_t n = c.size();
  std::vector<double> pos(3 * n);
  std::vector<fsi::PointField> f = {
      {"wall", 1, std::vector<double>(n)}, {"volume", 1, c.volume}, {"force", 3, s.cell_forces()}};
  if (f[2].data.size() != 3 * n) f[2].data.assign(3 * n, 0.0);
  for (std::size_t q = 0; q < n; ++q) {
    pos[3 * q] = c.x[q], pos[3 * q + 1] = c.y[q], pos[3 * q + 2] = c.z[q];
    f[0].data[q] = c.wall[q];
  }
  cw.write(s.time(), pos, f);
}

double cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_utime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec) +
         double(ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_stime.tv_usec);
}

// The next tick of an output clock (rows, frames) after the step that reached time t: the
// clock's next multiple of dt above t. A few additions first, as the clock always advanced (the
// same sums give the same rows and frames as before); an interval below the resolution of t
// (1e-20 s at t = 0.1 s: adding it changes nothing) or far behind the step would spin here for
// ever, so then the clock jumps to the first multiple above t, or just past t (every step).
// dt <= 0: never (the callers handle 0 as "every step" / "first and last only").
double advance_clock(double next, double t, double dt) {
  if (!(dt > 0)) return 1e300;
  for (int k = 0; k < 64 && next <= t; ++k) next += dt;
  if (next > t) return next;
  double n = dt * (std::floor(t / dt) + 1.0);
  if (!(n > t) || !std::isfinite(n)) n = std::nextafter(t, HUGE_VAL);
  return n;
}

std::string dir_of(const std::string& path) {
  const auto k = path.find_last_of('/');
  return k == std::string::npos ? "." : path.substr(0, k);
}

std::string num(double v, int precision = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", precision, v);
  return b;
}

// A duration for the plan: "40 s", "12 min", "3.1 h", "2.4 days", "3.2 years".
std::string duration(double s) {
  if (s < 120) return num(s, 2) + " s";
  if (s < 7200) return num(s / 60, 2) + " min";
  if (s < 2 * 86400) return num(s / 3600, 2) + " h";
  if (s < 730 * 86400) return num(s / 86400, 2) + " days";
  return num(s / (365.25 * 86400), 2) + " years";
}

// The run's size, judged before anything is written: what fluid_mps prints as its plan, and
// what [limits] refuses.
struct Plan {
  double particles = 0, cells = 0;
  double dt = 0;              // the first step's (Solver::stable_dt: CFL, viscous limit, dt_max)
  std::string dt_key;         // the key that sets it
  double steps = 0;           // end_time / dt, from t = 0 (a restart: from its checkpoint)
  double bytes = 0;           // as the scene's memory check estimates it (scene.cc)
  double cost_per_pstep = 0;  // s per particle and step, one thread
  double eta_s = 0;
};

// CPU seconds per particle and step on one thread: the recorded runs of cases/*/results (one
// thread, a 2-vCPU VM) give 3.9-5.2 us in 3D and 0.9-1.5 us in 2D with the seed's scheme, about
// twice that with the enhanced one. The upper ends, so that the ETA is rather long than short.
double cost_per_particle_step(const mps::SolverParams& prm) {
  const bool heavy = mps::scheme_name(prm) != "seed";
  return (prm.dimension.plane() ? 1.5e-6 : 5.2e-6) * (heavy ? 2.0 : 1.0);
}

Plan make_plan(const mps::Solver& s, double end_time, double t0) {
  const auto& prm = s.params();
  Plan p;
  p.particles = static_cast<double>(s.particles().size());
  p.cells = static_cast<double>(s.cells().size());
  p.dt = s.stable_dt();
  // Which of the three limits of Solver::stable_dt sets the step, for the message.
  const double l = *std::min_element(s.spacings().begin(), s.spacings().end());
  const double acoustic = prm.cfl * l / prm.sound_speed;
  const double viscous = prm.viscosity > 0 ? prm.viscous_number * l * l / prm.viscosity : HUGE_VAL;
  p.dt_key = prm.dt_max <= std::min(acoustic, viscous) ? "fluid.dt_max"
             : viscous < acoustic                      ? "fluid.viscosity"
                                                       : "fluid.sound_speed";
  p.steps = std::max(0.0, end_time - t0) / p.dt;
  // scene.cc's figures (kBytesPerParticle, kBytesPerCell): twice the peak resident size measured.
  p.bytes = 1500.0 * p.particles + 900.0 * p.cells;
  p.cost_per_pstep = cost_per_particle_step(prm);
  p.eta_s = p.steps * p.particles * p.cost_per_pstep / std::max(1, omp_get_max_threads());
  return p;
}

// The fastest a moving wall of the case goes: translate |v|, oscillate |A| 2 pi f, table the
// largest |ds/dt| of its interpolant (sampled); `key` the wall's velocity key.
double wall_speed(const fsi::CaseFile& cf, const mps::Scene& scene, std::string& key) {
  double vmax = 0.0;
  std::size_t m = 0;
  for (std::size_t w = 0; w < cf.count("fluid.wall"); ++w) {
    const std::string k = "fluid.wall[" + std::to_string(w) + "]";
    const std::string motion = cf.get_string(k + ".motion", "none");
    if (motion == "none") continue;
    if (m >= scene.motions.size()) break;
    const mps::PrescribedMotion& pm = scene.motions[m++];
    double v = 0.0;
    std::string vk = k + ".velocity";
    if (motion == "translate") {
      v = std::sqrt(pm.velocity[0] * pm.velocity[0] + pm.velocity[1] * pm.velocity[1] +
                    pm.velocity[2] * pm.velocity[2]);
    } else if (motion == "oscillate") {
      v = 2.0 * M_PI * pm.frequency *
          std::sqrt(pm.amplitude[0] * pm.amplitude[0] + pm.amplitude[1] * pm.amplitude[1] +
                    pm.amplitude[2] * pm.amplitude[2]);
      vk = k + ".amplitude";
    } else if (pm.table) {
      for (int q = 0; q <= 2000; ++q)
        v = std::max(v, std::abs(pm.table->at(scene.end_time * q / 2000.0).v));
      vk = k + ".table";
    }
    if (v > vmax) vmax = v, key = vk;
  }
  return vmax;
}

// [limits] (docs/case_keys.md): a scene beyond reason is refused before it runs, naming the key
// to change, instead of running for years, at a Mach number no weakly compressible fluid has, or
// with a handful of particles. Every rank judges the same case alike (no rank runs alone).
void check_limits(const fsi::CaseFile& cf, const mps::Scene& scene, bool coupled) {
  const mps::Solver& s = *scene.solver;
  const auto& prm = s.params();
  const auto limit = [&](const std::string& name, double fallback) {
    return cf.get_positive("limits." + name, fallback);
  };
  const auto named = [&](const std::string& name, double v, const std::string& unit) {
    return "limits." + name + " = " + num(v, 6) + unit +
           (cf.has("limits." + name) ? "" : " (the default)");
  };
  const std::string co = cf.get_double("coarsen", 1.0) != 1.0
                             ? " (coarsen " + num(cf.get_double("coarsen", 1.0)) + " applied)"
                             : "";

  const double min_particles = limit("min_particles", 10);
  const double n = static_cast<double>(s.particles().size());
  if (n < min_particles) {
    const std::string key = cf.has("coarsen") ? "coarsen" : "fluid.region[0].spacing";
    throw fsi::InputError(cf.where(key) + ": the fluid has " + num(n, 6) + " particles" + co +
                          ", fewer than " + named("min_particles", min_particles, "") +
                          ": too few to resolve any flow; refine the spacing (" + key +
                          ") or lower the limit");
  }
  const auto& g = prm.gravity;
  const double gnorm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const double max_g = limit("max_gravity", 1000.0);
  cf.require(gnorm <= max_g, "gravity",
             "|g| = " + num(gnorm) + " m/s^2 is above " + named("max_gravity", max_g, " m/s^2") +
                 " (about 100 g): is it the right unit? raise the limit to run it");
  // Water with no wall at all falls out of the domain at its first steps (the default domain
  // is the water's extent): a missing tank, not a scene.
  if (!coupled && s.cells().size() == 0 && gnorm > 0)
    throw fsi::InputError(cf.path() +
                          ": [[fluid.wall]]: no wall given, and gravity pulls the water out of "
                          "the domain at once: add a tank (shape = \"tank\") or set gravity = "
                          "[0.0, 0.0, 0.0]");
  // Mach number of what the case makes move: a region's initial velocity, a wall's motion.
  const double max_mach = limit("max_mach", 5.0);
  const auto mach_check = [&](double v, const std::string& key) {
    cf.require(v <= max_mach * prm.sound_speed, key,
               "|v| = " + num(v) + " m/s is Mach " + num(v / prm.sound_speed) +
                   " against fluid.sound_speed = " + num(prm.sound_speed) + " m/s, above " +
                   named("max_mach", max_mach, "") +
                   ": a weakly compressible fluid needs |v| below c/10; raise fluid.sound_speed "
                   "to 10 |v| or lower the speed");
  };
  for (std::size_t r = 0; r < cf.count("fluid.region"); ++r) {
    const std::string k = "fluid.region[" + std::to_string(r) + "].velocity";
    if (!cf.has(k)) continue;
    const auto v = cf.get_doubles(k);
    double v2 = 0.0;
    for (double c : v) v2 += c * c;
    mach_check(std::sqrt(v2), k);
  }
  std::string wall_key;
  const double vw = wall_speed(cf, scene, wall_key);
  if (vw > 0) mach_check(vw, wall_key);

  const Plan p = make_plan(s, scene.end_time, 0.0);
  const double max_steps = limit("max_steps", 1e8);
  const std::string steps_what = "about " + num(p.steps) + " steps (end_time " +
                                 num(scene.end_time) + " s / dt " + num(p.dt) + " s, set by " +
                                 p.dt_key + ")";
  cf.require(p.steps <= max_steps, p.dt_key,
             steps_what + ", more than " + named("max_steps", max_steps, "") +
                 ": shorten end_time, enlarge the step or raise the limit");
  const double max_hours = limit("max_eta_hours", 720.0);
  cf.require(p.eta_s <= 3600.0 * max_hours, p.dt_key,
             steps_what + " of " + num(p.particles, 6) + " particles take about " +
                 duration(p.eta_s) + " on " + std::to_string(omp_get_max_threads()) +
                 " thread(s), more than " + named("max_eta_hours", max_hours, " h") +
                 ": shorten end_time, coarsen, enlarge the step or raise the limit");
}

void print_plan(const mps::Solver& s, double end_time, double t0, int ranks) {
  const Plan p = make_plan(s, end_time, t0);
  const int threads = omp_get_max_threads();
  std::printf(
      "fluid_mps: plan: %s particles (%dD, %zu level%s), %s ghost cells; dt %s s (set by %s), "
      "about %s steps to t = %s s; memory about %s MB; ETA about %s on %d thread%s%s "
      "(%s us per particle and step)\n",
      num(p.particles, 6).c_str(), s.params().dimension.d, s.spacings().size(),
      s.spacings().size() == 1 ? "" : "s", num(p.cells, 6).c_str(), num(p.dt).c_str(),
      p.dt_key.c_str(), num(p.steps).c_str(), num(end_time).c_str(), num(p.bytes / 1e6).c_str(),
      duration(p.eta_s).c_str(), threads, threads == 1 ? "" : "s",
      ranks > 1 ? (", " + std::to_string(ranks) + " ranks").c_str() : "",
      num(1e6 * p.cost_per_pstep, 2).c_str());
  std::fflush(stdout);
}

int run(int argc, char** argv) {
  const auto cl = fsi::parse_command_line(argc, argv, {"--endpoint", "--restart", "--restart-at"});
  if (cl.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  auto cf = fsi::CaseFile::load(cl.case_path, cl.overrides);
  auto scene = mps::build_scene(cf);
  auto& s = *scene.solver;

  // ---- coupling: a [structure] section (or an explicit endpoint) makes the run coupled ----
  const bool coupled = cf.has("structure") || cl.opts.count("--endpoint");
  // A plane scene couples through the wire protocol's 2D form (interface/PROTOCOL.md v3:
  // quadrilateral interface cells; the handshake refuses a structure of the other dimension).
  const bool plane = s.params().dimension.plane();
  fsi::coupling::Settings settings;
  if (coupled)
    settings = fsi::coupling::read_settings(
        cf, cl.opts.count("--endpoint") ? cl.opts.at("--endpoint") : std::string());
  const std::string icond = cf.get_string("fluid.interface_condition", "no_slip");
  cf.require(icond == "no_slip" || icond == "slip", "fluid.interface_condition",
             "choose \"no_slip\" (v_c = the structure's velocity) or \"slip\" (Eq. 35)");

  // ---- [output] ----
  const std::string analysis = cf.get_string("output.analysis", "none");
  cf.require(analysis == "none" || analysis == "hydrostatic" || analysis == "dam_break" ||
                 analysis == "floating" || analysis == "water_entry",
             "output.analysis",
             "choose \"none\", \"hydrostatic\", \"dam_break\", \"floating\" or \"water_entry\"");
  cf.require((analysis != "floating" && analysis != "water_entry") || coupled, "output.analysis",
             "\"" + analysis + "\" needs a structure ([structure] section)");
  const double frame_dt = cf.get_double("output.frame_interval", scene.end_time / 20.0);
  cf.require(frame_dt >= 0.0, "output.frame_interval", "must be >= 0 (0: first and last only)");
  const double log_dt = cf.get_double("output.log_interval", scene.end_time / 1000.0);
  cf.require(log_dt >= 0.0, "output.log_interval", "must be >= 0 (0: every step)");
  const double avg_frac = cf.get_positive("output.average_last", 0.1);
  cf.require(avg_frac <= 1.0, "output.average_last", "must be a fraction in (0, 1]");
  std::optional<mps::HydrostaticProbe> hydro;
  std::optional<mps::DamBreakProbe> dam;
  s.compute_number_density();  // n and the free-surface flags of the initial state for frame 0
  if (analysis == "hydrostatic") hydro.emplace(s, (1.0 - avg_frac) * scene.end_time);
  if (analysis == "dam_break") {
    dam.emplace(s, cf.get_positive("output.length_scale"));
    for (std::size_t r = 0; r < cf.count("output.reference"); ++r) {
      const std::string k = "output.reference[" + std::to_string(r) + "]";
      std::string file = cf.get_string(k + ".file");
      if (file.empty() || file[0] != '/') file = dir_of(cf.path()) + "/" + file;
      std::error_code ec;
      const auto canon = std::filesystem::weakly_canonical(std::filesystem::absolute(file), ec);
      if (!ec) file = canon.string();
      try {
        dam->add_reference(cf.get_string(k + ".name"), file);
      } catch (const fsi::InputError& e) {
        throw fsi::InputError(cf.where(k + ".file") + ": " + e.what());
      }
    }
  }
  // The reference curves are the surge front's: without its analysis nothing reads them, which
  // check_all_used would only call an unknown key.
  if (analysis != "dam_break" && cf.count("output.reference") > 0)
    throw fsi::InputError(cf.where("output.reference[0].name") +
                          ": [[output.reference]]: reference curves are compared with the "
                          "surge front of output.analysis = \"dam_break\", and this case has "
                          "output.analysis = \"" +
                          analysis + "\": set the analysis or remove the table");
  std::optional<mps::DraftProbe> draft;
  double draft_expected = 0.0;
  if (analysis == "floating") {
    // Archimedes for an upright body with vertical sides: draft = rho_b / rho_w x height.
    draft.emplace(cf.get_positive("output.surface_margin",
                                  2.0 * s.params().radius_factor *
                                      *std::max_element(s.spacings().begin(), s.spacings().end())),
                  (1.0 - avg_frac) * scene.end_time);
    draft_expected = cf.get_positive("structure.density") / s.params().density;  // x height
  }
  // The surface the body meets (entry_surface_probe.hpp): the body's cells reach the particles
  // within the finest kernel radius.
  std::optional<mps::EntrySurfaceProbe> entry;
  if (analysis == "water_entry")
    entry.emplace(s.params().radius_factor *
                  *std::min_element(s.spacings().begin(), s.spacings().end()));
  // Particles inside the structure's cells, counted every step (probes.hpp PenetrationProbe).
  const bool check_penetration = cf.get_bool("output.check_penetration", false);
  cf.require(!check_penetration || coupled, "output.check_penetration",
             "needs a structure ([structure] section)");
  std::optional<mps::PenetrationProbe> penetration;
  if (check_penetration) penetration.emplace();
  // Checkpoints (docs/running.md): the complete state every checkpoint_interval simulated
  // seconds, the newest checkpoint_keep of them kept.
  const double ckpt_dt = cf.get_double("output.checkpoint_interval", 0.0);
  cf.require(ckpt_dt >= 0.0, "output.checkpoint_interval", "must be >= 0 (0: no checkpoints)");
  const long ckpt_keep = cf.get_int("output.checkpoint_keep", 2);
  cf.require(ckpt_keep >= 0, "output.checkpoint_keep", "must be >= 0 (0: keep all)");
  cf.require(!coupled || ckpt_keep != 1, "output.checkpoint_keep",
             "a coupled run keeps at least 2: a crash can leave the structure one checkpoint "
             "ahead of the fluid, and the pair to restart from is then the one before");
  cf.mark_used("structure");
  if (!coupled) fsi::coupling::check_coupling_section(cf);  // typos there are refused too
  // A zone that follows the coupled structure has nothing to follow in a run without one (the
  // refinement stage used to fail at its first step, exit 1).
  for (std::size_t z = 0; z < s.params().refinement_zones.size(); ++z)
    if (!coupled && s.params().refinement_zones[z].body == "structure") {
      const std::string k = "fluid.refinement_zone[" + std::to_string(z) + "].body";
      cf.require(false, k,
                 "follows the coupled structure, and this run has none (no [structure] "
                 "section, no --endpoint): follow a moving wall of the case or give a box (min, "
                 "max)");
    }
  // Keys of a scheme that is off would be silently ignored. Checked here, not in build_scene:
  // the unit tests sweep the shifting forms with one list of overrides.
  {
    const auto& prm = s.params();
    const auto off = [&](const std::string& key, const std::string& scheme_key,
                         const std::string& why) {
      cf.require(!cf.has(key), key,
                 why + ", and " + scheme_key +
                     " = \"none\" turns it off: remove the key or "
                     "choose a " +
                     scheme_key.substr(6));
    };
    if (prm.density_diffusion == mps::SolverParams::DensityDiffusion::None)
      off("fluid.diffusion_delta", "fluid.density_diffusion", "delta scales the density diffusion");
    if (prm.shifting == mps::SolverParams::Shifting::None)
      for (const char* k :
           {"fluid.shifting_floor", "fluid.shifting_coefficient", "fluid.shifting_max"})
        off(k, "fluid.shifting", "it sets the particle shifting");
  }
  cf.check_all_used();
  check_limits(cf, scene, coupled);

  // ---- several ranks (mpirun -n N fluid_mps): the water in slabs, one per rank
  // (mpi_domain.hpp); rank 0 runs everything below, the others follow it (rank_crew.hpp) ----
  int ranks = 1;
  {
    int on = 0;
    MPI_Initialized(&on);
    if (on) MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
  // Ctrl-C / SIGTERM (mpirun passes them to every rank): noted, and acted on by rank 0 between
  // two steps; the other ranks go on following it to the end (so that the summary is written).
  // (fsi/stop_signal.hpp: SIGINT, SIGTERM and SIGHUP, a closed terminal, alike.)
  fsi::install_stop_signals();
  std::unique_ptr<mps::MpiDomain> domain;
  std::unique_ptr<mps::RankCrew> crew;
  if (ranks > 1) {
    const std::string later =
        ": not on several ranks yet (run without mpirun, or with mpirun -n 1)";
    cf.require(ckpt_dt == 0.0, "output.checkpoint_interval", "checkpoints" + later);
    // Its gradient sweep reads the neighbours' <grad rho>, which the halo does not carry.
    cf.require(s.params().density_diffusion != mps::SolverParams::DensityDiffusion::Antuono,
               "fluid.density_diffusion", "\"antuono\"" + later);
    if (!cl.restart_dir.empty()) throw fsi::InputError("--restart" + later);
    domain = std::make_unique<mps::MpiDomain>(MPI_COMM_WORLD, s);
    crew = std::make_unique<mps::RankCrew>(*domain, scene, cpu_seconds);
    if (domain->rank() != 0) return crew->follow();
  }
  // Output reads every particle: on several ranks, gathered into rank 0's solver first.
  const auto with_all = [&](auto&& fn) {
    if (crew)
      crew->gathered(fn);
    else
      fn();
  };
  fsi::CheckpointMeta ckpt_meta{"fluid_mps", fsi::restart_hash(cf), omp_get_max_threads(), 0, 0};
  // A restart reads (and so checks) its checkpoint before anything in the folder is touched.
  std::optional<fsi::State> restart;
  if (!cl.restart_dir.empty()) {
    const std::int64_t at = fsi::restart_index(cl);
    // Results depend on the thread count (the per-thread Eq. 41 force sums): same count only.
    const std::string file = fsi::find_checkpoint(cl.out_dir, "fluid_mps", at);
    restart = fsi::read_checkpoint(file, ckpt_meta, true);
    // An end_time before the checkpoint would "continue" a run backwards: the loop ran no step
    // and the finished run's summary was rewritten.
    const double t_ckpt = restart->real("meta/time");
    if (scene.end_time < t_ckpt * (1 - 1e-12))
      throw fsi::InputError(cf.where("end_time") + ": end_time = " + num(scene.end_time, 9) +
                            " s lies before the checkpoint's t = " + num(t_ckpt, 9) + " s (" +
                            file +
                            "): a restart continues the run; give --set end_time=T with T "
                            "after it");
  } else {
    fsi::restart_index(cl);  // refuses --restart-at without --restart
  }
  print_plan(s, scene.end_time, restart ? restart->real("meta/time") : 0.0, ranks);

  // The folder's files: a fresh run opens them now (a failed handshake then leaves a summary
  // saying why). A restart opens them only once nothing is left to refuse it (the handshake
  // checks the structure's checkpoint against this one, timeseries.csv its length): a refused
  // restart leaves the finished run's summary.json, case.resolved.toml and frames as they were.
  std::optional<fsi::PointFrameWriter> particle_frames, wall_frame_writer;
  auto open_output = [&]() {
    fsi::make_output_dir(cl.out_dir);
    fsi::write_file_atomic(cl.out_dir + "/case.resolved.toml", cf.resolved_toml());
    // A restart continues the frame indices as they were at its checkpoint.
    if (restart) {
      particle_frames.emplace(cl.out_dir, "particles", "", restart->text("run/frames"));
      wall_frame_writer.emplace(cl.out_dir, "walls", "", restart->text("run/wall_frames"));
    } else {
      particle_frames.emplace(cl.out_dir, "particles");
      wall_frame_writer.emplace(cl.out_dir, "walls");
    }
  };
  if (!restart) open_output();

  // Coupled: the handshake gives the structure's interface, its first state places it.
  std::unique_ptr<mps::CouplingDriver> driver;
  if (coupled) {
    driver = std::make_unique<mps::CouplingDriver>(settings, cl.out_dir, s, icond == "no_slip",
                                                   scene.end_time);
    driver->set_body_check(
        [&scene](const std::vector<double>& x, const std::vector<std::uint32_t>& cells) {
          scene.check_body(x, cells);
        });
    try {
      if (restart) driver->resume_from(*restart);
      if (crew) {
        // Every particle on rank 0 while the structure's cells are checked against them; then
        // every rank takes the structure as a body and its state before each step.
        crew->gathered([&]() { driver->connect(); });
        crew->add_body(driver->body(), icond == "no_slip", driver->wall_cells());
        driver->set_stepper([&crew](double limit) { return crew->step(limit); });
      } else {
        driver->connect();
      }
    } catch (const std::exception& e) {
      // The structure learns why at once; the summary says why there is no run (a refused
      // restart leaves the finished run's summary as it was).
      driver->fail(e.what());
      if (restart) throw;
      fsi::Json failed;
      failed.set("program", std::string("fluid_mps"));
      failed.set("case", cf.path());
      failed.set("status", std::string("failed: ") + e.what());
      failed.set("n_particles", static_cast<std::int64_t>(s.particles().size()));
      fsi::write_summary(cl.out_dir, failed);
      throw;
    }
    double vol = 0.0;
    const auto& gc = s.cells();
    for (std::size_t c = 0; c < gc.size(); ++c)
      if (gc.wall[c] == s.body_wall(driver->body())) vol += gc.volume[c];
    scene.wall_volume.push_back(vol);
    s.compute_number_density();  // again, with the structure's cells, for frame 0
    if (draft) {
      const auto& xn = s.body(driver->body()).positions();
      double zlo = 1e300, zhi = -1e300;
      for (std::size_t q = 2; q < xn.size(); q += 3)
        zlo = std::min(zlo, xn[q]), zhi = std::max(zhi, xn[q]);
      draft_expected *= zhi - zlo;
    }
  }

  std::vector<std::string> cols = {"t", "dt", "step", "kinetic_energy"};
  if (hydro)
    for (auto& c : hydro->columns()) cols.push_back(c);
  if (dam)
    for (auto& c : dam->columns()) cols.push_back(c);
  if (draft)
    for (auto& c : draft->columns()) cols.push_back(c);
  if (entry)
    for (auto& c : entry->columns()) cols.push_back(c);
  const auto& walls = s.walls();
  for (const auto& w : walls)
    for (const char* a : {"_x", "_y", "_z"}) cols.push_back("force_" + w.name + a);
  if (driver) cols.push_back("exchange");
  if (penetration)
    for (auto& c : penetration->columns()) cols.push_back(c);
  // A restart keeps the rows up to its checkpoint and continues after them.
  fsi::CsvWriter ts = restart ? fsi::CsvWriter(cl.out_dir + "/timeseries.csv", cols,
                                               restart->integer("run/timeseries_bytes"))
                              : fsi::CsvWriter(cl.out_dir + "/timeseries.csv", cols);
  if (restart) open_output();
  fsi::PointFrameWriter& frames = *particle_frames;
  fsi::PointFrameWriter& wall_frames = *wall_frame_writer;

  const auto& gv = s.params().gravity;
  const double gnorm = std::sqrt(gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2]);
  std::vector<double> draft_last;
  auto sample_draft = [&]() {
    if (draft)
      draft_last = draft->sample(s.particles(), s.body(driver->body()).positions(), s.time(),
                                 s.params().density * gnorm);
  };
  if (!restart) with_all(sample_draft);  // a restart has the samples of its checkpoint
  std::vector<double> entry_last;
  auto sample_entry = [&]() {
    if (entry)
      entry_last = entry->sample(s.particles(), s.body(driver->body()).positions(), s.time());
  };
  if (!restart) with_all(sample_entry);
  std::vector<double> penetration_last;
  auto sample_penetration = [&]() {
    if (penetration)
      penetration_last = penetration->sample(s.particles(), s.body(driver->body()), s.time());
  };
  if (!restart) with_all(sample_penetration);
  auto row_local = [&]() {
    std::vector<double> v = {s.time(), s.last_dt(), double(s.steps()), s.kinetic_energy()};
    if (hydro)
      for (double x : hydro->sample(s)) v.push_back(x);
    if (dam)
      for (double x : dam->sample(s)) v.push_back(x);
    if (draft) v.insert(v.end(), draft_last.begin(), draft_last.end());
    v.insert(v.end(), entry_last.begin(), entry_last.end());
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const auto f = s.wall_force(static_cast<int>(w));
      v.insert(v.end(), f.begin(), f.end());
    }
    if (driver) v.push_back(static_cast<double>(driver->exchanges()));
    v.insert(v.end(), penetration_last.begin(), penetration_last.end());
    ts.row(v);
  };
  auto row = [&]() { with_all(row_local); };
  auto frame = [&]() { with_all([&]() { write_frames(frames, s); }); };

  // Wall forces averaged over the same window as the hydrostatic figures.
  std::vector<mps::Vec3> favg(walls.size(), {0, 0, 0});
  long nf = 0;
  const double avg_from = (1.0 - avg_frac) * scene.end_time;
  const bool moving = s.bodies() > 0;
  auto running = [&]() {
    return driver ? !driver->done() : s.time() < scene.end_time * (1 - 1e-12);
  };

  fsi::Json summary;
  summary.set("program", std::string("fluid_mps"));
  summary.set("case", cf.path());
  // The run's figures cover every segment of a restarted run: the times of the segments before
  // this one come from the checkpoint.
  double wall_before = 0.0, cpu_before = 0.0;
  std::int64_t restarts = 0, checkpoints = 0;
  double checkpoint_s = 0.0, checkpoint_bytes = 0.0;
  std::int64_t n_total = 0;
  auto finish_local = [&](const std::string& status, double wall) {
    wall += wall_before;
    summary.set("status", status);
    summary.set("wall_time_s", wall);
    // CPU seconds of this process (all threads): the cost figure that a shared machine's load
    // does not inflate, unlike wall_time_s.
    summary.set("cpu_time_s", cpu_before + cpu_seconds());
    summary.set("restarts", restarts);
    summary.set("checkpoints_written", checkpoints);
    summary.set("checkpoint_s", checkpoint_s);
    summary.set("checkpoint_bytes", checkpoint_bytes);
    summary.set("checkpoint_bytes_per_particle",
                checkpoint_bytes / static_cast<double>(s.particles().size()));
    summary.set("steps", static_cast<std::int64_t>(s.steps()));
    summary.set("t_end", s.time());
    // 2D: every extensive figure is per metre of depth (the same keys as in 3D).
    summary.set("dimension", static_cast<std::int64_t>(s.params().dimension.d));
    if (plane)
      summary.set(fsi::kPerDepthKey,
                  std::string("dimension = 2 (x-z plane): forces (walls force_avg_N, "
                              "rho_g_volume_N, water_weight_N, wall_faces_force_avg_N, "
                              "timeseries force_*) in N per metre of depth, volumes (volume_m3) "
                              "in m^2, energies (timeseries kinetic_energy) in J/m"));
    n_total = static_cast<std::int64_t>(s.particles().size());  // every rank's, gathered
    summary.set("n_particles", n_total);
    std::vector<double> per_level(s.spacings().size(), 0.0), n0, lam;
    for (auto lv : s.particles().level) per_level[lv] += 1;
    for (std::size_t L = 0; L < s.spacings().size(); ++L) {
      n0.push_back(s.n0(L));
      lam.push_back(s.lambda0(L));
    }
    summary.set("spacings_m", s.spacings());
    summary.set("particles_per_level", per_level);
    summary.set("n0_per_level", n0);
    summary.set("lambda0_per_level_m2", lam);
    summary.set("n_ghost_cells", static_cast<std::int64_t>(s.cells().size()));
    if (s.refining()) {  // [[fluid.refinement_zone]]: what the refinement stages did
      const auto& rc = s.refinement_counts();
      summary.set("refinement_splits", rc.splits);
      summary.set("refinement_merges", rc.merges);
      summary.set("refinement_particles_added", rc.net());
      // Fine particles beyond every band that found no compact group to merge with.
      summary.set("refinement_fine_waiting", static_cast<std::int64_t>(s.refinement_waiting()));
    }
    summary.set("threads", static_cast<std::int64_t>(omp_get_max_threads()));
    summary.set("sound_speed", s.params().sound_speed);
    summary.set("scheme", mps::scheme_name(s.params()));  // "seed", "enhanced" or "custom"
    summary.set("last_dt", s.last_dt());
    summary.set("wall_time_per_step_s", s.steps() ? wall / s.steps() : 0.0);
    summary.set("pair_evaluations", static_cast<std::int64_t>(s.pair_evaluations()));
    summary.set("pair_evaluations_per_s", wall > 0 ? s.pair_evaluations() / wall : 0.0);
    summary.set("pair_evaluations_per_s_in_passes",
                s.pass_seconds() > 0 ? s.pair_evaluations() / s.pass_seconds() : 0.0);
    summary.set("list_build_s", s.list_seconds());
    summary.set("list_builds", s.list_builds());
    summary.set("wall_list_builds", s.wall_list_builds());
    summary.set("wall_collisions", static_cast<std::int64_t>(s.wall_collisions()));
    summary.set("pass_s", s.pass_seconds());
    const double g = std::sqrt(s.params().gravity[0] * s.params().gravity[0] +
                               s.params().gravity[1] * s.params().gravity[1] +
                               s.params().gravity[2] * s.params().gravity[2]);
    summary.set("water_weight_N", s.total_mass() * g);
    fsi::Json jw;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      fsi::Json e;
      e.set("volume_m3", scene.wall_volume[w]);
      e.set("rho_g_volume_N", s.params().density * g * scene.wall_volume[w]);
      std::vector<double> fa(3, 0.0);
      for (int a = 0; a < 3; ++a) fa[a] = nf ? favg[w][a] / nf : 0.0;
      e.set("force_avg_N", fa);
      jw.set(walls[w].name, e);
    }
    summary.set("walls", jw);
    if (hydro) hydro->summarise(summary);
    if (dam) dam->summarise(summary);
    if (draft) draft->summarise(summary, draft_expected);
    if (entry) entry->summarise(summary);
    if (penetration) penetration->summarise(summary);
    if (driver) {
      // The coupling's cost: the solver thread's time in send + receive (the structure's own
      // step included, since the fluid waits for its state) against the fluid's steps.
      fsi::Json jc;
      jc.set("structure_solver", driver->endpoint().peer().solver);
      jc.set("endpoint", settings.endpoint);
      jc.set("exchange_every", static_cast<std::int64_t>(settings.exchange_every));
      jc.set("exchanges", static_cast<std::int64_t>(driver->exchanges()));
      jc.set("interface_nodes", static_cast<std::int64_t>(driver->layout().node_count));
      jc.set("interface_cells", static_cast<std::int64_t>(driver->layout().cell_count()));
      jc.set("interface_condition", icond);
      jc.set("ended_by_structure", driver->ended_by_structure());
      const auto st = driver->endpoint().stats();
      jc.set("wait_s", st.wait_s);
      jc.set("exchange_s", driver->exchange_seconds());
      jc.set("exchange_s_per_exchange",
             driver->exchanges() ? driver->exchange_seconds() / driver->exchanges() : 0.0);
      jc.set("fluid_step_s", s.steps() ? (wall - driver->exchange_seconds()) / s.steps() : 0.0);
      jc.set("exchange_fraction_of_wall_time", wall > 0 ? driver->exchange_seconds() / wall : 0.0);
      jc.set("bytes_sent", static_cast<std::int64_t>(st.bytes_sent));
      jc.set("bytes_received", static_cast<std::int64_t>(st.bytes_received));
      driver->summarise(jc);  // the scheme, and an implicit run's iterations and residuals
      summary.set("coupling", jc);
    }
    fsi::write_summary(cl.out_dir, summary);
  };
  auto finish = [&](const std::string& status, double wall) {
    if (!crew) {
      summary.set("ranks", static_cast<std::int64_t>(1));
      finish_local(status, wall);
      return;
    }
    // Several ranks: the costs are the sums over the ranks, each rank's beside them.
    const mps::RankFigures rf = crew->figures();
    with_all([&]() { finish_local(status, wall); });
    double pairs = 0.0, cpu = 0.0;
    for (double x : rf.pair_evaluations) pairs += x;
    for (double x : rf.cpu_s) cpu += x;
    summary.set("ranks", static_cast<std::int64_t>(ranks));
    summary.set("cpu_time_s", cpu);
    summary.set("pair_evaluations", static_cast<std::int64_t>(pairs));
    summary.set("pair_evaluations_per_s", wall > 0 ? pairs / (wall + wall_before) : 0.0);
    fsi::Json jr;
    jr.set("decomposition", std::string("slabs along ") + "xyz"[domain->axis()] +
                                ", cut at the quantiles of the particles' pair cost");
    jr.set("cuts_m", domain->cuts());
    jr.set("owned_particles", rf.owned);
    jr.set("halo_particles", rf.halo);
    jr.set("pair_evaluations", rf.pair_evaluations);
    jr.set("pass_s", rf.pass_s);
    jr.set("halo_refresh_s", rf.refresh_s);
    jr.set("distribute_s", rf.distribute_s);
    jr.set("cpu_time_s", rf.cpu_s);
    jr.set("distributions", rf.distributions);
    jr.set("migrated_particles", rf.migrated);
    if (s.refining()) {  // the stages of every rank
      double sp = 0, me = 0, ad = 0;
      for (std::size_t r = 0; r < rf.splits.size(); ++r)
        sp += rf.splits[r], me += rf.merges[r], ad += rf.added[r];
      summary.set("refinement_splits", static_cast<std::int64_t>(sp));
      summary.set("refinement_merges", static_cast<std::int64_t>(me));
      summary.set("refinement_particles_added", static_cast<std::int64_t>(ad));
      jr.set("refinement_splits", rf.splits);
      jr.set("refinement_merges", rf.merges);
    }
    summary.set("per_rank", jr);
    fsi::write_summary(cl.out_dir, summary);
  };

  fsi::Progress progress("fluid_mps", scene.end_time);
  double next_frame = frame_dt, next_log = log_dt;
  const double t_start = fsi::wall_seconds();
  // Checkpoints at the first step at or after each multiple of checkpoint_interval (from the
  // current time, so that a restart may change the interval).
  const auto next_multiple = [](double t, double dt) {
    return dt > 0 ? dt * (std::floor(t / dt) + 1.0) : 1e300;
  };
  double next_ckpt = next_multiple(s.time(), ckpt_dt);
  std::int64_t last_ckpt_step = -1;
  // Coupled: asked at the end of each window; a signal asks for the checkpoint to stop at; the
  // last window for the final state (as alone: --restart with a later end_time continues it).
  if (driver)
    driver->set_checkpoint_request([&](bool last) {
      return s.time() >= next_ckpt || (last && ckpt_dt > 0) ||
             (!last && fsi::stop_signal() != 0 && !crew);
    });
  auto save_checkpoint = [&]() {
    const double t0 = fsi::wall_seconds();
    fsi::State st;
    s.save_state(st);
    st.put_real("run/next_frame", next_frame);
    st.put_real("run/next_log", next_log);
    st.put_real("run/wall_time_s", wall_before + (t0 - t_start));
    st.put_real("run/cpu_time_s", cpu_before + cpu_seconds());
    st.put_int("run/restarts", restarts);
    st.put_int("run/checkpoints", checkpoints + 1);
    st.put_real("run/checkpoint_s", checkpoint_s);
    std::vector<double> fa;
    for (const auto& f : favg) fa.insert(fa.end(), f.begin(), f.end());
    st.put("run/force_avg_sum", fa);
    st.put_int("run/force_avg_samples", nf);
    st.put("run/draft_last", draft_last);
    st.put("run/entry_last", entry_last);
    st.put("run/penetration_last", penetration_last);
    st.put_int("run/timeseries_bytes", static_cast<std::int64_t>(ts.bytes()));
    st.put_text("run/frames", frames.state());
    st.put_text("run/wall_frames", wall_frames.state());
    if (hydro) hydro->save(st, "probes/hydrostatic");
    if (dam) dam->save(st, "probes/dam_break");
    if (draft) draft->save(st, "probes/draft");
    if (entry) entry->save(st, "probes/water_entry");
    if (penetration) penetration->save(st, "probes/penetration");
    if (driver) {
      driver->save_state(st);
      // Taken from the body's first state (the restarted run's first state is another).
      st.put_real("run/draft_expected", draft_expected);
      st.put_real("run/body_volume", scene.wall_volume.back());
    }
    ckpt_meta.index = driver ? static_cast<std::int64_t>(driver->exchanges()) : s.steps();
    ckpt_meta.time = s.time();
    checkpoint_bytes = static_cast<double>(
        fsi::write_checkpoint(cl.out_dir, ckpt_meta, std::move(st), static_cast<int>(ckpt_keep)));
    ++checkpoints;
    last_ckpt_step = s.steps();
    checkpoint_s += fsi::wall_seconds() - t0;
  };
  if (restart) {
    const auto& st = *restart;
    s.load_state(st);
    next_frame = st.real("run/next_frame");
    next_log = st.real("run/next_log");
    wall_before = st.real("run/wall_time_s");
    cpu_before = st.real("run/cpu_time_s");
    restarts = st.integer("run/restarts") + 1;
    checkpoints = st.integer("run/checkpoints");
    checkpoint_s = st.real("run/checkpoint_s");
    const auto& fa = st.get<double>("run/force_avg_sum", 3 * favg.size());
    for (std::size_t w = 0; w < favg.size(); ++w)
      for (int a = 0; a < 3; ++a) favg[w][a] = fa[3 * w + a];
    nf = static_cast<long>(st.integer("run/force_avg_samples"));
    draft_last = st.get<double>("run/draft_last");
    if (st.has("run/entry_last")) entry_last = st.get<double>("run/entry_last");
    penetration_last = st.get<double>("run/penetration_last");
    if (hydro) hydro->load(st, "probes/hydrostatic");
    if (dam) dam->load(st, "probes/dam_break");
    if (draft) draft->load(st, "probes/draft");
    if (entry) entry->load(st, "probes/water_entry");
    if (penetration) penetration->load(st, "probes/penetration");
    if (driver) {
      draft_expected = st.real("run/draft_expected");
      scene.wall_volume.back() = st.real("run/body_volume");
    }
    next_ckpt = next_multiple(s.time(), ckpt_dt);
    std::fprintf(stderr, "fluid_mps: restarted at t = %.9g s, step %lld\n", s.time(),
                 static_cast<long long>(s.steps()));
  } else {
    frame();
    write_cells(wall_frames, s);
    row();
  }
  try {
    while (running()) {
      if (const int sig = fsi::stop_signal(); sig && (!driver || crew || !driver->checkpoints())) {
        // The state between two steps is complete: a final checkpoint to continue from (not on
        // several ranks, nor between implicit windows: no checkpoints there yet; coupled, the
        // structure is told why).
        if (!crew && !driver) save_checkpoint();
        throw fsi::RunError(std::string("stopped by ") + strsignal(sig));
      }
      scene.apply_motions(s.time());  // prescribed [[fluid.wall]] motions
      if (driver)
        driver->step();  // the structure's walls, one step of the current exchange window
      else if (crew)
        crew->step();  // every rank takes it
      else
        s.step();
      if (draft || entry || penetration)
        with_all([&]() {
          sample_draft();
          sample_entry();
          sample_penetration();
        });
      if (s.time() >= avg_from) {
        for (std::size_t w = 0; w < walls.size(); ++w) {
          const auto f = s.wall_force(static_cast<int>(w));
          for (int a = 0; a < 3; ++a) favg[w][a] += f[a];
        }
        ++nf;
      }
      const bool last = !running();
      if (s.time() >= next_log || last || log_dt == 0.0) {
        row();
        next_log = advance_clock(next_log, s.time(), log_dt);
      } else if (hydro && s.time() >= avg_from) {
        with_all([&]() { hydro->sample(s); });  // every step enters the averages
      }
      if ((frame_dt > 0 && s.time() >= next_frame) || last) {
        frame();
        if (moving || last) write_cells(wall_frames, s);
        next_frame = advance_clock(next_frame, s.time(), frame_dt);
      }
      progress.update(s.steps(), s.time());
      // Coupled: where the structure checkpointed the state it just sent (the request went
      // with the window's forces, set_checkpoint_request below).
      const bool due = driver ? driver->take_checkpoint_due() : s.time() >= next_ckpt;
      if (due) {
        save_checkpoint();
        next_ckpt = next_multiple(s.time(), ckpt_dt);
      }
      // Coupled, stopped by a signal: at the end of the window, once both sides have their
      // checkpoint of it.
      if (const int sig = fsi::stop_signal(); sig && driver && due && running())
        throw fsi::RunError(std::string("stopped by ") + strsignal(sig));
    }
    // A finished run keeps its final state: --restart with a later end_time continues it
    // (coupled: the last window asked for it, above).
    if (ckpt_dt > 0 && !driver && last_ckpt_step != s.steps()) save_checkpoint();
    if (driver) driver->finish();
  } catch (const std::exception& e) {
    // Keep what was written readable: the last state as a frame, and a summary saying why; tell
    // the structure why we stop.
    if (driver) driver->fail(e.what());
    frame();
    finish(std::string("failed: ") + e.what(), fsi::wall_seconds() - t_start);
    throw;
  }
  finish("ok", fsi::wall_seconds() - t_start);
  if (crew) crew->ok();
  std::fprintf(stderr, "fluid_mps: %lld steps, %lld particles, %.1f s, %.3g pair evaluations/s\n",
               static_cast<long long>(s.steps()), static_cast<long long>(n_total),
               fsi::wall_seconds() - t_start,
               s.pair_evaluations() / std::max(1e-9, fsi::wall_seconds() - t_start));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun (or srun) the run is split over the ranks (mpi_domain.hpp); started alone, no
  // MPI at all.
  const bool launched =
      std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
  int rank = 0;
  if (launched) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  }
  int rc = 0;
  if (rank == 0) {
    rc = fsi::run_main("fluid_mps", run, argc, argv);
  } else {
    // The case's errors are every rank's, and rank 0 reports them once; a failure of this
    // rank's own (rank_crew.cc) prints itself and aborts the job.
    try {
      rc = run(argc, argv);
    } catch (const fsi::InputError&) {
      rc = 2;
    } catch (const std::exception&) {
      rc = 1;
    }
  }
  if (launched) MPI_Finalize();
  return rc;
}
