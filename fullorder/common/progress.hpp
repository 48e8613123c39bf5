#pragma once
// Progress and cost measures shared by every layer. Library code never prints:
// it reports through a Log the caller passes (the CLI prints to stderr, the
// Python module may forward to a callback, tests pass no_log), and measures its
// own wall time and memory for the summaries it returns.
#include <chrono>
#include <functional>
#include <string>

namespace aqueous {

/// A progress message sink (one line per call, no trailing newline).
using Log = std::function<void(const std::string&)>;

/// A Log that drops every message.
inline void no_log(const std::string&) {}

/// Wall-clock stopwatch [s], started at construction.
class Stopwatch {
public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Peak resident set size of this process so far [MB]: VmHWM of /proc/self/status, the
/// high-water mark of this program's own address space. getrusage's ru_maxrss (the fallback
/// where /proc is missing) also counts the resident size of the parent at fork, so a child
/// started by a large process would report the parent's memory.
double peak_rss_mb();

/// The same VmHWM of a running process [MB]; 0 if it cannot be read.
double process_peak_rss_mb(int pid);

}  // namespace aqueous
