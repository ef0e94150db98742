// The fluid's side of the staggered explicit coupling (PROTOCOL.md; seed section 4.2, Fig. 5).
//
//   coupling::FluidEndpoint ep(settings, "fluid_mps", dt_initial);
//   InterfaceLayout layout = ep.handshake();      // the structure's nodes and hexahedra
//   std::vector<double> x, v;
//   while (ep.receive_state(x, v)) {              // walls at x^n moving with v^n
//     if (ep.time() >= end_time) break;           // the final state arrived: stop
//     ForceWindow w(...);                         // exchange_every adaptive fluid steps
//     ... w.add(dt_j, nodal_forces_j) ...          // Eq. (41), 1/8 of each cell to its nodes
//     ep.send_forces(w.dt(), w.mean(), w.steps());
//   }
//   ep.goodbye();
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fsi/coupling/channel.hpp"
#include "fsi/coupling/layout.hpp"
#include "fsi/coupling/settings.hpp"

namespace fsi::coupling {

/// What the fluid expects of the structure's layout, when it knows (0 = accept any).
struct LayoutExpectation {
  std::uint32_t node_count = 0;
  std::uint32_t cell_count = 0;
  std::uint64_t layout_hash = 0;
};

class FluidEndpoint {
 public:
  FluidEndpoint(const Settings& settings, std::string solver, double own_dt,
                const std::string& trace_path = "", LayoutExpectation expect = {},
                std::uint16_t protocol_version = 0 /* tests only: claim another version */);
  ~FluidEndpoint();

  /// Binds the endpoint, waits for the structure's hello, checks it, answers with a welcome.
  /// Throws RunError naming both sides' values on a mismatch (after telling the structure).
  InterfaceLayout handshake();
  /// A restarted run (checkpoint): the next handshake declares exchange `step` at `time` as the
  /// start (the structure must restart from the same one) and the clock continues from there.
  void resume(std::uint64_t step, double time) { start_step_ = step, start_time_ = time; }
  /// Waits for the structure's state of the current step. False when the structure said goodbye.
  bool receive_state(std::vector<double>& x, std::vector<double>& v);
  /// Sends the forces (3N, N, time-averaged) of the window [time(), time() + dt] made of
  /// `fluid_steps` fluid steps; then step() and time() advance.
  /// `checkpoint`: ask the structure to checkpoint the state it sends next (PROTOCOL.md,
  /// "Checkpoints"); the fluid checkpoints on receiving it.
  void send_forces(double dt, const std::vector<double>& forces, std::uint32_t fluid_steps,
                   bool checkpoint = false);
  /// The implicit scheme (PROTOCOL.md "Implicit windows"): after the state of step n+1 has been
  /// received, goes back to window n (step() and time() as they were before its forces went);
  /// the next send_forces redoes it (kRepeatWindow), with the same dt, and the structure answers
  /// with state n+1 anew. Only with a structure that declared kCanRepeatWindow.
  void repeat_window();
  /// Times repeat_window() was called.
  std::uint64_t repeats() const { return repeats_; }
  /// Ends the run: sends goodbye and, unless the structure said it first, waits for its goodbye.
  void goodbye();
  void fail(const std::string& why) noexcept;

  std::uint64_t step() const { return step_; }
  double time() const { return time_; }
  const PeerInfo& peer() const { return peer_; }
  ChannelStats stats() const;

 private:
  Settings settings_;
  std::string solver_;
  double own_dt_;
  LayoutExpectation expect_;
  std::uint16_t version_;
  std::unique_ptr<Channel> channel_;
  InterfaceLayout layout_;
  PeerInfo peer_;
  std::uint64_t step_ = 0, start_step_ = 0, repeats_ = 0;
  double time_ = 0.0, start_time_ = 0.0;
  double window_time_ = 0.0, window_dt_ = 0.0;  // the last window sent: T^n, its dt
  bool repeat_next_ = false;                    // the next forces redo window step_
  bool hello_ = false;  // a structure's first message has arrived (fail() tells it why)
  bool state_received_ = false, said_goodbye_ = false, peer_goodbye_ = false, failed_ = false;
};

}  // namespace fsi::coupling
