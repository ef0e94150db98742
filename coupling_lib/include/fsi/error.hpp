// Errors that reach the user as one line and a non-zero exit.
#pragma once

#include <stdexcept>
#include <string>

namespace fsi {

/// Bad input: a case file, a key, a value, a command-line argument, a missing file.
/// The message already names what is wrong ("case.toml:12: fluid.density = -1: must be > 0").
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure while running: NaN in the state, a peer that died, a malformed message.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `body` and turns any escaping exception into "<program>: error: <message>" on stderr.
/// Returns the process exit code: 0 on success, 2 for input errors, 1 for everything else.
int run_main(const char* program, int (*body)(int, char**), int argc, char** argv);

}  // namespace fsi
