#include <cinechaser/core/StopSignal.h>

#include <csignal>
#include <cstdlib>
#include <sstream>
#include <thread>

namespace cinechaser {
namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_writing = 0;

extern "C" void onStopSignal(int s) {
  g_signal = s;
  std::signal(s, SIG_DFL);
}

}  // namespace

void StopSignal::install(ForcedStop on_forced_stop, std::chrono::milliseconds grace) {
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  std::thread([on_forced_stop = std::move(on_forced_stop), grace] {
    constexpr auto kPoll = std::chrono::milliseconds(50);
    while (!g_signal || g_writing) std::this_thread::sleep_for(kPoll);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (std::chrono::steady_clock::now() < deadline || g_writing)
      std::this_thread::sleep_for(kPoll);
    const int s = g_signal;
    if (on_forced_stop) on_forced_stop(s);
    std::_Exit(128 + s);
  }).detach();
}

int StopSignal::received() { return g_signal; }

void StopSignal::throwIfRequested() {
  if (g_signal) throw Interrupted();
}

void StopSignal::setWriting(bool writing) { g_writing = writing ? 1 : 0; }

const char* StopSignal::name(int s) {
  return s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "a signal";
}

std::string StopMessages::stoppedRun(int signal, const std::string& run,
                                     std::size_t completed) const {
  std::ostringstream os;
  os << "\n"
     << app << ": interrupted by " << StopSignal::name(signal) << ": run '" << run
     << "' stopped before writing, so it left no output; " << completed << " of " << runs
     << " run(s) completed with complete outputs in " << out_dir << "/"
     << (runs > 1 ? " (no summary table written)" : "") << "\n";
  return os.str();
}

std::string StopMessages::forcedStop(int signal, const std::string& doing,
                                     std::size_t completed) const {
  std::ostringstream os;
  os << "\n"
     << app << ": interrupted by " << StopSignal::name(signal) << ": stopped while " << doing
     << " a run, so it left no output; " << completed << " of " << runs
     << " run(s) completed with complete outputs\n";
  return os.str();
}

std::string StopMessages::afterAllRuns(int signal) const {
  std::ostringstream os;
  os << app << ": interrupted by " << StopSignal::name(signal) << " after all " << runs
     << " run(s) completed; outputs are complete\n";
  return os.str();
}

}  // namespace cinechaser
