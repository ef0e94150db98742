// fsi_conformance (also `fsi conformance`): drives a structure solver through the protocol's
// cases (interface/PROTOCOL.md) and prints which it handles as the protocol says. It plays the
// fluid on a raw Channel (not FluidEndpoint), so it can also send what a correct fluid never
// sends: a welcome with another case hash, units or layout, a NaN force, forces out of order,
// another protocol version, silence. Each case starts the solver afresh as
//   sh -c 'COMMAND "$@"' CASE --out DIR/<case>/structure --set ... --endpoint ipc://...
// and judges its exit status, its timing and what it sent. A solver built on coupling_lib (C++,
// the C API, the Python module) passes them by construction; one that implements the protocol
// itself learns here where it does not.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/channel.hpp"
#include "fsi/coupling/layout.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi_interface/wire.hpp"

namespace {

const char* kHelp =
    R"(usage: fsi_conformance --peer 'COMMAND' CASE.toml [--out DIR] [--set key=value ...]
                       [--only NAME,NAME] [--windows N] [--jobs N] [--list]
       fsi conformance ... (the same)

Drives a structure solver through the coupling protocol's cases (interface/PROTOCOL.md) and
prints one line per case: PASS or FAIL, the time it took, and why. This program plays the fluid;
COMMAND is the structure, started for each case as
  sh -c 'COMMAND "$@"' CASE.toml --out DIR/<case>/structure --set ... --endpoint ipc://...
so COMMAND may carry arguments and variables ('python3 my_body.py', 'env X=1 ./solver').
CASE.toml is a scene the solver can run ([structure] as it expects it); end_time should be short:
the normal cases run N windows of end_time / N (--windows, default 8) with zero forces.
--jobs N runs N cases at a time (default 1), each on its own endpoint.
The coupling timeouts are shortened for the run (their overrides are passed to the solver too):
  coupling.heartbeat_interval=0.1 coupling.peer_timeout=1.0 coupling.connect_timeout=1.5
  coupling.step_timeout=2.5

cases (--list prints them):
  normal_run            handshake, N windows, the fluid's goodbye: answer goodbye, exit 0
  fluid_ends_early      the fluid says goodbye after 2 windows: answer goodbye, exit 0
  slow_fluid            a window takes 1.5 x peer_timeout (< step_timeout), with heartbeats:
                        no failure, exit 0
  version_mismatch      the fluid speaks protocol version + 1: refuse, exit 1
  case_hash_mismatch    the welcome has another case hash: refuse (tell the fluid), exit 1
  units_mismatch        the welcome has other units: refuse, exit 1
  end_time_mismatch     the welcome has another end_time: refuse, exit 1
  exchange_every_mismatch  the welcome has another exchange_every: refuse, exit 1
  dimension_mismatch    the welcome is of the other dimension (a 2D fluid for a 3D structure,
                        or the reverse): refuse (tell the fluid), exit 1, its last line
                        naming both dimensions
  start_step_mismatch   the welcome restarts from exchange 5: refuse (tell the fluid), exit 2
  wrong_layout          the welcome echoes another layout (N + 1 nodes): refuse, exit 1
  layout_refused        the fluid refuses the layout with an error: stop, exit 1
  nan_forces            a NaN force at window 2: refuse (tell the fluid), exit 1
  out_of_order_forces   forces of step n + 1 at window 2: refuse (tell the fluid), exit 1
  fluid_error           the fluid sends an error at window 2: stop at once, exit 1
  fluid_vanishes        the fluid closes its socket at window 2: stop within 1 s, exit 1
  fluid_stalls          the fluid goes silent (no heartbeat): stop within 2 x peer_timeout, exit 1
  fluid_stuck           heartbeats but no forces: stop after step_timeout, exit 1
  no_fluid              nobody binds the endpoint: stop after connect_timeout, exit 1
  bad_case_file         a case file that does not exist: a last line naming it, exit 2

Output: DIR/<case>/structure.log (the solver's stdout and stderr), DIR/summary.json.
Exit status: 0 every case passed, 1 a case failed, 2 bad input.
)";

// The overrides every case passes to the solver (and applies to its own copy of the case, so
// that both compute the same case hash): short timeouts keep the whole run to seconds.
const std::vector<std::string> kTiming = {
    "coupling.heartbeat_interval=0.1", "coupling.peer_timeout=1.0", "coupling.connect_timeout=1.5",
    "coupling.step_timeout=2.5"};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ---- the solver under test, a child process in its own process group ----
class Peer {
 public:
  Peer(const std::string& command, const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> a = {"/bin/sh", "-c", command + " \"$@\"", "sh"};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    started_ = now_s();
    pid_ = fork();
    if (pid_ < 0) throw fsi::RunError("fork failed");
    if (pid_ == 0) {
      setpgid(0, 0);  // its own group: a timeout kills the shell and what it started
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) dup2(fd, 1), dup2(fd, 2), close(fd);
      execv(argv[0], argv.data());
      _exit(127);
    }
    setpgid(pid_, pid_);
  }
  ~Peer() {
    if (code_ == kRunning) kill_now();
  }
  /// The exit status (128 + signal), or -1 when it did not exit within `timeout_s` (then killed).
  int wait(double timeout_s) {
    const double t0 = now_s();
    while (code_ == kRunning) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        exited_ = now_s();
        break;
      }
      if (now_s() - t0 > timeout_s) {
        kill_now();
        code_ = -1;
        exited_ = now_s();
        break;
      }
      sleep_s(0.005);
    }
    return code_;
  }
  double lifetime() const { return exited_ - started_; }
  /// Non-blocking: whether it has exited (then wait() returns its status at once).
  bool exited() {
    if (code_ != kRunning) return true;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) != pid_) return false;
    code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    exited_ = now_s();
    return true;
  }
  int code() const { return code_; }

 private:
  static constexpr int kRunning = -1000;
  void kill_now() {
    ::kill(-pid_, SIGKILL);
    int st = 0;
    waitpid(pid_, &st, 0);
  }
  pid_t pid_ = -1;
  int code_ = kRunning;
  double started_ = 0, exited_ = 0;
};

