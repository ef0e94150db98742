// structure_rigid: a rigid body coupled to the fluid through interface + coupling_lib alone (no
// deal.II), which proves the structure solver replaceable (issue 5). The program reads top to
// bottom: case file, voxelised body, motion, handshake, the staggered loop, output.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fitted_mesh.hpp"
#include "fsi/case_file.hpp"
#include "fsi/checkpoint.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi/point_frames.hpp"
#include "fsi/stop_signal.hpp"
#include "motion.hpp"
#include "shapes.hpp"
#include "voxel_body.hpp"
#include "water_entry.hpp"

namespace {

const char* kHelp =
    R"(usage: structure_rigid CASE.toml [--out DIR] [--set key=value ...] [--endpoint URL]
                       [--restart DIR [--restart-at EXCHANGE]]

A rigid body coupled to a fluid solver over ZeroMQ (interface/PROTOCOL.md). It connects to the
fluid at --endpoint (default [coupling] endpoint), declares its voxelised interface cells, then
each exchange sends node positions and velocities and applies the fluid's nodal forces.

[structure] keys (SI units):
  solver = "rigid"
  cell_size       voxel edge, m (multiplied by the top-level coarsen)
  shell_depth     interface cells: voxels within this depth of the surface, m (0: all; default 0)
  mesh            "voxels" (default: cubes of cell_size) or "fitted" (one cylinder shape: a
                  body-fitted O-grid of cells about cell_size, smooth wetted surface)
  motion          "free" (default) or "prescribed"
  density         kg/m^3 (free: required; mass = density x voxel volume)
  free_dofs       free degrees of freedom, e.g. "z" or "x y z rx ry rz" (default "all")
  pivot           [x, y, z]: rotate about this fixed point instead of the centre of mass
  stiffness       [kx, ky, kz] N/m spring towards the initial position (default 0)
  damping         [cx, cy, cz] N s/m (default 0)
  initial_velocity [vx, vy, vz] m/s at t = 0 (free motion; only along free_dofs)
  max_substep     longest integration step, s (default: none, or period/50 with a spring)
  [structure.prescribed]  amplitude = [ax, ay, az] m, frequency Hz, phase rad,
                          rotation_amplitude rad, rotation_axis = [ , , ] (about the pivot)
  [[structure.shape]]     type = "box": center, size | type = "cylinder": center, radius,
                          length, axis = "x" | "y" | "z"
  [structure.water_entry] surface_z (m), diameter D (m), fine_run (a finer run's structure
                          folder, optional), [[structure.water_entry.reference]] name, file
                          (t sqrt(g/D), depth/D; relative to the case), skip_rows: the depth of
                          the body's lowest point below surface_z, written to water_entry.csv
                          (t since impact, depth, force_z, ...) with RMSEs in summary.json
[output] frame_interval   s between HDF5/XDMF frames (default end_time / 20, the fluid's; 0: the
                          first and the last only)

With the top-level dimension = 2 (a plane scene in the x-z plane) the body is the shapes' section
by y = 0 in squares of cell_size, 1 m deep: mass, forces and moments per metre of depth; it moves
in x and z and turns about y (free_dofs "all" = "x z ry"); its interface cells are quadrilaterals.

Checkpoints (docs/running.md): written to DIR/checkpoints when the fluid asks for one with its
forces ([output] checkpoint_interval, SIGTERM to the fluid). --restart DIR continues the run in
DIR from its newest checkpoint (or that of --restart-at EXCHANGE; the fluid restarts from the
same exchange: `fsi run CASE --out DIR --restart` pairs them).

Output in DIR: timeseries.csv, summary.json, nodes.xdmf (the interface hexahedra where the
body is, velocity and fluid force per node) + cells.xdmf (one point per interface cell) for
ParaView (docs/output.md),
case.resolved.toml, coupling_trace.csv when [coupling] trace = true, water_entry.csv with
[structure.water_entry].
)";

// The frame clock's next tick after a frame at t: one interval on, or just past t when the
// clock has fallen behind (a window longer than the interval), so it never lags the run.
double next_tick(double next, double t, double dt) {
  return std::max(next + dt, std::nextafter(t, HUGE_VAL));
}

