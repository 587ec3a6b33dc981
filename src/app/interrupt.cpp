#include "app/interrupt.h"

#include <csignal>
#include <cstdio>

#include <yaml-cpp/exceptions.h>

#include "common/config.h"

namespace sag::app {

namespace {

volatile std::sig_atomic_t g_signal = 0;

// Both signals are blocked while it runs (sa_mask), so the test and the store cannot interleave.
extern "C" void onStopSignal(int sig) {
  if (g_signal == 0) g_signal = sig;
}

}  // namespace

StopSignals::StopSignals() {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;  // blocking calls (writes to ffmpeg's pipe, the log) resume after the handler
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int stopSignal() { return g_signal; }

const char* signalName(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: {
      static thread_local char buf[32];
      std::snprintf(buf, sizeof buf, "signal %d", sig);
      return buf;
    }
  }
}

int exitCodeFor(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e) || dynamic_cast<const YAML::Exception*>(&e)) return kExitBadInput;
  return kExitInternalError;
}

}  // namespace sag::app
