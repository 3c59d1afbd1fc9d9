#pragma once
// For tests that signal an app they started: whether the app has installed its handler yet
// (a signal before that kills it with the default action, whatever the app would have done).
#include <sys/types.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

namespace cinechaser::test {

/// True once process `pid` catches `sig` (/proc/<pid>/status SigCgt has its bit).
inline bool catchesSignal(pid_t pid, int sig) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("SigCgt:", 0) != 0) continue;
    const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
    return (mask >> (sig - 1)) & 1ULL;
  }
  return false;
}

/// Waits until `pid` catches `sig`, at most `timeout`; returns whether it does.
inline bool waitUntilCatches(pid_t pid, int sig,
                             std::chrono::seconds timeout = std::chrono::seconds(300)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!catchesSignal(pid, sig)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace cinechaser::test
