// SIGINT and SIGTERM during `sag run` and `sag campaign`, and the CLI's exit codes.
// A StopSignals object installs, for its lifetime, a handler that only records the first signal in a
// `volatile std::sig_atomic_t` (async-signal-safe: no allocation, no I/O); the run loop reads stopSignal() once
// per tick and, when set, ends the run at the end of that tick and still writes the whole run folder. A signal
// that comes after the first (a second Ctrl-C while the folder is being written) is ignored. When the object
// goes, the previous handlers are back.
#pragma once

#include <signal.h>

#include <exception>

namespace sag::app {

class StopSignals {
 public:
  StopSignals();   // installs the handler for SIGINT and SIGTERM (SA_RESTART) and clears the recorded signal
  ~StopSignals();  // restores the previous handlers (a recorded signal stays readable)
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// The first SIGINT or SIGTERM received while a StopSignals was installed (0: none). Async-signal-safe read.
int stopSignal();
// "SIGINT", "SIGTERM", else "signal N".
const char* signalName(int sig);

// Exit codes of `sag` (docs/cli.md).
enum ExitCode : int {
  kExitSuccess = 0,        // the run completed and met its success criteria; a campaign's table is written
  kExitFailed = 1,         // the run completed (or fell, or the supervisor tripped) and failed its criteria
  kExitBadInput = 2,       // bad input: command line, scenario, key, value out of range, model, tree; nothing ran
  kExitInternalError = 3,  // an exception during the run (a bug): summary.json holds "error" if the folder exists
};
// 128 + the signal: 130 for SIGINT, 143 for SIGTERM (a shell's code for a process ended by that signal), after
// the run folder (or campaign.json) was written.
constexpr int exitCodeForSignal(int sig) { return 128 + sig; }
// What an exception that reached the top of a command means: kExitBadInput for sag::InputError (and a YAML
// exception that escaped a precise message), kExitInternalError for any other std::exception.
int exitCodeFor(const std::exception& e);

}  // namespace sag::app
