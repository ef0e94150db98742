#include "coupling_driver.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi/state.hpp"
#include "mps/plane_body.hpp"

namespace mps {

CouplingDriver::CouplingDriver(const fsi::coupling::Settings& settings, const std::string& out_dir,
                               Solver& s, bool no_slip, double end_time)
    : settings_(settings), out_dir_(out_dir), s_(s), no_slip_(no_slip), end_(end_time) {}

CouplingDriver::~CouplingDriver() {
  if (sent_) std::fclose(sent_);
}

void CouplingDriver::connect() {
  if (settings_.scheme == fsi::coupling::Scheme::implicit) {
    // Each repeat restores the solver's state in memory; on several ranks that state is spread
    // over the processes (not yet restored there).
    if (s_.domain())
      throw fsi::InputError(
          "coupling.scheme = \"implicit\" runs on one rank (the fluid's window restore is not "
          "distributed yet): drop --ranks, or use coupling.scheme = \"staggered\"");
    iteration_ = std::make_unique<fsi::coupling::WindowIteration>(settings_);
  }
  ep_ = std::make_unique<fsi::coupling::FluidEndpoint>(settings_, "fluid_mps", s_.stable_dt(),
                                                       out_dir_ + "/coupling_trace.csv");
  if (resume_) ep_->resume(ep_resume_step_, ep_resume_time_);
  layout_ = ep_->handshake();  // refuses a structure of the other dimension (PROTOCOL.md v3)
  std::fprintf(stderr, "fluid_mps: coupled with %s: %u nodes, %u cells, exchange every %d\n",
               ep_->peer().solver.c_str(), layout_.node_count, layout_.cell_count(),
               settings_.exchange_every);
  if (!ep_->receive_state(x_, v_))
    throw fsi::RunError("the structure ended the run before sending its first state");
  // The moving ghost cells are built from hexahedra (HexBody). A plane scene's interface cells
  // are quadrilaterals in x-z: each becomes the hexahedron one metre deep over it (plane_body.hpp),
  // the path of the scene's own 2D moving boxes, so that a ghost cell's volume is its area
  // (shoelace), its centroid lies at y = 0, its velocity is its corners' mean, and its Eq. 41
  // force (per metre of depth) goes 1/4 to each corner once the extrusion's pairs are folded.
  plane_ = layout_.dimension == 2;
  if (plane_) {
    try {
      wall_cells_ = extrude_quads(x_, layout_.cells).hexes;
    } catch (const std::invalid_argument& e) {
      const std::string msg = std::string("fluid_mps: the structure's quadrilaterals: ") + e.what();
      ep_->fail(msg);
      throw fsi::InputError(msg);
    }
  } else {
    wall_cells_ = layout_.cells;
  }

  if (resume_) {
    // A restart: the structure's first state is the one it checkpointed; it must be the one
    // this checkpoint received at that exchange, bit for bit.
    const auto& st = *resume_;
    if (x_ != st.get<double>("coupling/x") || v_ != st.get<double>("coupling/v"))
      throw fsi::InputError(st.source + ": the structure's state at exchange " +
                            std::to_string(ep_->step()) +
                            " differs from this checkpoint's (checkpoints of different runs)");
  } else {
    // The initial layout only (a restarted body may be anywhere the run took it).
    if (check_body_) check_body_(wall_values(x_, true), wall_cells_);
    refuse_particles_inside();
  }

  body_ = s_.add_hex_body("structure", no_slip_, wall_values(x_, true), wall_cells_);
  s_.set_body_state(body_, wall_values(x_, true), wall_values(v_, false));
  xj_.resize(x_.size());
  window_ = std::make_unique<fsi::coupling::ForceWindow>(3 * std::size_t(layout_.node_count));
  // Full precision: the tests compare these totals with what the structure applied.
  const std::string path = out_dir_ + "/forces_sent.csv";
  if (resume_) {
    // The rows up to the checkpoint, then this run's.
    const auto bytes = static_cast<std::uintmax_t>(resume_->integer("coupling/forces_sent_bytes"));
    std::error_code ec;
    if (std::filesystem::file_size(path, ec) < bytes || ec)
      throw fsi::InputError(path + ": shorter than the checkpoint recorded");
    std::filesystem::resize_file(path, bytes, ec);
    sent_ = std::fopen(path.c_str(), "a");
  } else {
    sent_ = std::fopen(path.c_str(), "w");
  }
  if (!sent_) throw fsi::RunError("cannot write " + path);
  if (!resume_) std::fputs("step,t,dt,fluid_steps,Fx,Fy,Fz\n", sent_);
  std::fflush(sent_);
  done_ = ep_->time() >= end_ * (1 - 1e-12);
  if (resume_) {
    const auto& st = *resume_;
    v_old_ = st.get<double>("coupling/v_old");
    a_ = st.get<double>("coupling/a");
    exchange_s_ = st.real("coupling/exchange_s");
    resume_ = nullptr;
  }
}

void CouplingDriver::resume_from(const fsi::State& st) {
  resume_ = &st;
  ep_resume_step_ = static_cast<std::uint64_t>(st.integer("coupling/step"));
  ep_resume_time_ = st.real("coupling/time");
}

void CouplingDriver::save_state(fsi::State& st) const {
  st.put_int("coupling/step", static_cast<std::int64_t>(ep_->step()));
  st.put_real("coupling/time", ep_->time());
  st.put("coupling/x", x_);
  st.put("coupling/v", v_);
  st.put("coupling/v_old", v_old_);
  st.put("coupling/a", a_);
  st.put_real("coupling/exchange_s", exchange_s_);
  std::fflush(sent_);
  st.put_int("coupling/forces_sent_bytes", static_cast<std::int64_t>(std::ftell(sent_)));
}

// The fluid regions are laid out before the structure is known: a particle inside one of its
// cells would sit inside a wall (Eq. 33 counts it twice). Refuse rather than guess.
//
// Inside means inside the interior of the union of the cells' boxes: the 8 corners of a tiny
// cube about the particle all lie in some (closed) cell box. A particle on a face shared by two
// cells is inside (each half of its cube lies in one of them; a test against each cell's open
// interior alone let it through), one on the body's outer face is not (it touches the wall).
void CouplingDriver::refuse_particles_inside() const {
  const std::vector<double> xw = wall_values(x_, true);  // 2D: about y = 0, one metre deep
  const std::size_t m = wall_cells_.size() / 8;
  std::vector<double> box(6 * m);  // lo xyz, hi xyz per cell
  double all_lo[3] = {1e300, 1e300, 1e300}, all_hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t c = 0; c < m; ++c) {
    double* lo = &box[6 * c];
    double* hi = lo + 3;
    for (int a = 0; a < 3; ++a) lo[a] = 1e300, hi[a] = -1e300;
    for (int q = 0; q < 8; ++q)
      for (int a = 0; a < 3; ++a) {
        const double xq = xw[3 * wall_cells_[8 * c + q] + a];
        lo[a] = std::min(lo[a], xq), hi[a] = std::max(hi[a], xq);
      }
    for (int a = 0; a < 3; ++a)
      all_lo[a] = std::min(all_lo[a], lo[a]), all_hi[a] = std::max(all_hi[a], hi[a]);
  }
  const auto& p = s_.particles();
  std::size_t inside = 0, first = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = 1e-6 * p.l[i];
    const double pi[3] = {p.x[i], p.y[i], p.z[i]};
    bool in_box = true;  // the body's bounding box: most particles stop here
    for (int a = 0; a < 3; ++a)
      if (pi[a] <= all_lo[a] + e || pi[a] >= all_hi[a] - e) in_box = false;
    if (!in_box) continue;
    unsigned corners = 0;  // bit k: corner k (x, y, z offsets -e / +e by its bits) covered
    for (std::size_t c = 0; c < m && corners != 0xffu; ++c) {
      const double* lo = &box[6 * c];
      const double* hi = lo + 3;
      // The sides of the tiny cube in this box, per axis: bit 0 the -e side, bit 1 the +e side.
      unsigned side[3];
      for (int a = 0; a < 3; ++a) {
        side[a] = 0;
        if (pi[a] - e >= lo[a] && pi[a] - e <= hi[a]) side[a] |= 1u;
        if (pi[a] + e >= lo[a] && pi[a] + e <= hi[a]) side[a] |= 2u;
      }
      if (!side[0] || !side[1] || !side[2]) continue;
      for (unsigned k = 0; k < 8; ++k)
        if ((side[0] >> (k & 1u) & 1u) && (side[1] >> (k >> 1 & 1u) & 1u) &&
            (side[2] >> (k >> 2 & 1u) & 1u))
          corners |= 1u << k;
    }
    if (corners == 0xffu && inside++ == 0) first = i;
  }
  if (inside > 0) {
    std::ostringstream o;
    o << inside << " fluid particle(s) lie inside the structure's interface cells (the first at ("
      << p.x[first] << ", " << p.y[first] << ", " << p.z[first]
      << ")): leave the structure's volume out of [[fluid.region]]";
    throw fsi::InputError(o.str());
  }
}

