// A child process of the launcher whose stdout and stderr come back through pipes, line by line,
// so that the launcher can prefix them ("[fluid] ...") and forward them.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace fsi::launcher {

class ChildProcess {
 public:
  /// Starts `argv[0]` (a path) in its own process group, so that a Ctrl-C in the terminal reaches
  /// the launcher only and the launcher forwards it exactly once. `parent_death_signal` (0: none)
  /// is what the child gets when the launcher dies without stopping it (SIGKILL, a crash): its own
  /// process group hides it from the terminal's signals, so without it a solver would run on,
  /// orphaned, to its end (issue 34).
  ChildProcess(std::string label, const std::vector<std::string>& argv,
               int parent_death_signal = 15 /* SIGTERM */);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Reads what is available (waiting at most `timeout_ms` when nothing is) and writes complete
  /// lines, prefixed, to our stdout / stderr. Returns false once both pipes reached end of file.
  static void pump(std::vector<ChildProcess*>& children, int timeout_ms);
  /// Non-blocking: true when the child has exited (then exit_code() is valid).
  bool poll_exit();
  void signal(int sig);
  bool running() const { return running_; }
  bool pipes_open() const { return out_fd_ >= 0 || err_fd_ >= 0; }
  /// Exit status, or 128 + signal number for a child killed by a signal.
  int exit_code() const { return code_; }
  std::string describe() const;  // "exited with status 1" / "was killed by signal 9 (Killed)"
  const std::string& label() const { return label_; }
  /// The last line the child wrote to stderr that says "<program>: error: ..." (its one-line
  /// reason for failing, GUIDE section 4), empty if none.
  const std::string& error_line() const { return error_line_; }
  /// Whether the child has written "<program>: coupled with <peer>" (the line fluid_mps and the
  /// stand-in fluid print once the handshake is done): before it, a partner's exit with status 0
  /// is no normal end of the run.
  bool said_coupled() const { return said_coupled_; }
  pid_t pid() const { return pid_; }

 private:
  void read_fd(int& fd, std::string& buf, bool to_stderr);
  void flush(std::string& buf, bool to_stderr, bool all);
  void note(const std::string& line, bool from_stderr);
  std::string label_;
  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  std::string out_buf_, err_buf_;
  std::string error_line_;
  bool running_ = false;
  bool said_coupled_ = false;
  int code_ = 0, signal_ = 0;
};

}  // namespace fsi::launcher
