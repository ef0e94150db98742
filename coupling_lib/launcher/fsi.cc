// fsi: the launcher. `fsi run CASE.toml` reads which processes the scene needs, starts them on a
// free local endpoint, forwards their logs with a prefix, stops the partner of a process that
// fails, and forwards Ctrl-C / SIGTERM to both (GUIDE section 1).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "process.hpp"

namespace {

const char* kHelp =
    R"(usage: fsi run CASE.toml [--out DIR] [--set key=value ...] [--transport ipc|tcp]
                [--endpoint URL]

Starts the processes a scene needs and watches them:
  [fluid] present                     fluid_mps
  [structure] solver = "fem"          structure_fem   (coupled to the fluid)
  [structure] solver = "rigid"        structure_rigid (coupled to the fluid)
  no [structure]                      the fluid alone
Executables are taken from the folder of fsi itself. Their output goes to DIR/fluid and
DIR/structure (DIR itself for a fluid alone), their log lines to the terminal prefixed "[fluid] "
and "[structure] ". If one fails, the other is stopped and fsi exits non-zero. Ctrl-C and SIGTERM
are passed to both.

options:
  --out DIR          output folder (default out/<case name>)
  --set key=value    override a case key, passed to both solvers (repeatable)
  --transport T      ipc (default: a fresh ipc:// socket in $TMPDIR) or tcp (a free 127.0.0.1 port)
  --endpoint URL     use this ZeroMQ endpoint instead (the fluid binds it)

environment (tests, other solvers):
  FSI_FLUID_EXE, FSI_STRUCTURE_EXE    executable to start in place of fluid_mps / the structure
  FSI_FLUID_ARGS, FSI_STRUCTURE_ARGS  extra arguments for it, separated by spaces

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

int run(int argc, char** argv) {
  using namespace fsi;
  CommandLine cl = parse_command_line(argc, argv, {"--transport", "--endpoint"});
  if (cl.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  CaseFile c = CaseFile::load(cl.case_path, cl.overrides);
  const bool fluid = c.has("fluid");
  std::string solver;
  if (c.has("structure")) {
    solver = c.get_string("structure.solver", "");
    c.require(solver == "fem" || solver == "rigid", "structure.solver",
              "must be \"fem\" or \"rigid\"");
  }
  if (!fluid)
    throw InputError(cl.case_path + ": no [fluid] section: " +
                     (solver.empty() ? std::string("nothing to run")
                                     : "a structure needs a fluid to couple with"));
  const std::string dir = self_dir();
  const std::string fluid_exe = find_exe(dir, "fluid_mps", "FSI_FLUID_EXE");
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

  make_output_dir(cl.out_dir);
  write_file_atomic(cl.out_dir + "/case.resolved.toml", c.resolved_toml());
  auto args_for = [&](const std::string& exe, const std::string& out, const char* extra_env) {
    std::vector<std::string> a = {exe, cl.case_path, "--out", out};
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

  const double t0 = wall_seconds();
  std::vector<std::unique_ptr<launcher::ChildProcess>> owned;
  const std::string fluid_out = solver.empty() ? cl.out_dir : cl.out_dir + "/fluid";
  owned.push_back(std::make_unique<launcher::ChildProcess>(
      "fluid", args_for(fluid_exe, fluid_out, "FSI_FLUID_ARGS")));
  if (!solver.empty())
    owned.push_back(std::make_unique<launcher::ChildProcess>(
        "structure", args_for(structure_exe, cl.out_dir + "/structure", "FSI_STRUCTURE_ARGS")));
  std::vector<launcher::ChildProcess*> children;
  for (auto& p : owned) children.push_back(p.get());
  std::fprintf(stderr, "fsi: started %s%s%s\n", fluid_exe.c_str(),
               solver.empty() ? "" : (" and " + structure_exe).c_str(),
               endpoint.empty() ? "" : (" on " + endpoint).c_str());

  // Watch: forward logs, notice exits and signals. When one child fails, its partner gets a
  // second to stop on its own (it usually learns of the failure from the protocol and says why),
  // then SIGTERM, then SIGKILL 5 s later.
  std::vector<std::string> failures;
  int forwarded = 0;
  double failed_at = -1, term_at = -1;
  auto name = [&](launcher::ChildProcess* ch) {
    return ch->label() + " (" + (ch == children[0] ? fluid_exe : structure_exe) + ")";
  };
  for (;;) {
    launcher::ChildProcess::pump(children, 100);
    const double now = wall_seconds();
    if (int sig = g_signal.load(); sig && !forwarded) {
      forwarded = sig;
      std::fprintf(stderr, "fsi: %s: passing it to the solvers\n", strsignal(sig));
      for (auto* ch : children) ch->signal(sig);
      term_at = now;
    }
    bool all_done = true;
    for (auto* ch : children) {
      const bool was_running = ch->running();
      if (was_running && ch->poll_exit() && ch->exit_code() != 0 && !forwarded && term_at < 0) {
        failures.push_back(name(ch) + " " + ch->describe());
        if (failed_at < 0) failed_at = now;
      }
      if (ch->running() || ch->pipes_open()) all_done = false;
    }
    if (all_done) break;
    if (failed_at >= 0 && term_at < 0 && now - failed_at > 1.0) {
      for (auto* ch : children)
        if (ch->running()) {
          std::fprintf(stderr, "fsi: %s; stopping %s\n", failures.front().c_str(),
                       name(ch).c_str());
          ch->signal(SIGTERM);
        }
      term_at = now;
    }
    if (term_at >= 0 && now - term_at > 5)
      for (auto* ch : children)
        if (ch->running()) ch->signal(SIGKILL);
  }
  if (ipc_file) unlink(endpoint.substr(6).c_str());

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
  write_summary(cl.out_dir, s);

  if (forwarded) throw RunError(std::string("stopped by ") + strsignal(forwarded));
  if (!failures.empty()) {
    std::string all;
    for (const auto& f : failures) all += (all.empty() ? "" : "; ") + f;
    throw RunError(all);
  }
  for (auto* ch : children)
    if (ch->exit_code() != 0) throw RunError(ch->label() + " " + ch->describe());
  return 0;
}

int body(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (argc < 2 || std::string(argv[1]) != "run")
    throw fsi::InputError(
        "usage: fsi run CASE.toml [--out DIR] [--set key=value ...] (see --help)");
  return run(argc - 1, argv + 1);
}

}  // namespace

int main(int argc, char** argv) {
  int code = fsi::run_main("fsi", body, argc, argv);
  if (code != 0 && g_signal) return 128 + g_signal;
  return code;
}