int body(int argc, char** argv) {
  using namespace fsi;
  CommandLine cl = parse_command_line(argc, argv, {"--endpoint", "--restart", "--restart-at"});
  fsi::install_stop_signals();  // a stop signal ends the run with its summary (issue 34)
  if (cl.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }

  // ---- case file ----
  CaseFile c = CaseFile::load(cl.case_path, cl.overrides);
  const double coarsen = c.get_positive("coarsen", 1.0);
  const int dimension = read_dimension(c);
  const std::vector<double> g_default{0.0, 0.0, -9.8};
  const auto g = read_plane_vector(c, dimension, "gravity", PlaneVector::direction, &g_default);
  const Eigen::Vector3d gravity(g[0], g[1], g[2]);
  const std::string solver = c.get_string("structure.solver");
  c.require(solver == "rigid", "structure.solver", "structure_rigid runs solver = \"rigid\" only");
  const double h = c.get_positive("structure.cell_size") * coarsen;
  const double shell = c.get_double("structure.shell_depth", 0.0);
  c.require(shell >= 0, "structure.shell_depth", "must be >= 0");
  const std::size_t nshapes = c.count("structure.shape");
  if (nshapes == 0)
    throw InputError(c.path() + ": [structure] needs at least one [[structure.shape]]");
  std::vector<std::unique_ptr<rigid::Shape>> shapes;
  for (std::size_t i = 0; i < nshapes; ++i) shapes.push_back(rigid::read_shape(c, i, dimension));
  const auto endpoint = cl.opts.count("--endpoint") ? cl.opts.at("--endpoint") : std::string();
  const coupling::Settings settings = coupling::read_settings(c, endpoint);
  // dimension = 2: a plane scene in the x-z plane; the body is the shapes' section by y = 0,
  // 1 m deep (mass, inertia, forces per metre of depth), moving in x, z and turning about y.
  const bool plane = settings.dimension == 2;
  // The fluid's default too (fluid_mps/src/main.cc): both sides then write frames at the same
  // times, which is how `fsi run`'s scene.xdmf pairs them.
  // 0: the first and the last frame only, as in the fluid (docs/case_keys.md).
  const double frame_dt = c.get_double("output.frame_interval", settings.end_time / 20);
  c.require(frame_dt >= 0.0, "output.frame_interval", "must be >= 0 (0: first and last only)");

  // ---- the body: voxels, interface cells, mass, motion ----
  const std::string mesh = c.get_string("structure.mesh", "voxels");
  c.require(mesh == "voxels" || mesh == "fitted", "structure.mesh",
            "choose \"voxels\" or \"fitted\"");
  const auto* cylinder = dynamic_cast<const rigid::Cylinder*>(shapes[0].get());
  c.require(mesh != "fitted" || (nshapes == 1 && cylinder), "structure.mesh",
            "\"fitted\" meshes one [[structure.shape]] of type \"cylinder\"");
  {
    // The voxel grid's size before it is allocated (a tiny coarsen or cell_size would end in
    // std::bad_alloc): the grid over the shapes' bounds (two ints and a node id per grid cell,
    // voxel_body.cc) and the voxels themselves (their centres, nodes, interface cells, frames).
    Eigen::Vector3d lo = shapes[0]->lower(), hi = shapes[0]->upper();
    double solid = 0;
    for (const auto& s : shapes) {
      lo = lo.cwiseMin(s->lower()), hi = hi.cwiseMax(s->upper());
      solid += s->volume();
    }
    double grid = 1;
    for (int d = 0; d < 3; ++d)
      if (!plane || d != 1) grid *= std::max(1.0, std::ceil((hi[d] - lo[d]) / h)) + 2;
    // A plane body's cells: about its section's area over h^2 (bounded by the 3D count's
    // section through the bounds).
    const double voxels = plane ? grid : solid / (h * h * h);
    char what[160];
    std::snprintf(what, sizeof what, "structure: about %.3g voxels of %.3g m (a grid of %.3g)",
                  voxels, h, grid);
    c.check_memory(what, 16.0 * grid + 400.0 * voxels,
                   c.has("coarsen") && coarsen < 1 ? "coarsen" : "structure.cell_size");
  }
  c.require(!plane || mesh == "voxels", "structure.mesh",
            "a plane (dimension = 2) body is meshed with \"voxels\" (squares in the x-z plane)");
  const rigid::VoxelBody vb = mesh == "fitted"
                                  ? rigid::fitted_cylinder(*cylinder, h)
                                  : rigid::voxelise(shapes, h, shell, settings.dimension);
  rigid::MassProperties mass;
  Eigen::Vector3d point;
  std::unique_ptr<rigid::Motion> motion = rigid::read_motion(c, vb, gravity, &mass, &point);
  // Water entry (seed section 5.2): the lowest node (of a voxel body: the lowest voxel face) is
  // the lowest point of what the fluid's ghost cells see.
  std::unique_ptr<rigid::WaterEntryProbe> entry;
  if (c.has("structure.water_entry"))
    entry = std::make_unique<rigid::WaterEntryProbe>(c, vb.lowest_z(), gravity.norm());
  const int ckpt_keep = static_cast<int>(c.get_int("output.checkpoint_keep", 2));
  c.require(ckpt_keep >= 0, "output.checkpoint_keep", "must be >= 0 (0: keep all)");
  c.mark_used("fluid");   // fluid_mps's
  c.mark_used("output");  // shared: other keys belong to the fluid
  c.check_all_used();
  // A restart reads (and so checks) its checkpoint before anything in the folder is touched.
  CheckpointMeta ckpt_meta{"structure_rigid", restart_hash(c), 1, 0, 0};
  std::optional<State> restart;
  if (!cl.restart_dir.empty()) {
    const std::int64_t at = fsi::restart_index(cl);
    // One thread: the thread count does not matter here.
    restart = read_checkpoint(find_checkpoint(cl.out_dir, "structure_rigid", at), ckpt_meta, false);
  }
  double geometric_volume = 0;
  for (const auto& s : shapes) geometric_volume += s->volume();
  std::vector<double> offsets(vb.nodes.size());
  for (std::size_t i = 0; i < offsets.size(); ++i) offsets[i] = vb.nodes[i] - point[i % 3];

  make_output_dir(cl.out_dir);
  // A failure from here on leaves a summary.json saying why (as fluid_mps does).
  Json s;
  s.set("program", std::string("structure_rigid"));
  s.set("case", c.path());
  // A restart refused at the handshake (the fluid's checkpoint of another exchange or run)
  // leaves the folder as it was: its case copy and summary are written only once it is paired.
  bool paired = false;
  try {
    if (!restart) write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());
    std::fprintf(
        stderr,
        "structure_rigid: %zu cells of %g m (volume %.6g m^3, shapes %.6g m^3), mass %.6g kg, "
        "%u interface nodes, %u cells\n",
        vb.voxels.size(), h, vb.volume(), geometric_volume, mass.mass, vb.layout.node_count,
        vb.layout.cell_count());

    // ---- handshake ----
    coupling::StructureEndpoint ep(settings, "structure_rigid", motion->max_substep(),
                                   cl.out_dir + "/coupling_trace.csv");
    // The implicit scheme: the motion's state (a few numbers) is kept at every window start.
    // Declared only when the case runs it, since only that loop below goes back on a repeat.
    ep.set_can_repeat(settings.scheme == coupling::Scheme::implicit);
    if (restart)
      ep.resume(static_cast<std::uint64_t>(restart->integer("rigid/step")),
                restart->real("rigid/time"));
    const coupling::PeerInfo peer = ep.handshake(vb.layout);
    paired = true;
    if (restart) write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());
    std::fprintf(stderr, "structure_rigid: coupled with %s at %s\n", peer.solver.c_str(),
                 settings.endpoint.c_str());

    // ---- the staggered loop (PROTOCOL.md "Time stepping"; seed Fig. 5) ----
    const std::vector<std::string> cols = {"t",  "x",  "y",  "z",    "vx",         "vy", "vz",
                                           "Fx", "Fy", "Fz", "Tx",   "Ty",         "Tz", "angle",
                                           "wx", "wy", "wz", "step", "fluid_steps"};
    // A restart continues the rows and frames of its checkpoint.
    CsvWriter ts = restart ? CsvWriter(cl.out_dir + "/timeseries.csv", cols,
                                       restart->integer("rigid/timeseries_bytes"))
                           : CsvWriter(cl.out_dir + "/timeseries.csv", cols);
    PointFrameWriter cells =
        restart ? PointFrameWriter(cl.out_dir, "cells", "", restart->text("rigid/cells_frames"))
                : PointFrameWriter(cl.out_dir, "cells");
    PointFrameWriter nodes =
        restart ? PointFrameWriter(cl.out_dir, "nodes", "", restart->text("rigid/nodes_frames"))
                : PointFrameWriter(cl.out_dir, "nodes");
    std::vector<double> x, v, f(3 * std::size_t(vb.layout.node_count), 0.0);
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
    double max_force = 0, next_frame = 0;
    const Eigen::Vector3d p0 = motion->point();
    auto row = [&](double t, std::uint32_t fluid_steps) {
      const Eigen::Vector3d& p = motion->point();
      const Eigen::Vector3d& vp = motion->point_velocity();
      const Eigen::Vector3d& w = motion->omega();
      ts.row({t, p[0], p[1], p[2], vp[0], vp[1], vp[2], F[0], F[1], F[2], T[0], T[1], T[2],
              motion->angle(), w[0], w[1], w[2], static_cast<double>(ep.step()),
              static_cast<double>(fluid_steps)});
      if (entry) entry->sample(t, p[2] - p0[2], vp[2], F[2]);
    };
    double last_frame = -1;
    const auto frame_tick = [frame_dt](double next, double t) {
      return frame_dt > 0 ? next_tick(next, t, frame_dt) : HUGE_VAL;  // 0: the last frame next
    };
    auto frame = [&](double t) {
      last_frame = t;
      std::vector<double> cx, cv;
      const std::size_t npc = vb.layout.nodes_per_cell();
      for (std::size_t k = 0; k < vb.interface_voxel.size(); ++k) {
        for (int d = 0; d < 3; ++d) {
          double sx = 0, sv = 0;
          for (std::size_t j = 0; j < npc; ++j) {
            const std::size_t n = vb.layout.cells[npc * k + j];
            sx += x[3 * n + d], sv += v[3 * n + d];
          }
          cx.push_back(sx / double(npc)), cv.push_back(sv / double(npc));
        }
      }
      cells.write(t, cx, {{"velocity", 3, cv}});
      nodes.write(t, x, {{"velocity", 3, v}, {"force", 3, f}},
                  HexCells{vb.layout.cells, {}, int(npc)});
    };
    Progress progress("structure_rigid", settings.end_time);
    const double t_start = wall_seconds();
    double wall_before = 0;
    // The checkpoint the fluid asked for: the state about to be sent (exchange ep.step()).
    auto save_checkpoint = [&]() {
      State st;
      st.put("rigid/motion", motion->state());
      st.put_int("rigid/step", static_cast<std::int64_t>(ep.step()));
      st.put_real("rigid/time", ep.time());
      st.put("rigid/forces", f);
      st.put("rigid/F_T", std::vector<double>{F[0], F[1], F[2], T[0], T[1], T[2]});
      st.put("rigid/frame_clock", std::vector<double>{max_force, next_frame, last_frame});
      st.put_real("rigid/wall_time_s", wall_before + wall_seconds() - t_start);
      st.put_int("rigid/timeseries_bytes", static_cast<std::int64_t>(ts.bytes()));
      st.put_text("rigid/cells_frames", cells.state());
      st.put_text("rigid/nodes_frames", nodes.state());
      if (entry) entry->save_state(st);
      ckpt_meta.index = static_cast<std::int64_t>(ep.step());
      ckpt_meta.time = ep.time();
      write_checkpoint(cl.out_dir, ckpt_meta, std::move(st), ckpt_keep);
    };
    if (restart) {
      const State& st = *restart;
      motion->set_state(st.get<double>("rigid/motion"));
      if (entry) entry->load_state(st);
      f = st.get<double>("rigid/forces", f.size());
      const auto& ft = st.get<double>("rigid/F_T", 6);
      F = Eigen::Vector3d(ft[0], ft[1], ft[2]);
      T = Eigen::Vector3d(ft[3], ft[4], ft[5]);
      const auto& fc = st.get<double>("rigid/frame_clock", 3);
      max_force = fc[0], next_frame = fc[1], last_frame = fc[2];
      wall_before = st.real("rigid/wall_time_s");
      std::fprintf(stderr, "structure_rigid: restarted at exchange %lld, t = %.9g s\n",
                   static_cast<long long>(st.integer("rigid/step")), st.real("rigid/time"));
    }
    motion->nodes(offsets, x, v);
    if (!restart) row(0.0, 0);
    // The implicit scheme (PROTOCOL.md "Implicit windows"): a state sent may be answered by a
    // repeat of its window, so its row and frame wait until the fluid moves on (the next
    // window's first forces, or its goodbye); the motion's state at each window's start is
    // kept to go back to.
    const bool implicit = settings.scheme == coupling::Scheme::implicit;
    std::vector<double> window_start, f_next(f.size());
    bool pending = false;  // implicit: the state last sent awaits the fluid's verdict
    std::uint32_t pending_steps = 0;
    double pending_t = 0, window_t = 0;  // window_t: the start of the window being advanced
    auto commit = [&]() {                // the state last sent is final
      row(pending_t, pending_steps);
      max_force = std::max(max_force, F.norm());
      progress.update(static_cast<std::int64_t>(ep.step()), pending_t);
      pending = false;
    };
    try {
      for (;;) {
        fsi::throw_if_stopped();  // Ctrl-C / SIGTERM between two exchanges: summary, one line
        const double t = ep.time();
        if (!implicit && t >= next_frame) frame(t), next_frame = frame_tick(next_frame, t);
        ep.send_state(x, v);
        double dt = 0;
        if (implicit) {
          const bool more = ep.receive_forces(f_next, dt);
          if (!more || !ep.window_repeated()) {
            if (pending) commit();
            if (t >= next_frame) frame(t), next_frame = frame_tick(next_frame, t);
          }
          if (!more) break;
          if (ep.window_repeated()) {
            motion->set_state(window_start);
            motion->nodes(offsets, x, v);  // the lever arms below: the window's start pose
          } else {
            window_start = motion->state();
            window_t = t;
          }
          f.swap(f_next);
        } else if (!ep.receive_forces(f, dt)) {
          break;
        }
        // Total fluid force and moment about the reference point, summed in node order (the
        // order in which the fluid sums what it sends, so the totals agree bit for bit).
        F.setZero();
        T.setZero();
        const Eigen::Vector3d& p = motion->point();
        for (std::size_t i = 0; i < f.size(); i += 3) {
          const Eigen::Vector3d fi(f[i], f[i + 1], f[i + 2]);
          F += fi;
          T += (Eigen::Vector3d(x[i], x[i + 1], x[i + 2]) - p).cross(fi);
        }
        if (!implicit) max_force = std::max(max_force, F.norm());
        // A repeated window starts from the same pose and time (restored above).
        motion->advance(implicit ? window_t : t, dt, F, T);
        motion->nodes(offsets, x, v);
        if (!motion->point().allFinite() || !motion->point_velocity().allFinite() ||
            !motion->omega().allFinite())
          throw RunError("non-finite rigid-body state at t = " + std::to_string(ep.time()));
        if (implicit) {
          pending = true, pending_steps = ep.fluid_steps_last(), pending_t = ep.time();
          continue;
        }
        row(ep.time(), ep.fluid_steps_last());
        progress.update(static_cast<std::int64_t>(ep.step()), ep.time());
        if (ep.checkpoint_requested()) save_checkpoint();
      }
      if (ep.time() != last_frame) frame(ep.time());  // the end, unless just written
      ep.goodbye();
    } catch (const std::exception& e) {
      ep.fail(e.what());
      if (entry) entry->write_csv(cl.out_dir);  // what the run had, readable
      throw;
    }
    if (entry) entry->write_csv(cl.out_dir);

    // ---- summary ----
    const Eigen::Vector3d& p = motion->point();
    const Eigen::Vector3d& vp = motion->point_velocity();
    const coupling::ChannelStats st = ep.stats();
    s.set("status", std::string("ok"));
    s.set("motion", c.get_string("structure.motion", "free"));
    s.set("fluid_solver", peer.solver);
    s.set("endpoint", settings.endpoint);
    s.set("exchanges", static_cast<std::int64_t>(ep.step()));
    s.set("substeps", static_cast<std::int64_t>(motion->substeps()));
    s.set("end_time_reached", ep.time());
    s.set("voxels", static_cast<std::int64_t>(vb.voxels.size()));
    s.set("cell_size_m", h);
    s.set("interface_nodes", static_cast<std::int64_t>(vb.layout.node_count));
    s.set("interface_cells", static_cast<std::int64_t>(vb.layout.cell_count()));
    s.set("volume_m3", vb.volume());
    s.set("geometric_volume_m3", geometric_volume);
    s.set("dimension", static_cast<std::int64_t>(settings.dimension));
    s.set("mass_kg", mass.mass);
    if (plane)
      s.set(kPerDepthKey,
            std::string("plane scene in the x-z plane: volume_m3, mass_kg, the fluid forces "
                        "(timeseries.csv Fx Fz, max_fluid_force_N) and the moment Ty are per "
                        "metre of depth along y"));
    s.set("initial_point", std::vector<double>{p0[0], p0[1], p0[2]});
    s.set("final_point", std::vector<double>{p[0], p[1], p[2]});
    s.set("final_velocity", std::vector<double>{vp[0], vp[1], vp[2]});
    s.set("displacement", std::vector<double>{p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]});
    s.set("final_angle_rad", motion->angle());
    s.set("max_fluid_force_N", max_force);
    s.set("coupling_wait_s", st.wait_s);
    s.set("coupling_bytes_sent", static_cast<std::int64_t>(st.bytes_sent));
    s.set("coupling_bytes_received", static_cast<std::int64_t>(st.bytes_received));
    s.set("wall_time_s", wall_before + wall_seconds() - t_start);
    s.set("restarted", restart.has_value());
    if (entry) entry->summarise(s);
    write_summary(cl.out_dir, s);
    return 0;
  } catch (const std::exception& e) {
    s.set("status", std::string("failed: ") + e.what());
    if (paired || !restart) write_summary(cl.out_dir, s);
    throw;
  }
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("structure_rigid", body, argc, argv); }
