// Ctrl-C, SIGTERM and SIGHUP as an orderly stop for a solver process: the signal is noted, not
// fatal, so that the solver ends its loop with a one-line reason and writes its summary.json
// (issue 34: "SIGTERM must always end a run with its summary"). A receive blocked in the
// coupling channel ends at once with "interrupted while waiting for ..." (the channel's own
// thread takes no such signal), a solver computing between exchanges asks stop_signal().
#pragma once

namespace fsi {

/// Installs the handlers (once per process; not SA_RESTART, so a blocking call returns EINTR).
void install_stop_signals();
/// The signal that asked to stop, 0 if none.
int stop_signal();
/// Throws RunError("stopped by <signal>") when a stop was asked for.
void throw_if_stopped();

}  // namespace fsi