// What every case knows: the scene as the solver resolves it, and where things go.
struct Context {
  std::string command, case_path, dir;
  std::vector<std::string> overrides;  // the user's, then kTiming
  fsi::coupling::Settings settings;
  int windows = 8;
  int jobs = 1;
  std::atomic<int> serial{0};
};

// The fluid's side on a raw channel: every message of the protocol, well-formed or not.
class Fluid {
 public:
  Fluid(const Context& ctx, const std::string& endpoint, std::uint16_t version)
      : s_(ctx.settings), version_(version) {
    fsi::coupling::ChannelOptions o;
    o.endpoint = endpoint;
    o.bind = true;
    o.self = "fluid (fsi_conformance)";
    o.peer = "structure";
    o.heartbeat_interval = s_.heartbeat_interval;
    o.peer_timeout = s_.peer_timeout;
    // Our own wait for the solver's first message is long: its start-up (an FE mesh, Python's
    // imports) on a busy machine is not what connect_timeout judges.
    o.connect_timeout = 60;
    o.version = version;
    ch_ = std::make_unique<fsi::coupling::Channel>(o);
  }

  /// The structure's hello, checked field by field against the case: every problem is a reason
  /// for the case (and the conformance run) to fail.
  void hello() {
    // In slices, watching the solver: one that exits before its hello (a wrong command, a case
    // it refuses) is reported at once, not after our 60 s wait for a slow start.
    fsi::coupling::Received r;
    for (const double t0 = now_s();;) {
      if (peer_gone_ && peer_gone_())
        throw fsi::RunError("the solver exited (" + peer_status_() + ") before its hello");
      try {
        r = ch_->receive(0.25, "the structure's hello");
        break;
      } catch (const fsi::RunError& e) {
        // Only our own slice's timeout is waited on again; a fault of the channel ends it.
        if (std::string(e.what()).rfind("timed out after", 0) != 0 || now_s() - t0 > 60) throw;
      }
    }
    if (r.type() != fsi::wire::MessageType::hello)
      throw fsi::RunError(std::string("first message is a ") + fsi::wire::to_string(r.type()) +
                          ", not a hello");
    if (r.header.step != 0 || r.header.time != 0)
      problem("hello carries step " + std::to_string(r.header.step) +
              ", t = " + fmt("%.17g", r.header.time) + " (must be 0, 0)");
    hs_ = fsi::wire::decode_handshake(r.payload, r.size, true);
    if (hs_.units != static_cast<std::uint32_t>(fsi::wire::Units::si))
      problem("hello: units " + std::to_string(hs_.units) + " (1 = SI)");
    if (hs_.case_hash != s_.case_hash)
      problem("hello: case hash " + fsi::coupling::hex64(hs_.case_hash) + ", the case has " +
              fsi::coupling::hex64(s_.case_hash) +
              " (does the solver read CASE with every --set override?)");
    if (hs_.exchange_every != static_cast<std::uint32_t>(s_.exchange_every))
      problem("hello: exchange_every " + std::to_string(hs_.exchange_every) + ", the case has " +
              std::to_string(s_.exchange_every));
    if (hs_.end_time != s_.end_time)
      problem("hello: end_time " + fmt("%.17g", hs_.end_time) + ", the case has " +
              fmt("%.17g", s_.end_time));
    if (hs_.node_count == 0 || hs_.cell_count == 0)
      problem("hello declares " + std::to_string(hs_.node_count) + " nodes, " +
              std::to_string(hs_.cell_count) + " cells (an interface needs both)");
    if (hs_.dimension != static_cast<std::uint32_t>(s_.dimension))
      problem("hello: dimension " + std::to_string(hs_.dimension) + ", the case has " +
              std::to_string(s_.dimension) + " (does the solver read the case's dimension?)");
    if (fsi::wire::layout_hash(hs_.node_count, hs_.cells,
                               fsi::wire::nodes_per_cell(hs_.dimension)) != hs_.layout_hash)
      problem("hello: layout hash does not match its connectivity");
    for (std::uint32_t c : hs_.cells)
      if (c >= hs_.node_count) {
        problem("hello: node index " + std::to_string(c) + " >= node_count " +
                std::to_string(hs_.node_count));
        break;
      }
    if (hs_.start_step != 0)
      problem("hello: start_step " + std::to_string(hs_.start_step) +
              " (a fresh run starts at exchange 0)");
    if (!(std::isfinite(hs_.own_dt) && hs_.own_dt >= 0))
      problem("hello: own_dt " + fmt("%g", hs_.own_dt));
    solver_ = hs_.solver;
  }
  /// The welcome a correct fluid sends, after `edit` (the mismatch cases change a field).
  void welcome(const std::function<void(fsi::wire::Handshake&)>& edit = {}) {
    fsi::wire::Handshake w = hs_;
    w.cells.clear();
    w.solver = "fsi_conformance";
    w.own_dt = 0;
    w.case_hash = s_.case_hash;
    w.exchange_every = static_cast<std::uint32_t>(s_.exchange_every);
    w.end_time = s_.end_time;
    w.dimension = static_cast<std::uint32_t>(s_.dimension);
    if (edit) edit(w);
    fsi::wire::Header h;
    h.version = version_;
    h.type = static_cast<std::uint16_t>(fsi::wire::MessageType::welcome);
    ch_->send(fsi::wire::encode_handshake(h, w, false));
  }
  /// The state of the current step: type, step, time (bit for bit), size, finiteness.
  /// False when the structure said goodbye instead.
  bool state() {
    auto r = ch_->receive(s_.step_timeout, "the state of step " + std::to_string(step_));
    if (r.type() == fsi::wire::MessageType::goodbye) return peer_bye_ = true, false;
    if (r.type() == fsi::wire::MessageType::error)
      throw fsi::RunError("the structure stopped with an error: " +
                          fsi::wire::decode_text(r.payload, r.size, nullptr));
    if (r.type() != fsi::wire::MessageType::state)
      throw fsi::RunError(std::string("expected a state, got a ") + fsi::wire::to_string(r.type()));
    if (r.header.step != step_ || r.header.time != time_)
      problem("state of step " + std::to_string(r.header.step) +
              " at t = " + fmt("%.17g", r.header.time) + ", expected step " +
              std::to_string(step_) + " at t = " + fmt("%.17g", time_));
    const std::size_t n3 = 3 * std::size_t(hs_.node_count);
    x_.resize(n3), v_.resize(n3);
    bool finite = false;
    fsi::wire::decode_state(r.payload, r.size, hs_.node_count, x_.data(), v_.data(), &finite);
    if (!finite)
      problem("non-finite position or velocity in the state of step " + std::to_string(step_));
    return true;
  }
  /// Forces for the window [time, time + dt]: zero, or with a NaN at one node, or stamped with
  /// another step.
  void forces(double dt, bool nan = false, std::uint64_t step_offset = 0) {
    fsi::wire::Header h;
    h.version = version_;
    h.type = static_cast<std::uint16_t>(fsi::wire::MessageType::forces);
    h.step = step_ + step_offset;
    h.time = time_;
    h.dt = dt;
    std::vector<double> f(3 * std::size_t(hs_.node_count), 0.0);
    if (nan) f[3 * (hs_.node_count / 2) + 2] = std::nan("");
    ch_->send(fsi::wire::forces_message_bytes(hs_.node_count), [&](unsigned char* m) {
      fsi::wire::encode_forces(m, h, f.data(), hs_.node_count, 1);  // unchecked: NaN goes out
    });
    last_step_ = step_, last_time_ = time_, last_dt_ = dt;
    ++step_;
    time_ = time_ + dt;
  }
  /// The implicit scheme's repeat (PROTOCOL.md "Implicit windows") of the last window: the same
  /// step, time, dt and (zero) forces with kRepeatWindow; `step_offset` -1 stamps it with the
  /// window before (out of order). The next state is that of step last + 1 again.
  void repeat(std::int64_t step_offset = 0) {
    fsi::wire::Header h;
    h.version = version_;
    h.type = static_cast<std::uint16_t>(fsi::wire::MessageType::forces);
    h.step = static_cast<std::uint64_t>(static_cast<std::int64_t>(last_step_) + step_offset);
    h.time = last_time_;
    h.dt = last_dt_;
    std::vector<double> f(3 * std::size_t(hs_.node_count), 0.0);
    ch_->send(fsi::wire::forces_message_bytes(hs_.node_count), [&](unsigned char* m) {
      fsi::wire::encode_forces(m, h, f.data(), hs_.node_count, 1, nullptr, false, true);
    });
    step_ = last_step_ + 1;
    time_ = last_time_ + last_dt_;
  }
  /// Whether the structure's hello declares that it can repeat a window.
  bool can_repeat() const { return (hs_.capabilities & fsi::wire::kCanRepeatWindow) != 0; }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& v() const { return v_; }
  void text(fsi::wire::MessageType type, const std::string& what) {
    fsi::wire::Header h;
    h.version = version_;
    h.type = static_cast<std::uint16_t>(type);
    h.step = step_;
    h.time = time_;
    ch_->send(fsi::wire::encode_text(h, 0, what));
    ch_->closing();
  }
  /// After our goodbye: the structure's answer.
  bool answered_goodbye(double timeout_s) {
    const double t0 = now_s();
    while (now_s() - t0 < timeout_s) {
      auto r = ch_->receive(timeout_s, "the structure's goodbye");
      if (r.type() == fsi::wire::MessageType::goodbye) return true;
      if (r.type() == fsi::wire::MessageType::error) return false;
    }
    return false;
  }
  /// After the structure should have refused something: did it tell us (an error message)?
  bool told_us_error(double timeout_s) {
    try {
      auto r = ch_->receive(timeout_s, "the structure's error message");
      return r.type() == fsi::wire::MessageType::error;
    } catch (const std::exception& e) {
      // Our channel itself may have stopped on the structure's error (as it does on a version
      // mismatch) or on its closed connection.
      return std::string(e.what()).find("error") != std::string::npos &&
             std::string(e.what()).find("closed without") == std::string::npos;
    }
  }
  /// How hello() learns that the solver has exited, and its status in words.
  void watch_peer(std::function<bool()> gone, std::function<std::string()> status) {
    peer_gone_ = std::move(gone);
    peer_status_ = std::move(status);
  }
  /// Stops our heartbeats: from now on the structure hears nothing.
  void go_silent() { ch_->closing(); }
  void vanish() { ch_.reset(); }

