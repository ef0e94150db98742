#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "fsi/error.hpp"

namespace fsi::launcher {

ChildProcess::ChildProcess(std::string label, const std::vector<std::string>& argv,
                           int parent_death_signal)
    : label_(std::move(label)) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0)
    throw RunError(std::string("pipe: ") + std::strerror(errno));
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // Block SIGINT/SIGTERM across fork: a signal for the child that arrived before exec would
  // otherwise run the launcher's handler in the child and be lost. The child restores the
  // default actions, then unblocks, and a pending signal takes effect there.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  const pid_t launcher = getpid();
  pid_ = fork();
  if (pid_ < 0) {
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    throw RunError(std::string("fork: ") + std::strerror(errno));
  }
  if (pid_ == 0) {
    setpgid(0, 0);
    dup2(out[1], 1);
    dup2(err[1], 2);
    close(out[0]), close(out[1]), close(err[0]), close(err[1]);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    if (parent_death_signal > 0) {
      // Survives exec. The launcher may have died before this line: then the signal is sent
      // here and now (still blocked, it takes effect with the unblocking below).
      prctl(PR_SET_PDEATHSIG, parent_death_signal);
      if (getppid() != launcher) kill(getpid(), parent_death_signal);
    }
    sigprocmask(SIG_SETMASK, &old, nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  setpgid(pid_, pid_);  // also here: no race with an early signal
  close(out[1]);
  close(err[1]);
  out_fd_ = out[0];
  err_fd_ = err[0];
  fcntl(out_fd_, F_SETFL, O_NONBLOCK);
  fcntl(err_fd_, F_SETFL, O_NONBLOCK);
  running_ = true;
}

ChildProcess::~ChildProcess() {
  if (running_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  flush(out_buf_, false, true);
  flush(err_buf_, true, true);
  if (out_fd_ >= 0) close(out_fd_);
  if (err_fd_ >= 0) close(err_fd_);
}

void ChildProcess::note(const std::string& line, bool from_stderr) {
  if (from_stderr && line.find(": error: ") != std::string::npos) error_line_ = line;
  if (line.find(": coupled with ") != std::string::npos) said_coupled_ = true;
}

void ChildProcess::flush(std::string& buf, bool to_stderr, bool all) {
  FILE* f = to_stderr ? stderr : stdout;
  std::size_t start = 0;
  for (;;) {
    std::size_t nl = buf.find_first_of("\n\r", start);
    if (nl == std::string::npos) break;
    if (nl > start) {
      std::fprintf(f, "[%s] %.*s\n", label_.c_str(), int(nl - start), buf.data() + start);
      note(std::string(buf, start, nl - start), to_stderr);
    }
    start = nl + 1;
  }
  buf.erase(0, start);
  if (all && !buf.empty()) {
    std::fprintf(f, "[%s] %s\n", label_.c_str(), buf.c_str());
    note(buf, to_stderr);
    buf.clear();
  }
  std::fflush(f);
}

void ChildProcess::read_fd(int& fd, std::string& buf, bool to_stderr) {
  char chunk[4096];
  for (;;) {
    ssize_t n = read(fd, chunk, sizeof chunk);
    if (n > 0) {
      buf.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
    close(fd);  // end of file or a hard error
    fd = -1;
    break;
  }
  flush(buf, to_stderr, fd < 0);
}

void ChildProcess::pump(std::vector<ChildProcess*>& children, int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<std::pair<ChildProcess*, bool>> who;
  for (ChildProcess* c : children) {
    if (c->out_fd_ >= 0) fds.push_back({c->out_fd_, POLLIN, 0}), who.push_back({c, false});
    if (c->err_fd_ >= 0) fds.push_back({c->err_fd_, POLLIN, 0}), who.push_back({c, true});
  }
  if (fds.empty()) {
    if (timeout_ms > 0) poll(nullptr, 0, timeout_ms);
    return;
  }
  if (poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
    ChildProcess* c = who[i].first;
    if (who[i].second)
      c->read_fd(c->err_fd_, c->err_buf_, true);
    else
      c->read_fd(c->out_fd_, c->out_buf_, false);
  }
}

bool ChildProcess::poll_exit() {
  if (!running_) return true;
  int status = 0;
  pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r != pid_) return false;
  running_ = false;
  if (WIFEXITED(status)) {
    code_ = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    signal_ = WTERMSIG(status);
    code_ = 128 + signal_;
  }
  return true;
}

void ChildProcess::signal(int sig) {
  if (running_) kill(pid_, sig);
}

std::string ChildProcess::describe() const {
  if (running_) return "is running";
  if (signal_)
    return "was killed by signal " + std::to_string(signal_) + " (" + strsignal(signal_) + ")";
  return "exited with status " + std::to_string(code_);
}

}  // namespace fsi::launcher