void CouplingDriver::step() {
  if (done_) throw fsi::RunError("CouplingDriver::step after the end of the run");
  if (iteration_) return step_implicit();
  // Walls at x^n moving with v^n during the window (PROTOCOL.md "Time stepping").
  const double tau = window_->dt();
  for (std::size_t i = 0; i < x_.size(); ++i) xj_[i] = x_[i] + v_[i] * tau;
  s_.set_body_state(body_, wall_values(xj_, true), wall_values(v_, false), wall_values(a_, false));
  // Never past end_time: the last window ends on it (on the endpoint's clock, T^n + sum dt_j,
  // which both sides compute identically).
  const double left = end_ - (ep_->time() + tau);
  const double dt = step_ ? step_(left) : s_.step(left);
  // The structure's nodes' forces: in 2D each plane node's pair of extruded nodes summed (N/m).
  window_->add(dt,
               plane_ ? fold_node_forces(s_.body_node_forces(body_)) : s_.body_node_forces(body_));
  const bool last = left - dt <= 1e-12 * end_;
  if (static_cast<int>(window_->steps()) < settings_.exchange_every && !last) return;

  const std::vector<double>& mean = window_->mean();
  double total[3] = {0, 0, 0};
  for (std::size_t i = 0; i < mean.size(); ++i) total[i % 3] += mean[i];  // node order
  std::fprintf(sent_, "%llu,%.17g,%.17g,%u,%.17g,%.17g,%.17g\n",
               static_cast<unsigned long long>(ep_->step()), ep_->time(), window_->dt(),
               window_->steps(), total[0], total[1], total[2]);
  std::fflush(sent_);
  const double t0 = fsi::wall_seconds();
  const double window_dt = window_->dt();
  // A checkpoint is asked for with the forces, written by both once the next state is here.
  const bool checkpoint = want_ && want_(last);
  ep_->send_forces(window_dt, mean, window_->steps(), checkpoint);
  window_->reset();
  receive(window_dt);
  due_ = checkpoint && !ended_by_structure_;
  exchange_s_ += fsi::wall_seconds() - t0;
}

