#include "fsi/stop_signal.hpp"

#include <signal.h>

#include <atomic>
#include <cstring>
#include <string>

#include "fsi/error.hpp"

namespace fsi {

namespace {
// A signal handler can touch nothing but a lock-free atomic: the one piece of process-wide
// state here, as the signal itself is process-wide.
std::atomic<int> g_stop{0};
extern "C" void on_stop(int sig) { g_stop = sig; }
}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

int stop_signal() { return g_stop.load(); }

void throw_if_stopped() {
  if (const int sig = g_stop.load()) throw RunError(std::string("stopped by ") + strsignal(sig));
}

}  // namespace fsi
