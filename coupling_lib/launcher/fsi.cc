// fsi: the launcher. `fsi run CASE.toml` reads which processes the scene needs, starts them on a
// free local endpoint, forwards their logs with a prefix, stops the partner of a process that
// fails, and forwards Ctrl-C / SIGTERM to both (GUIDE section 1).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/checkpoint.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "process.hpp"
#include "scene_index.hpp"

namespace {

const char* kHelp =
    R"(usage: fsi run CASE.toml [--out DIR] [--set key=value ...] [--transport ipc|tcp]
                [--endpoint URL] [--restart] [--ranks N]

Starts the processes a scene needs and watches them:
  [fluid] present                     fluid_mps
  [structure] solver = "fem"          structure_fem   (coupled to the fluid)
  [structure] solver = "rigid"        structure_rigid (coupled to the fluid)
  [structure] solver = other name     $FSI_STRUCTURE_EXE (a solver outside this tree)
  no [structure]                      the fluid alone
Executables are taken from the folder of fsi itself. Their output goes to DIR/fluid and
DIR/structure (DIR itself for a fluid alone: its summary.json then gains fsi's figures under
"fsi"), their log lines to the terminal prefixed "[fluid] " and "[structure] ". If one fails, the
other is stopped and fsi's last line repeats the failing solver's error line. Ctrl-C and SIGTERM
are passed to both; with [output] checkpoint_interval > 0 to the fluid only, which writes a
checkpoint (coupled: with the structure, at the end of the window) and stops the run.
--restart continues the run in DIR from its newest checkpoint; coupled, from the newest exchange
of which both the fluid (DIR/fluid/checkpoints) and the structure (DIR/structure/checkpoints)
have one. --set end_time=... with --restart extends a finished run.
Exit status: 0 success, 2 bad input (fsi's own, or a solver's that exited 2), 1 any other failure.

options:
  --out DIR          output folder (default out/<case name>)
  --set key=value    override a case key, passed to both solvers (repeatable)
  --transport T      ipc (default: a fresh ipc:// socket in $TMPDIR) or tcp (a free 127.0.0.1 port)
  --endpoint URL     use this ZeroMQ endpoint instead (the fluid binds it)
  --restart          continue the run in DIR from its checkpoints (docs/running.md)
  --ranks N          the fluid on N MPI ranks: mpirun -n N fluid_mps (fluid_mps/README.md,
                     "Several ranks"); the structure stays one process. mpirun is taken from
                     $FSI_MPIRUN, else /usr/bin/mpirun; $FSI_MPIRUN_ARGS adds its options

environment (tests, other solvers):
  FSI_FLUID_EXE, FSI_STRUCTURE_EXE    executable to start in place of fluid_mps / the structure
  FSI_FLUID_ARGS, FSI_STRUCTURE_ARGS  extra arguments for it, separated by spaces

  fsi conformance --peer 'COMMAND' CASE.toml   checks a structure solver against the protocol
                                               (fsi_conformance --help)

To run the two sides by hand, on one host or two, start each with the same case file and
  fluid_mps CASE.toml --out DIR1 --endpoint tcp://*:5555
  structure_rigid CASE.toml --out DIR2 --endpoint tcp://FLUIDHOST:5555
)";

std::atomic<int> g_signal{0};  // the one piece of process state a signal handler may touch
extern "C" void on_signal(int sig) { g_signal = sig; }

std::string self_dir() {
  char buf[4096];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw fsi::RunError("cannot find the fsi executable's folder (/proc/self/exe)");
  buf[n] = 0;
  std::string p(buf);
  return p.substr(0, p.find_last_of('/'));
}

std::string find_exe(const std::string& dir, const std::string& name, const char* env) {
  if (const char* e = std::getenv(env); e && *e) {
    if (access(e, X_OK) != 0)
      throw fsi::InputError(std::string(env) + "=" + e + ": not an executable file");
    return e;
  }
  std::string path = dir + "/" + name;
  if (access(path.c_str(), X_OK) != 0)
    throw fsi::InputError(name + " not found beside fsi (" + path +
                          "): build it (-DFSI_PARTS) or set " + env);
  return path;
}

std::vector<std::string> split_words(const char* env) {
  std::vector<std::string> out;
  if (const char* e = std::getenv(env)) {
    std::istringstream in(e);
    for (std::string w; in >> w;) out.push_back(w);
  }
  return out;
}

// A free TCP port on 127.0.0.1: bind port 0, read what the kernel chose, release it. (The port
// could be taken again before the fluid binds it; the fluid would then fail with a clear error.)
std::string free_tcp_endpoint() {
  int s = socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) throw fsi::RunError("socket() failed");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(s);
    throw fsi::RunError("cannot find a free TCP port on 127.0.0.1");
  }
  close(s);
  return "tcp://127.0.0.1:" + std::to_string(ntohs(a.sin_port));
}