// ---- the implicit scheme (PROTOCOL.md "Implicit windows") ----

void CouplingDriver::implicit_pass(double window, const std::vector<double>& x_end) {
  // The path of constant acceleration from x^n, v^n at the window's start to x_end at its end:
  // x(tau) = x^n + v^n tau + a tau^2 / 2 with a = 2 (x_end - x^n - v^n T) / T^2, so that the
  // walls' velocity and acceleration (SolverParams::wall_acceleration) come from the assumed
  // positions alone: the iteration's unknown is x_end, nothing else.
  const std::size_t n3 = x_.size();
  std::vector<double> acc(n3), vel(n3);
  for (std::size_t i = 0; i < n3; ++i)
    acc[i] = 2.0 * (x_end[i] - x_[i] - v_[i] * window) / (window * window);
  const int k = settings_.exchange_every;
  double tau = 0.0;
  while (window - tau > 1e-12 * window) {
    // Steps of window / k (fewer and shorter only where the CFL limit falls inside the window);
    // each sees the walls where they are at its end, as the particles' x* (Eq. 6-10).
    const double target = std::min(window / k, window - tau);
    const double te = tau + target;
    for (std::size_t i = 0; i < n3; ++i) {
      xj_[i] = x_[i] + v_[i] * te + 0.5 * acc[i] * te * te;
      vel[i] = v_[i] + acc[i] * te;
    }
    s_.set_body_state(body_, wall_values(xj_, true), wall_values(vel, false),
                      wall_values(acc, false));
    const double dt = s_.step(window - tau - target < 1e-12 * window ? window - tau : target);
    window_->add(
        dt, plane_ ? fold_node_forces(s_.body_node_forces(body_)) : s_.body_node_forces(body_));
    tau += dt;
  }
}

