#pragma once
// SIGINT/SIGTERM handling shared by the apps: the first signal sets a flag that the apps' long
// loops read (through their progress callbacks) to stop cleanly; a watchdog thread ends the
// process if the stop is not taken within a grace period (while a scenario loads, inside one
// long solve); a second signal kills at once (the default action is restored).
#include <chrono>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>

namespace cinechaser {

/// Thrown by StopSignal::throwIfRequested(): a run stopped on a signal.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

class StopSignal {
 public:
  /// Called by the watchdog thread just before the process ends with 128 + `signal`.
  using ForcedStop = std::function<void(int signal)>;

  /// Installs the SIGINT and SIGTERM handlers and starts the watchdog. A stop still not taken
  /// `grace` after the signal, outside a writing section, calls `on_forced_stop` and ends the
  /// process with std::_Exit(128 + signal). Call once, from main.
  static void install(ForcedStop on_forced_stop,
                      std::chrono::milliseconds grace = std::chrono::milliseconds(1500));
  /// The signal received (SIGINT or SIGTERM), 0 if none.
  static int received();
  /// Throws Interrupted if a signal was received.
  static void throwIfRequested();
  /// While true, the watchdog waits: a finished run or a summary is being written completely.
  static void setWriting(bool writing);
  /// "SIGINT", "SIGTERM" or "a signal".
  static const char* name(int signal);
};

/// What an app that writes a list of runs into `out_dir` says when a signal stops it; each
/// message starts with "<app>: interrupted by <signal>" and ends with a newline.
struct StopMessages {
  std::string app;
  std::size_t runs = 0;
  std::string out_dir;

  /// The progress callback stopped run `run` with `completed` runs written.
  std::string stoppedRun(int signal, const std::string& run, std::size_t completed) const;
  /// The watchdog stopped the process while it was `doing` a run ("loading or planning").
  std::string forcedStop(int signal, const std::string& doing, std::size_t completed) const;
  /// The signal came after the last run was written.
  std::string afterAllRuns(int signal) const;
};

}  // namespace cinechaser