std::string fresh_ipc_endpoint() {
  const char* tmp = std::getenv("TMPDIR");
  std::string dir = tmp && *tmp ? tmp : "/tmp";
  std::string path = dir + "/fsi-" + std::to_string(getpid()) + ".ipc";
  if (path.size() > 100) path = "/tmp/fsi-" + std::to_string(getpid()) + ".ipc";  // sun_path limit
  unlink(path.c_str());
  return "ipc://" + path;
}

// DIR/scene.xdmf: the fluid and the structure in one file for ParaView (scene_index.hpp), also
// after a failure (what the solvers wrote is readable). It never changes fsi's exit status.
void write_scene(const std::string& out, const std::string& fluid_out, const std::string& solver) {
  using fsi::launcher::SceneSource;
  std::vector<SceneSource> src = {
      {"particles", fluid_out + "/particles.xdmf"},
      {"walls", fluid_out + "/walls.xdmf", SceneSource::Pairing::latest}};
  if (!solver.empty())
    src.push_back({"structure", out + (solver == "fem" ? "/structure/structure.xdmf"
                                                       : "/structure/nodes.xdmf")});
  try {
    const auto idx = fsi::launcher::write_scene_index(out + "/scene.xdmf", src);
    std::fprintf(stderr, "fsi: wrote %s/scene.xdmf: %d frames", out.c_str(), idx.frames);
    if (idx.left_out)
      std::fprintf(stderr, " (%d fluid frames left out: no structure frame at their time)",
                   idx.left_out);
    std::fputc('\n', stderr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fsi: no scene.xdmf: %s\n", e.what());
  }
}

// A fluid-only run writes into DIR itself: its summary.json keeps the fluid's figures (steps,
// particles, errors) and gains fsi's under "fsi". Without one (the fluid failed before writing
// it), fsi's stands alone.
void merge_summary(const std::string& dir, const fsi::Json& ours) {
  std::ifstream in(dir + "/summary.json");
  std::stringstream text;
  text << in.rdbuf();
  std::string fluid = text.str();
  const auto close = fluid.find_last_of('}');
  if (!in || close == std::string::npos || fluid.find('{') == std::string::npos) {
    fsi::write_summary(dir, ours);
    return;
  }
  std::string nested = ours.dump();
  nested.erase(nested.find_last_not_of('\n') + 1);
  for (std::size_t k = 0; (k = nested.find('\n', k)) != std::string::npos; k += 3)
    nested.replace(k, 1, "\n  ");
  const bool empty = fluid.find_first_not_of(" \t\r\n", fluid.find('{') + 1) == close;
  fluid.erase(fluid.find_last_not_of(" \t\r\n", close - 1) + 1);
  fluid += std::string(empty ? "" : ",") + "\n  \"fsi\": " + nested + "\n}\n";
  fsi::write_file_atomic(dir + "/summary.json", fluid);
}

// The bytes of a file, or "" when there is none (a restart compares the fluid's summary.json
// before and after).
std::string read_if_there(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return in ? text.str() : std::string();
}

// The newest exchange of which both sides of a coupled run in DIR have a checkpoint.
std::int64_t matching_checkpoint(const std::string& fluid_out, const std::string& structure_out,
                                 const std::string& structure_exe) {
  const auto f = fsi::list_checkpoints(fluid_out, "fluid_mps");
  const std::string prog = structure_exe.substr(structure_exe.find_last_of('/') + 1);
  const auto s = fsi::list_checkpoints(structure_out, prog);
  for (auto it = f.rbegin(); it != f.rend(); ++it)
    for (const auto& e : s)
      if (e.index == it->index) return e.index;
  auto list = [](const std::vector<fsi::CheckpointEntry>& v) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : " ") + std::to_string(e.index);
    return out.empty() ? std::string("none") : out;
  };
  throw fsi::InputError(fluid_out + ", " + structure_out +
                        ": no fluid and structure checkpoints of the same exchange to restart "
                        "from (fluid: " +
                        list(f) + "; structure: " + list(s) + ")");
}