void CouplingDriver::step_implicit() {
  // The window's length: exchange_every steps of the stable dt at its start, the last window
  // ending on end_time. Every pass of the window keeps it (the structure checks).
  const double left = end_ - ep_->time();
  double window = settings_.exchange_every * s_.stable_dt();
  if (window >= left * (1 - 1e-9)) window = left;
  fsi::State start;  // the solver at the window's start: every pass begins from it
  s_.save_state(start);
  iteration_->start_window(x_);
  // The first pass assumes the structure keeps its last acceleration (the backward difference
  // of the last window, a_): x^n + v^n T + a T^2 / 2.
  std::vector<double> xk(x_.size());
  for (std::size_t i = 0; i < x_.size(); ++i)
    xk[i] = x_[i] + v_[i] * window + (a_.empty() ? 0.0 : 0.5 * a_[i] * window * window);
  bool converged = false;
  for (;;) {
    if (iteration_->iterations() > 0) {
      s_.load_state(start);
      ep_->repeat_window();
    }
    implicit_pass(window, xk);
    const std::vector<double> mean = window_->mean();
    const std::uint32_t steps = window_->steps();
    const double t0 = fsi::wall_seconds();  // the exchange alone (the structure's pass within)
    ep_->send_forces(window, mean, steps, false);
    window_->reset();
    const bool answered = ep_->receive_state(xt_, vt_);
    exchange_s_ += fsi::wall_seconds() - t0;
    if (!answered) {  // the structure ended the run
      done_ = ended_by_structure_ = true;
      return;
    }
    ++passes_;
    converged = iteration_->converged(xk, xt_);
    if (converged || iteration_->iterations() >= settings_.max_iterations) {
      double total[3] = {0, 0, 0};
      for (std::size_t i = 0; i < mean.size(); ++i) total[i % 3] += mean[i];
      std::fprintf(sent_, "%llu,%.17g,%.17g,%u,%.17g,%.17g,%.17g\n",
                   static_cast<unsigned long long>(ep_->step() - 1), ep_->time() - window, window,
                   steps, total[0], total[1], total[2]);
      std::fflush(sent_);
      break;
    }
    xk = iteration_->next(xk, xt_);
  }
  ++windows_;
  max_passes_ = std::max<std::int64_t>(max_passes_, iteration_->iterations());
  residual_sum_ += iteration_->residual();
  residual_max_ = std::max(residual_max_, iteration_->residual());
  iteration_->end_window();
  if (!converged) {
    ++unconverged_;
    if (settings_.stop_on_divergence) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "coupling window %llu (t = %.9g s) did not converge in %d passes: residual "
                    "%.3g > coupling.tolerance = %.3g (coupling.on_divergence = \"stop\")",
                    static_cast<unsigned long long>(ep_->step() - 1), ep_->time() - window,
                    iteration_->iterations(), iteration_->residual(), settings_.tolerance);
      throw fsi::RunError(msg);
    }
  }
  // The window's end: the structure's answer is the state n+1 (within the tolerance of what
  // the fluid's last pass assumed).
  v_old_ = v_;
  x_ = xt_;
  v_ = vt_;
  a_.assign(v_.size(), 0.0);
  for (std::size_t i = 0; i < v_.size(); ++i) a_[i] = (v_[i] - v_old_[i]) / window;
  s_.set_body_state(body_, wall_values(x_, true), wall_values(v_, false), wall_values(a_, false));
  done_ = ep_->time() >= end_ * (1 - 1e-12);
}

void CouplingDriver::summarise(fsi::Json& jc) const {
  jc.set("scheme", std::string(iteration_ ? "implicit" : "staggered"));
  if (!iteration_) return;
  const char* acc = settings_.acceleration == fsi::coupling::Acceleration::constant ? "constant"
                    : settings_.acceleration == fsi::coupling::Acceleration::aitken ? "aitken"
                                                                                    : "iqn-ils";
  jc.set("acceleration", std::string(acc));
  jc.set("tolerance", settings_.tolerance);
  jc.set("max_iterations", static_cast<std::int64_t>(settings_.max_iterations));
  jc.set("windows", windows_);
  jc.set("passes", passes_);
  jc.set("iterations_mean", windows_ ? double(passes_) / double(windows_) : 0.0);
  jc.set("iterations_max", max_passes_);
  jc.set("windows_not_converged", unconverged_);
  jc.set("residual_mean", windows_ ? residual_sum_ / double(windows_) : 0.0);
  jc.set("residual_max", residual_max_);
  jc.set("columns_filtered", static_cast<std::int64_t>(iteration_->columns_filtered()));
}

void CouplingDriver::receive(double window_dt) {
  v_old_ = v_;
  if (!ep_->receive_state(x_, v_)) {
    done_ = ended_by_structure_ = true;
    return;
  }
  // The wire carries positions and velocities only: the nodes' acceleration over the window
  // just exchanged is the velocity change over its length (backward difference), for the wall
  // pressure of fluid accelerating with the wall (SolverParams::wall_acceleration).
  a_.assign(v_.size(), 0.0);
  if (window_dt > 0.0)
    for (std::size_t i = 0; i < v_.size(); ++i) a_[i] = (v_[i] - v_old_[i]) / window_dt;
  // Where the structure is now (frames; the next window).
  s_.set_body_state(body_, wall_values(x_, true), wall_values(v_, false), wall_values(a_, false));
  done_ = ep_->time() >= end_ * (1 - 1e-12);
}

std::vector<double> CouplingDriver::wall_values(const std::vector<double>& node_values,
                                                bool positions) const {
  return plane_ ? extrude_node_values(node_values, positions) : node_values;
}

void CouplingDriver::finish() {
  if (ep_) ep_->goodbye();
}

void CouplingDriver::fail(const std::string& why) noexcept {
  if (ep_) ep_->fail(why);
}

}  // namespace mps
