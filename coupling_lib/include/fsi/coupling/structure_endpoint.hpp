// The structure's side of the staggered explicit coupling (PROTOCOL.md; seed section 4.2, Fig. 5;
// GUIDE section 3). A structure solver needs five calls:
//
//   coupling::StructureEndpoint ep(settings, "my_solver", own_dt);
//   ep.handshake(layout);                          // once: declares nodes and hexahedra
//   for (;;) {
//     ep.send_state(x, v);                         // node positions, velocities at ep.time()
//     if (!ep.receive_forces(f, dt)) break;        // fluid advanced dt; false: it said goodbye
//     advance(dt, f);                              // exactly dt, subcycling inside if needed
//   }
//   ep.goodbye();
//
// The endpoint keeps the step index n and the time T^n (T^{n+1} = T^n + dt with the fluid's dt, so
// both sides compute bit-identical times) and refuses any message out of that order.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fsi/coupling/channel.hpp"
#include "fsi/coupling/layout.hpp"
#include "fsi/coupling/settings.hpp"

namespace fsi::coupling {

class StructureEndpoint {
 public:
  /// `solver`: this program's name (for the peer's messages); `own_dt`: its nominal step, s
  /// (0 = not limited). `trace_path`: coupling_trace.csv when settings.trace, else ignored.
  StructureEndpoint(const Settings& settings, std::string solver, double own_dt,
                    const std::string& trace_path = "");
  ~StructureEndpoint();

  /// Declares (before handshake()) that this solver can repeat a window: it keeps the state it
  /// held when a window's first forces arrived and goes back to it whenever window_repeated()
  /// is true (the implicit scheme, PROTOCOL.md "Implicit windows"). A fluid running
  /// coupling.scheme = "implicit" refuses a structure that has not declared it.
  void set_can_repeat(bool can) { can_repeat_ = can; }
  /// Connects to the fluid, declares the layout and checks the fluid's answer (protocol version,
  /// units, case hash, exchange_every, end_time, the layout it received). Throws RunError naming
  /// both sides' values on a mismatch, or on a timeout.
  PeerInfo handshake(const InterfaceLayout& layout);
  /// A restarted run (checkpoint): the next handshake declares exchange `step` at `time` as the
  /// start (the fluid must restart from the same one) and the clock continues from there.
  void resume(std::uint64_t step, double time) { start_step_ = step, start_time_ = time; }
  /// Sends positions and velocities (3N each, m and m/s) for step() and time().
  void send_state(const std::vector<double>& x, const std::vector<double>& v);
  /// Same, from arrays of 3N doubles each that the caller owns (the C API and its Python module
  /// hand their arrays straight to the message: no copy on the way).
  void send_state(const double* x, const double* v);
  /// Waits for the forces (3N, N) of the current window; on return `dt` is the window length and
  /// step()/time() have advanced. Returns false when the fluid ended the run with a goodbye.
  bool receive_forces(std::vector<double>& forces, double& dt);
  /// Same, into an array of 3N doubles the caller owns (decoded straight from the message).
  bool receive_forces(double* forces, double& dt);
  /// The layout declared by handshake().
  const InterfaceLayout& layout() const { return layout_; }
  /// Ends the run: sends goodbye and, unless the fluid said it first, waits for its goodbye.
  void goodbye();
  /// Tells the fluid we stop on an error (best effort, never throws).
  void fail(const std::string& why) noexcept;

  std::uint64_t step() const { return step_; }
  double time() const { return time_; }
  std::uint32_t fluid_steps_last() const { return fluid_steps_; }
  /// The last forces asked for a checkpoint of the state to be sent next (PROTOCOL.md).
  bool checkpoint_requested() const { return checkpoint_; }
  /// The last forces redo the window just advanced (kRepeatWindow): go back to the state held
  /// when that window's first forces arrived, then advance with these. False: a new window
  /// starts from the current state (keep it, if this solver can repeat windows).
  bool window_repeated() const { return repeated_; }
  /// Windows repeated so far.
  std::uint64_t repeats() const { return repeats_; }
  ChannelStats stats() const;

 private:
  Settings settings_;
  std::string solver_;
  double own_dt_;
  std::unique_ptr<Channel> channel_;
  InterfaceLayout layout_;
  std::uint64_t step_ = 0, start_step_ = 0, repeats_ = 0;
  double time_ = 0.0, start_time_ = 0.0;
  double window_time_ = 0.0, window_dt_ = 0.0;  // the last window advanced: T^n, its dt
  bool checkpoint_ = false, can_repeat_ = false, repeated_ = false;
  std::uint32_t fluid_steps_ = 0;
  bool state_sent_ = false, said_goodbye_ = false, peer_goodbye_ = false, failed_ = false;
};

}  // namespace fsi::coupling