int run(int argc, char** argv) {
  using namespace fsi;
  // --restart is a flag here (the folder is --out); the solvers take --restart DIR.
  bool restart = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i)
    if (std::string(argv[i]) == "--restart")
      restart = true;
    else
      args.push_back(argv[i]);
  CommandLine cl = parse_command_line(static_cast<int>(args.size()), args.data(),
                                      {"--transport", "--endpoint", "--ranks"});
  if (cl.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  CaseFile c = CaseFile::load(cl.case_path, cl.overrides);
  const bool fluid = c.has("fluid");
  std::string solver;
  if (c.has("structure")) {
    solver = c.get_string("structure.solver", "");
    // Another solver's name is fine when FSI_STRUCTURE_EXE says which program it is (a solver
    // outside this tree, built on the installed coupling package: docs/package.md).
    const char* exe = std::getenv("FSI_STRUCTURE_EXE");
    c.require(
        solver == "fem" || solver == "rigid" || (exe && *exe && !solver.empty()),
        "structure.solver",
        "must be \"fem\" or \"rigid\" (another solver: set FSI_STRUCTURE_EXE to its program)");
  }
  if (!fluid)
    throw InputError(cl.case_path + ": no [fluid] section: " +
                     (solver.empty() ? std::string("nothing to run")
                                     : "a structure needs a fluid to couple with"));
  const std::string dir = self_dir();
  const std::string fluid_exe = find_exe(dir, "fluid_mps", "FSI_FLUID_EXE");
  // --ranks N: the fluid under mpirun (the structure stays one process; fluid_mps's rank 0
  // speaks the protocol).
  int ranks = 1;
  std::string mpirun;
  if (cl.opts.count("--ranks")) {
    const std::string r = cl.opts.at("--ranks");
    char* end = nullptr;
    const long n = std::strtol(r.c_str(), &end, 10);
    if (r.empty() || *end || n < 1 || n > 4096)
      throw InputError("--ranks " + r + ": must be a whole number of ranks, 1 to 4096");
    ranks = static_cast<int>(n);
    if (ranks > 1) {
      const char* e = std::getenv("FSI_MPIRUN");
      mpirun = e && *e ? e : "/usr/bin/mpirun";
      if (access(mpirun.c_str(), X_OK) != 0)
        throw InputError("--ranks " + r + ": " + mpirun +
                         " is not an executable file (install openmpi-bin: scripts/setup, or "
                         "set FSI_MPIRUN)");
    }
  }
  std::string structure_exe;
  if (!solver.empty())
    structure_exe =
        find_exe(dir, solver == "fem" ? "structure_fem" : "structure_rigid", "FSI_STRUCTURE_EXE");

  std::string endpoint;
  bool ipc_file = false;
  if (cl.opts.count("--endpoint")) {
    endpoint = cl.opts.at("--endpoint");
    coupling::check_endpoint(endpoint, "--endpoint");
  } else if (!solver.empty()) {
    const std::string t = cl.opts.count("--transport") ? cl.opts.at("--transport") : "ipc";
    if (t == "ipc")
      endpoint = fresh_ipc_endpoint(), ipc_file = true;
    else if (t == "tcp")
      endpoint = free_tcp_endpoint();
    else
      throw InputError("--transport " + t + ": must be ipc or tcp");
  }

  const bool checkpoints = c.get_double("output.checkpoint_interval", 0.0) > 0.0;
  const std::string fluid_out = solver.empty() ? cl.out_dir : cl.out_dir + "/fluid";
  const std::string structure_out = cl.out_dir + "/structure";
  std::vector<std::string> fluid_restart, structure_restart;
  if (restart) {
    if (solver.empty()) {
      find_checkpoint(fluid_out, "fluid_mps");  // none: refused here, naming the folder
      fluid_restart = {"--restart", fluid_out};
    } else {
      const std::string at =
          std::to_string(matching_checkpoint(fluid_out, structure_out, structure_exe));
      fluid_restart = {"--restart", fluid_out, "--restart-at", at};
      structure_restart = {"--restart", structure_out, "--restart-at", at};
    }
  }
  // A restart that a solver refuses (its checkpoint of another case, thread count or exchange:
  // exit 2 before it writes anything) must leave DIR as the finished run left it, summary.json
  // and case.resolved.toml included (docs/running.md). So a restart writes DIR's files only at
  // the end, and not at all when refused: when a solver exited 2 and the fluid's summary.json,
  // which fluid_mps writes at every end of a run it started, is unchanged.
  const std::string fluid_summary = fluid_out + "/summary.json";
  const std::string summary_before = restart ? read_if_there(fluid_summary) : std::string();
  if (!restart) {
    make_output_dir(cl.out_dir);
    // A summary left from an earlier run in DIR must not be taken for this run's fluid's.
    std::remove((cl.out_dir + "/summary.json").c_str());
    write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());
  }
  auto args_for = [&](const std::string& exe, const std::string& out, const char* extra_env,
                      const std::vector<std::string>& restart_args) {
    std::vector<std::string> a;
    if (exe == fluid_exe && ranks > 1) {
      a = {mpirun, "-n", std::to_string(ranks)};
      for (auto& w : split_words("FSI_MPIRUN_ARGS")) a.push_back(w);
    }
    a.insert(a.end(), {exe, cl.case_path, "--out", out});
    a.insert(a.end(), restart_args.begin(), restart_args.end());
    for (const auto& o : cl.overrides) a.push_back("--set"), a.push_back(o);
    if (!endpoint.empty()) a.push_back("--endpoint"), a.push_back(endpoint);
    for (auto& w : split_words(extra_env)) a.push_back(w);
    return a;
  };

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);  // a closed terminal: passed on as the others are

  const double t0 = wall_seconds();
  std::vector<std::unique_ptr<launcher::ChildProcess>> owned;
  // Should fsi die without stopping them (SIGKILL, a crash), the solvers get SIGTERM, as from a
  // Ctrl-C passed on: the fluid writes its summary (and checkpoint) and tells the structure.
  // With checkpoints the structure is left to the fluid, as a passed-on signal is (a SIGTERM of
  // its own would stop it before the checkpoint the fluid asks for); with the fluid gone as well,
  // its peer_timeout ends it.
  owned.push_back(std::make_unique<launcher::ChildProcess>(
      "fluid", args_for(fluid_exe, fluid_out, "FSI_FLUID_ARGS", fluid_restart), SIGTERM));
  if (!solver.empty())
    owned.push_back(std::make_unique<launcher::ChildProcess>(
        "structure",
        args_for(structure_exe, structure_out, "FSI_STRUCTURE_ARGS", structure_restart),
        checkpoints ? 0 : SIGTERM));
  std::vector<launcher::ChildProcess*> children;
  for (auto& p : owned) children.push_back(p.get());
  std::fprintf(stderr, "fsi: started %s%s%s\n", fluid_exe.c_str(),
               solver.empty() ? "" : (" and " + structure_exe).c_str(),
               endpoint.empty() ? "" : (" on " + endpoint).c_str());

  // Watch: forward logs, notice exits and signals. When one child fails, its partner gets a
  // second to stop on its own (it usually learns of the failure from the protocol and says why),
  // then SIGTERM, then SIGKILL 5 s later.
  std::vector<launcher::ChildProcess*> failures;  // in the order they failed
  int forwarded = 0;
  double failed_at = -1, term_at = -1;
  launcher::ChildProcess* early_exit = nullptr;  // exited with status 0 before the handshake
  double early_at = -1;
  std::string early_reason;
  auto name = [&](launcher::ChildProcess* ch) {
    return ch->label() + " (" + (ch == children[0] ? fluid_exe : structure_exe) + ")";
  };
  for (;;) {
    launcher::ChildProcess::pump(children, 100);
    const double now = wall_seconds();
    if (int sig = g_signal.load(); sig && !forwarded) {
      forwarded = sig;
      // With checkpoints, to the fluid only: it owns the clock, asks the structure for a
      // checkpoint with the window's forces, writes its own, then stops the structure through
      // the protocol. Without, to both.
      const bool fluid_only = checkpoints && children.size() > 1;
      std::fprintf(stderr, "fsi: %s: passing it to the %s\n", strsignal(sig),
                   fluid_only ? "fluid (it checkpoints and stops the structure)" : "solvers");
      for (auto* ch : children)
        if (ch == children[0] || !fluid_only) ch->signal(sig);
      term_at = now;
    }
    bool all_done = true;
    for (auto* ch : children) {
      const bool was_running = ch->running();
      if (was_running && ch->poll_exit() && !forwarded && term_at < 0) {
        if (ch->exit_code() != 0) {
          failures.push_back(ch);
          if (failed_at < 0) failed_at = now;
        } else if (children.size() > 1 && !children[0]->said_coupled() && !early_exit) {
          // Status 0 before the handshake (a structure that ends at once, a wrong program): no
          // end of a run, and the partner would wait its whole connect_timeout for it.
          early_exit = ch;
          early_at = now;
        }
      }
      if (ch->running() || ch->pipes_open()) all_done = false;
    }
    if (all_done) break;
    // The fluid's "coupled with" line may still be in the pipe: a second's grace, as for a
    // failure.
    if (early_exit && failed_at < 0 && term_at < 0 && now - early_at > 1.0) {
      if (!children[0]->said_coupled()) {
        failures.push_back(early_exit);
        failed_at = early_at;
        early_reason = " before the handshake";
      }
      early_exit = nullptr;
    }
    if (failed_at >= 0 && term_at < 0 && now - failed_at > 1.0) {
      for (auto* ch : children)
        if (ch->running()) {
          std::fprintf(stderr, "fsi: %s %s%s; stopping %s\n", name(failures.front()).c_str(),
                       failures.front()->describe().c_str(),
                       failures.front()->exit_code() == 0 ? early_reason.c_str() : "",
                       name(ch).c_str());
          ch->signal(SIGTERM);
        }
      term_at = now;
    }
    if (term_at >= 0 && now - term_at > 5)
      for (auto* ch : children)
        if (ch->running()) ch->signal(SIGKILL);
  }
  if (ipc_file) {
    unlink(endpoint.substr(6).c_str());
    unlink((endpoint.substr(6) + ".lock").c_str());  // the fluid's bind lock (channel.cc)
  }
  bool refused = false;
  bool fluid_wrote = true;  // a summary.json of this run from the fluid
  if (restart) {
    fluid_wrote = read_if_there(fluid_summary) != summary_before;
    for (auto* ch : children) refused = refused || (ch->exit_code() == 2 && !fluid_wrote);
  }
  if (refused) {
    std::fprintf(stderr, "fsi: the restart was refused: %s left as it was\n", cl.out_dir.c_str());
  } else {
    write_scene(cl.out_dir, fluid_out, solver);
    if (restart) write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());
  }

  Json s;
  s.set("program", std::string("fsi"));
  s.set("endpoint", endpoint);
  Json procs;
  for (auto* ch : children) {
    Json p;
    p.set("exit_code", static_cast<std::int64_t>(ch->exit_code()));
    p.set("status", ch->describe());
    p.set("output", ch == children[0] ? fluid_out : cl.out_dir + "/structure");
    procs.set(ch->label(), p);
  }
  s.set("processes", procs);
  s.set("wall_time_s", wall_seconds() - t0);
  if (!refused) {  // refused: DIR as it was
    if (solver.empty() && fluid_wrote)
      merge_summary(cl.out_dir, s);  // the fluid's own summary.json is in the same folder
    else
      write_summary(cl.out_dir, s);  // coupled; or the fluid wrote none (a restart's is stale)
  }

  if (forwarded) throw RunError(std::string("stopped by ") + strsignal(forwarded));
  if (failures.empty())
    for (auto* ch : children)
      if (ch->exit_code() != 0) failures.push_back(ch);
  if (!failures.empty()) {
    // The cause: the first process that refused its input (exit 2: fsi exits 2 as well), else
    // the first that failed; its own error line ends ours, so the last line says why.
    launcher::ChildProcess* cause = failures.front();
    for (auto* f : failures)
      if (f->exit_code() == 2) {
        cause = f;
        break;
      }
    std::string msg = name(cause) + " " + cause->describe() +
                      (cause->exit_code() == 0 ? early_reason : std::string()),
                then, line = cause->error_line();
    for (auto* f : failures)
      if (f != cause) {
        then += (then.empty() ? "" : ", ") + name(f) + " " + f->describe();
        if (line.empty()) line = f->error_line();
      }
    if (!then.empty()) msg += " (then " + then + ")";
    if (!line.empty()) msg += ": " + line;
    if (cause->exit_code() == 2) throw InputError(msg);
    throw RunError(msg);
  }
  return 0;
}

int body(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  // `fsi conformance ...` is fsi_conformance beside fsi (one name for the user to remember).
  if (argc >= 2 && std::string(argv[1]) == "conformance") {
    const std::string exe = self_dir() + "/fsi_conformance";
    std::vector<char*> args = {const_cast<char*>(exe.c_str())};
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execv(exe.c_str(), args.data());
    throw fsi::InputError(exe + ": cannot start it (" + std::strerror(errno) + ")");
  }
  if (argc < 2 || std::string(argv[1]) != "run")
    throw fsi::InputError(
        (argc < 2 ? std::string("no command") : "unknown command '" + std::string(argv[1]) + "'") +
        ": fsi run CASE.toml [--out DIR] [--set key=value ...] | fsi conformance ... "
        "(see --help)");
  return run(argc - 1, argv + 1);
}

}  // namespace

// A run stopped by Ctrl-C / SIGTERM is a run-time failure like any other (exit 1, the project's
// convention, issue 34): its summaries say which signal stopped it.
int main(int argc, char** argv) { return fsi::run_main("fsi", body, argc, argv); }
