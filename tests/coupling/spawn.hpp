// Real child processes for the coupling tests: start, wait with a deadline, signal, read logs.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fsi::test {

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline std::string bin(const std::string& name) {
  return std::string(FSI_BINARY_DIR) + "/bin/" + name;
}
inline std::string source(const std::string& rel) {
  return std::string(FSI_SOURCE_DIR) + "/" + rel;
}

/// A fresh output folder under the build tree.
inline std::string out_dir(const std::string& name) {
  std::string d = std::string(FSI_BINARY_DIR) + "/test_out/coupling/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// A free TCP port on 127.0.0.1.
inline int free_port() {
  int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

inline std::string ipc_endpoint(const std::string& name) {
  return "ipc:///tmp/fsi-test-" + std::to_string(getpid()) + "-" + name + ".ipc";
}

struct Process {
  pid_t pid = -1;
  std::string log;  // stdout and stderr together
  int code = -1;    // exit status, 128 + signal, or -1 while running / after a timeout
  double exited_at = 0;
};

inline Process start(const std::vector<std::string>& argv, const std::string& log) {
  Process p;
  p.log = log;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  p.pid = fork();
  if (p.pid == 0) {
    int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
    execv(args[0], args.data());
    _exit(127);
  }
  return p;
}

/// Waits up to `timeout_s`; returns the exit code (128 + signal), or -1 after killing it.
inline int wait(Process& p, double timeout_s) {
  const double t0 = now_s();
  for (;;) {
    int status = 0;
    pid_t r = waitpid(p.pid, &status, WNOHANG);
    if (r == p.pid) {
      p.exited_at = now_s();
      p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return p.code;
    }
    if (now_s() - t0 > timeout_s) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &status, 0);
      p.code = -1;
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

inline void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

}  // namespace fsi::test