  double time() const { return time_; }
  const std::string& solver() const { return solver_; }
  const std::vector<std::string>& problems() const { return problems_; }
  const fsi::wire::Handshake& hs() const { return hs_; }

 private:
  void problem(const std::string& p) { problems_.push_back(p); }
  fsi::coupling::Settings s_;
  std::uint16_t version_;
  std::unique_ptr<fsi::coupling::Channel> ch_;
  fsi::wire::Handshake hs_;
  std::string solver_;
  std::vector<std::string> problems_;
  std::vector<double> x_, v_;
  std::uint64_t step_ = 0, last_step_ = 0;
  double time_ = 0, last_time_ = 0, last_dt_ = 0;
  bool peer_bye_ = false;
  std::function<bool()> peer_gone_;
  std::function<std::string()> peer_status_;
};

struct Outcome {
  bool pass = false;
  std::string detail;
};

// One case: what the fluid does, what the solver must do.
struct Case {
  std::string name;
  int expect_exit;    // 0, 1 or 2
  double deadline_s;  // the solver must have exited within this, from its start
  bool expect_error;  // it must tell the fluid why it stops (an error message)
  std::uint16_t version_offset;
  bool bind = true;       // no_fluid: nobody binds
  bool bad_case = false;  // bad_case_file: a path that does not exist
  // What the fluid does; anything it writes to o.detail is a reason the case fails.
  std::function<void(Fluid&, const Context&, Outcome&)> script;
  // Words the solver's last line must contain (its one-line reason).
  std::vector<std::string> last_line_names = {};
};

