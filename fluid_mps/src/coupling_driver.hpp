// The fluid's side of a coupled run (interface/PROTOCOL.md; seed section 4.2, Fig. 5; GUIDE
// section 3): the structure's interface hexahedra (a plane scene's quadrilaterals, extruded to
// unit-depth hexahedra) become one moving wall body of the solver (ghost cells, Eq. 29-40), and
// the wall force of Eq. 41 goes back as nodal forces (2D: per metre of depth).
//
//   CouplingDriver d(settings, out_dir, solver, no_slip, end_time);
//   d.connect();                      // handshake, first state, the body
//   while (!d.done()) { d.step(); ... output ... }
//   d.finish();                       // goodbye
//
// Each exchange: the structure's state x^n, v^n at T^n arrives; `exchange_every` fluid steps
// follow with the walls at x^n + v^n (t - T^n) (the peer's view of the window, PROTOCOL.md);
// the nodal forces are time-averaged over the window (ForceWindow, so that the structure
// receives the impulse the fluid exerted) and sent; the last window ends exactly at end_time.
//
// coupling.scheme = "implicit" (PROTOCOL.md "Implicit windows"): step() runs a whole window and
// repeats it until the structure's answer agrees with the interface positions the fluid assumed
// (WindowIteration): the solver's state at the window's start is kept in memory (the checkpoint's
// fields, Solver::save_state) and restored before every repeat, so that the caller sees only
// converged windows (probes, frames, logs). During a pass the walls move on the path of
// constant acceleration from x^n, v^n to the assumed end positions x_k, each fluid step seeing
// them where they are at its end (the particles' own x* of Eq. 6-10).
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fsi/coupling/fluid_endpoint.hpp"
#include "fsi/coupling/force_window.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/coupling/window_iteration.hpp"
#include "fsi/state.hpp"
#include "mps/solver.hpp"

namespace fsi {
class Json;
}

namespace mps {

class CouplingDriver {
 public:
  CouplingDriver(const fsi::coupling::Settings& settings, const std::string& out_dir, Solver& s,
                 bool no_slip, double end_time);
  ~CouplingDriver();
  CouplingDriver(const CouplingDriver&) = delete;
  CouplingDriver& operator=(const CouplingDriver&) = delete;

  /// A check of the structure's first state (node positions, cells) before it becomes a wall:
  /// throws fsi::InputError for a body the scene cannot hold (Scene::check_body).
  using BodyCheck =
      std::function<void(const std::vector<double>&, const std::vector<std::uint32_t>&)>;
  void set_body_check(BodyCheck check) { check_body_ = std::move(check); }

  /// Binds, waits for the structure's hello and its first state, and adds the interface as the
  /// moving wall body "structure". Throws fsi::InputError when the body check refuses it or when
  /// fluid particles lie inside the structure's cells (the case must leave the body's volume
  /// out of [[fluid.region]]).
  void connect();
  /// One fluid step inside the current window; at the window's end sends the forces and waits
  /// for the next state.
  void step();
  /// The final state (at end_time) arrived, or the structure ended the run.
  bool done() const { return done_; }
  /// Goodbye to the structure (after done()).
  void finish();
  /// Tells the structure why we stop (best effort, never throws).
  void fail(const std::string& why) noexcept;
  /// The coupling scheme's figures for summary.json's "coupling" (the scheme; implicit: passes
  /// per window, residuals, windows that did not converge).
  void summarise(fsi::Json& jc) const;
  /// Whether this run's windows can be checkpointed (the staggered scheme).
  bool checkpoints() const { return settings_.scheme == fsi::coupling::Scheme::staggered; }

  int body() const { return body_; }
  /// The structure's interface as hexahedra of the body's nodes (2D: the extruded quadrilaterals).
  const std::vector<std::uint32_t>& wall_cells() const { return wall_cells_; }
  /// Takes the fluid's steps in place of Solver::step (several ranks: RankCrew::step, which
  /// gives every rank the body's state first).
  void set_stepper(std::function<double(double)> step) { step_ = std::move(step); }
  std::uint64_t exchanges() const { return ep_->step(); }
  const fsi::coupling::FluidEndpoint& endpoint() const { return *ep_; }
  const fsi::coupling::InterfaceLayout& layout() const { return layout_; }
  /// Solver-thread wall time spent in send_forces + receive_state (waiting for the structure
  /// included), s.
  double exchange_seconds() const { return exchange_s_; }
  // ---- checkpoints (docs/running.md): both sides at the same exchange ----
  /// Asked at the end of every window, before its forces go (the argument: the run's last
  /// window): true asks the structure to checkpoint the state it sends next; once that state
  /// has arrived, take_checkpoint_due() is true.
  void set_checkpoint_request(std::function<bool(bool)> want) { want_ = std::move(want); }
  /// A checkpoint was asked for with the window just exchanged: the fluid writes its own now
  /// (the call clears it).
  bool take_checkpoint_due() {
    const bool due = due_;
    due_ = false;
    return due;
  }
  /// The driver's part of a checkpoint under "coupling/": the state of the window just started,
  /// the endpoint's clock, forces_sent.csv's length, the coupling figures.
  void save_state(fsi::State& st) const;
  /// Before connect(): the handshake then declares the checkpoint's exchange, and connect()
  /// checks that the structure's first state is the state the checkpoint holds (both sides
  /// restarted from the same exchange of the same run).
  void resume_from(const fsi::State& st);
  /// True when the structure said goodbye before end_time.
  bool ended_by_structure() const { return ended_by_structure_; }

 private:
  void receive(double window_dt);
  void step_implicit();
  /// One pass of an implicit window of length `window` with the walls on their path from the
  /// window's start (x_, v_) to `x_end`; the forces accumulate in window_.
  void implicit_pass(double window, const std::vector<double>& x_end);
  std::unique_ptr<fsi::coupling::WindowIteration> iteration_;
  std::vector<double> xt_, vt_;  // the structure's answer to the last pass
  std::int64_t windows_ = 0, passes_ = 0, max_passes_ = 0, unconverged_ = 0;
  double residual_sum_ = 0.0, residual_max_ = 0.0;  // the accepted passes' residuals
  std::function<bool(bool)> want_;
  std::function<double(double)> step_;  // empty: s_.step
  bool due_ = false;
  const fsi::State* resume_ = nullptr;
  std::uint64_t ep_resume_step_ = 0;
  double ep_resume_time_ = 0.0;
  void refuse_particles_inside() const;
  /// The structure's node values (N x 3) as the wall body's: in 3D themselves, in 2D their
  /// unit-depth extrusion (2N x 3, plane_body.hpp; `positions`: y = -0.5 and +0.5).
  std::vector<double> wall_values(const std::vector<double>& node_values, bool positions) const;
  bool plane_ = false;                     // a plane scene: quadrilaterals extruded to hexahedra
  std::vector<std::uint32_t> wall_cells_;  // the wall body's hexahedra (8 node ids each)
  BodyCheck check_body_;
  fsi::coupling::Settings settings_;
  std::string out_dir_;
  Solver& s_;
  bool no_slip_;
  double end_;
  std::unique_ptr<fsi::coupling::FluidEndpoint> ep_;
  fsi::coupling::InterfaceLayout layout_;
  std::unique_ptr<fsi::coupling::ForceWindow> window_;
  std::vector<double> x_, v_, xj_;
  std::vector<double> v_old_, a_;  // velocities before the last exchange; node accelerations
  int body_ = -1;
  bool done_ = false, ended_by_structure_ = false;
  double exchange_s_ = 0.0;
  std::FILE* sent_ = nullptr;  // forces_sent.csv
};

}  // namespace mps