// `windows` windows from window `first` on; the run's last window ends on end_time exactly.
void run_windows(Fluid& f, const Context& ctx, int windows, int first = 0) {
  const double dt = ctx.settings.end_time / ctx.windows;
  for (int n = first; n < first + windows; ++n) {
    if (!f.state())
      throw fsi::RunError("the structure said goodbye at window " + std::to_string(n) +
                          ", before the end");
    f.forces(n + 1 == ctx.windows ? ctx.settings.end_time - f.time() : dt);
  }
}

std::vector<Case> all_cases(const Context& ctx) {
  using fsi::wire::Handshake;
  using fsi::wire::MessageType;
  const double pt = ctx.settings.peer_timeout, st = ctx.settings.step_timeout,
               ct = ctx.settings.connect_timeout;
  const double start = 8.0;  // a solver's start-up (Python imports, FE meshes) on a busy machine
  auto mismatch = [&](std::function<void(Handshake&)> edit) {
    return [edit](Fluid& f, const Context&, Outcome&) {
      f.hello();
      f.welcome(edit);
    };
  };
  std::vector<Case> c;
  c.push_back({"normal_run", 0, start + 30, false, 0, true, false,
               [pt](Fluid& f, const Context& ctx, Outcome& o) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, ctx.windows);
                 if (!f.state()) throw fsi::RunError("no final state at end_time");
                 f.text(MessageType::goodbye, "finished");
                 if (!f.answered_goodbye(pt)) o.detail += "it did not answer our goodbye";
               }});
  c.push_back({"fluid_ends_early", 0, start + 30, false, 0, true, false,
               [pt](Fluid& f, const Context& ctx, Outcome& o) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.text(MessageType::goodbye, "finished");
                 if (!f.answered_goodbye(pt)) o.detail += "it did not answer our goodbye";
               }});
  c.push_back({"slow_fluid", 0, start + 30 + 2 * pt, false, 0, true, false,
               [pt](Fluid& f, const Context& ctx, Outcome& o) {
                 f.hello();
                 f.welcome();
                 f.state();
                 // Longer than peer_timeout, shorter than step_timeout: only our channel's
                 // heartbeats keep us alive meanwhile.
                 sleep_s(std::min(1.5 * pt, 0.5 * (pt + ctx.settings.step_timeout)));
                 f.forces(ctx.settings.end_time / ctx.windows);
                 run_windows(f, ctx, ctx.windows - 1);
                 if (!f.state()) throw fsi::RunError("no final state at end_time");
                 f.text(MessageType::goodbye, "finished");
                 if (!f.answered_goodbye(pt)) o.detail += "it did not answer our goodbye";
               }});
  c.push_back({"version_mismatch", 1, start + 3, false, 1, true, false,
               [](Fluid& f, const Context&, Outcome&) { f.hello(); }});
  c.push_back({"case_hash_mismatch", 1, start + 3, true, 0, true, false,
               mismatch([](Handshake& w) { w.case_hash ^= 0x5a5a5a5aull; })});
  c.push_back({"units_mismatch", 1, start + 3, true, 0, true, false,
               mismatch([](Handshake& w) { w.units = 7; })});
  c.push_back({"end_time_mismatch", 1, start + 3, true, 0, true, false,
               mismatch([](Handshake& w) { w.end_time *= 2; })});
  c.push_back({"exchange_every_mismatch", 1, start + 3, true, 0, true, false,
               mismatch([](Handshake& w) { w.exchange_every += 1; })});
  // Protocol version 3: a fluid of the other dimension (the one-line refusal names both).
  c.push_back({"dimension_mismatch",
               1,
               start + 3,
               true,
               0,
               true,
               false,
               mismatch([](Handshake& w) { w.dimension = 5 - w.dimension; }),
               {"2D", "3D"}});
  // Protocol version 2: a welcome declaring a restart from another exchange (two checkpoints
  // that do not belong together) is bad input.
  c.push_back({"start_step_mismatch", 2, start + 3, true, 0, true, false,
               mismatch([](Handshake& w) { w.start_step += 5; })});
  c.push_back({"wrong_layout", 1, start + 3, true, 0, true, false, mismatch([](Handshake& w) {
                 w.node_count += 1;
                 w.layout_hash = fsi::wire::layout_hash(w.node_count, {},
                                                        fsi::wire::nodes_per_cell(w.dimension));
               })});
  c.push_back({"layout_refused", 1, start + 3, false, 0, true, false,
               [](Fluid& f, const Context&, Outcome&) {
                 f.hello();
                 f.text(MessageType::error,
                        "fluid (fsi_conformance): handshake refused: interface layout: the fluid "
                        "expects another layout (conformance case layout_refused)");
               }});
  // Version 4, the implicit scheme: a structure that declares kCanRepeatWindow must answer a
  // repeated window with the state its first pass gave, bit for bit (the same forces from the
  // same start); one that does not declare it is run normally here.
  c.push_back({"repeated_window", 0, start + 30, false, 0, true, false,
               [pt](Fluid& f, const Context& ctx, Outcome& o) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 const double dt = ctx.settings.end_time / ctx.windows;
                 if (f.can_repeat()) {
                   // Window 2, then its repeat: state 3 twice.
                   if (!f.state()) throw fsi::RunError("goodbye before the repeated window");
                   f.forces(ctx.windows == 3 ? ctx.settings.end_time - f.time() : dt);
                   if (!f.state()) throw fsi::RunError("goodbye after the window");
                   const std::vector<double> x1 = f.x(), v1 = f.v();
                   f.repeat();
                   if (!f.state()) throw fsi::RunError("goodbye after the repeat");
                   for (std::size_t i = 0; i < x1.size(); ++i)
                     if (f.x()[i] != x1[i] || f.v()[i] != v1[i]) {
                       o.detail +=
                           "the repeated window's state differs from its first pass at "
                           "node " +
                           std::to_string(i / 3) +
                           " (a repeat must start again from the window's start)";
                       break;
                     }
                   if (ctx.windows > 3) {  // the rest of the run, from window 3
                     f.forces(ctx.windows == 4 ? ctx.settings.end_time - f.time() : dt);
                     run_windows(f, ctx, ctx.windows - 4, 4);
                     if (!f.state()) throw fsi::RunError("no final state at end_time");
                   }
                 } else {
                   // A case that runs the implicit scheme needs the capability: a fluid would
                   // refuse this structure at the handshake.
                   if (ctx.settings.scheme == fsi::coupling::Scheme::implicit)
                     o.detail +=
                         "the case runs coupling.scheme = \"implicit\" and the hello does not "
                         "declare kCanRepeatWindow";
                   run_windows(f, ctx, ctx.windows - 2, 2);
                   if (!f.state()) throw fsi::RunError("no final state at end_time");
                 }
                 f.text(MessageType::goodbye, "finished");
                 if (!f.answered_goodbye(pt)) o.detail += "it did not answer our goodbye";
               }});
  // A repeat stamped with the wrong window: refused by every structure, one that can repeat
  // windows and one that cannot.
  c.push_back({"out_of_order_repeat", 1, start + 5, true, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.repeat(-1);
               }});
  c.push_back({"nan_forces", 1, start + 5, true, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.forces(ctx.settings.end_time / ctx.windows, true);
               }});
  c.push_back({"out_of_order_forces", 1, start + 5, true, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.forces(ctx.settings.end_time / ctx.windows, false, 1);
               }});
  c.push_back({"fluid_error", 1, start + 5, false, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.text(MessageType::error,
                        "fluid (fsi_conformance): injected failure (conformance case fluid_error)");
               }});
  c.push_back({"fluid_vanishes", 1, start + 5, false, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.vanish();
               }});
  c.push_back({"fluid_stalls", 1, start + 5 + 2 * pt, false, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();
                 f.go_silent();
               }});
  c.push_back({"fluid_stuck", 1, start + 5 + st + pt, false, 0, true, false,
               [](Fluid& f, const Context& ctx, Outcome&) {
                 f.hello();
                 f.welcome();
                 run_windows(f, ctx, 2);
                 f.state();  // then nothing but heartbeats
               }});
  c.push_back({"no_fluid", 1, start + ct + 3, false, 0, false, false, {}});
  c.push_back({"bad_case_file", 2, start, false, 0, false, true, {}});
  return c;
}

Outcome run_case(const Case& k, Context& ctx) {
  Outcome o;
  const std::string dir = ctx.dir + "/" + k.name;
  fsi::make_output_dir(dir);
  const std::string ipc = "/tmp/fsi-conformance-" + std::to_string(getpid()) + "-" +
                          std::to_string(ctx.serial++) + ".ipc";
  const std::string endpoint = "ipc://" + ipc;
  std::unique_ptr<Fluid> fluid;
  if (k.bind)
    fluid = std::make_unique<Fluid>(
        ctx, endpoint, static_cast<std::uint16_t>(fsi::wire::kProtocolVersion + k.version_offset));
  std::vector<std::string> args = {k.bad_case ? dir + "/no_such_case.toml" : ctx.case_path, "--out",
                                   dir + "/structure"};
  for (const auto& s : ctx.overrides) args.push_back("--set"), args.push_back(s);
  args.push_back("--endpoint"), args.push_back(endpoint);
  Peer peer(ctx.command, args, dir + "/structure.log");
  if (fluid)
    fluid->watch_peer([&peer] { return peer.exited(); },
                      [&peer] { return "exit status " + std::to_string(peer.code()); });
  std::string fluid_fault;
  std::vector<std::string> problems;
  bool told = false;
  if (fluid && k.script) {
    try {
      k.script(*fluid, ctx, o);
      if (k.expect_error) told = fluid->told_us_error(3.0);
    } catch (const std::exception& e) {
      fluid_fault = e.what();
    }
    problems = fluid->problems();
  }
  const int code = peer.wait(k.deadline_s);
  const double took = peer.lifetime();
  const bool scripted = fluid && k.script;  // judged below, after our side is closed
  fluid.reset();
  unlink(ipc.c_str()), unlink((ipc + ".lock").c_str());

  std::string why;
  auto fail = [&](const std::string& w) { why += (why.empty() ? "" : "; ") + w; };
  if (code == -1)
    fail("still running after " + fmt("%.1f", k.deadline_s) + " s (killed)");
  else if (code != k.expect_exit)
    fail("exit " + std::to_string(code) + ", expected " + std::to_string(k.expect_exit));
  if (scripted) {
    if (k.expect_exit == 0 && !fluid_fault.empty()) fail("the fluid's side: " + fluid_fault);
    if (k.expect_error && !told)
      fail("it did not tell the fluid why it stopped (no error message)");
  }
  // The solver's hello and states are judged in every case that got them (a refusal later is no
  // excuse for a wrong hello).
  for (const auto& p : problems) fail(p);
  if (!o.detail.empty()) fail(o.detail);
  // The solver's last line says why it stopped: shown for the cases where it stops.
  std::string last;
  {
    std::ifstream in(dir + "/structure.log");
    for (std::string l; std::getline(in, l);)
      if (!l.empty()) last = l;
  }
  for (const auto& word : k.last_line_names)
    if (last.find(word) == std::string::npos)
      fail("its last line does not name " + word + " (a one-line reason naming both sides)");
  // Bad input is one clear line: the last one names the file that is not there.
  if (k.bad_case && last.find("no_such_case.toml") == std::string::npos)
    fail("its last line does not name the missing case file");
  o.pass = why.empty();
  o.detail = fmt("%5.2f s", took) + "  exit " + std::to_string(code);
  if (!why.empty()) o.detail += "  " + why;
  if (k.expect_exit != 0 && !last.empty()) o.detail += "  | " + last.substr(0, 160);
  return o;
}

int body(int argc, char** argv) {
  using namespace fsi;
  // --list takes no value, unlike the options parse_command_line knows: taken out first.
  bool list = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i)
    if (std::string(argv[i]) == "--list")
      list = true;
    else
      args.push_back(argv[i]);
  CommandLine cl = parse_command_line(static_cast<int>(args.size()), args.data(),
                                      {"--peer", "--only", "--windows", "--jobs"});
  if (cl.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  Context ctx;
  if (!cl.opts.count("--peer")) throw InputError("--peer 'COMMAND' is required (see --help)");
  ctx.command = cl.opts.at("--peer");
  // sh -c ' "$@"' would run the case file as the command: every case would fail after its
  // timeouts, saying nothing of the cause.
  if (ctx.command.find_first_not_of(" \t\n") == std::string::npos)
    throw InputError("--peer '" + ctx.command +
                     "': empty command (give the structure solver to test, e.g. --peer "
                     "build/bin/structure_rigid)");
  ctx.case_path = cl.case_path;
  ctx.dir = cl.out_dir;
  ctx.overrides = cl.overrides;
  ctx.overrides.insert(ctx.overrides.end(), kTiming.begin(), kTiming.end());
  if (cl.opts.count("--jobs")) {
    const std::string w = cl.opts.at("--jobs");
    char* end = nullptr;
    const long n = std::strtol(w.c_str(), &end, 10);
    if (!end || *end || n < 1 || n > 64) throw InputError("--jobs " + w + ": must be 1 .. 64");
    ctx.jobs = static_cast<int>(n);
  }
  if (cl.opts.count("--windows")) {
    const std::string w = cl.opts.at("--windows");
    char* end = nullptr;
    const long n = std::strtol(w.c_str(), &end, 10);
    if (!end || *end || n < 3 || n > 100000)
      throw InputError("--windows " + w + ": must be an integer 3 .. 100000");
    ctx.windows = static_cast<int>(n);
  }
  CaseFile c = CaseFile::load(ctx.case_path, ctx.overrides);
  ctx.settings = coupling::read_settings(c, "ipc:///unused");
  std::vector<Case> cases = all_cases(ctx);
  if (cl.opts.count("--only")) {
    std::vector<Case> chosen;
    std::stringstream in(cl.opts.at("--only"));
    for (std::string n; std::getline(in, n, ',');) {
      bool found = false;
      for (const auto& k : cases)
        if (k.name == n) chosen.push_back(k), found = true;
      if (!found) throw InputError("--only " + n + ": no such case (--list names them)");
    }
    cases = chosen;
  }
  if (list) {
    for (const auto& k : cases) std::printf("%s\n", k.name.c_str());
    return 0;
  }
  make_output_dir(ctx.dir);
  std::printf("fsi_conformance: %s on %s (protocol version %d, %zu cases)\n", ctx.command.c_str(),
              ctx.case_path.c_str(), fsi::wire::kProtocolVersion, cases.size());
  std::fflush(stdout);
  // --jobs N runs N cases at a time: a solver whose start-up is slow (structure_fem loads
  // deal.II and MPI, about a second) then costs the run little more than its longest cases.
  std::vector<Outcome> outcomes(cases.size());
  std::atomic<std::size_t> next{0};
  std::mutex print;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < cases.size();) {
      outcomes[i] = run_case(cases[i], ctx);
      std::lock_guard<std::mutex> lock(print);
      std::printf("%s  %-24s %s\n", outcomes[i].pass ? "PASS" : "FAIL", cases[i].name.c_str(),
                  outcomes[i].detail.c_str());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < ctx.jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  int passed = 0;
  Json results;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& k = cases[i];
    const Outcome& o = outcomes[i];
    passed += o.pass;
    Json r;
    r.set("pass", o.pass);
    r.set("detail", o.detail);
    results.set(k.name, r);
  }
  std::printf("fsi_conformance: %d of %zu cases passed\n", passed, cases.size());
  Json s;
  s.set("program", std::string("fsi_conformance"));
  s.set("peer", ctx.command);
  s.set("case", ctx.case_path);
  s.set("protocol_version", static_cast<std::int64_t>(fsi::wire::kProtocolVersion));
  s.set("passed", static_cast<std::int64_t>(passed));
  s.set("cases", static_cast<std::int64_t>(cases.size()));
  s.set("results", results);
  write_summary(ctx.dir, s);
  return passed == static_cast<int>(cases.size()) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("fsi_conformance", body, argc, argv); }
