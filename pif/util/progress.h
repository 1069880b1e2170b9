#pragma once
// A progress reporter for long jobs (after PBRT-v4's ProgressReporter): done/total, rate and ETA on
// one rewritten terminal line; silent when the stream is not a terminal or when quiet is set.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace pif {

// Reports progress of `total` work units to a FILE stream (stderr by default).
class ProgressReporter {
 public:
  // `title` names the job; `quiet` silences it; output goes to `stream` only if it is a TTY, unless
  // `force` is set (tests).
  ProgressReporter(std::string title, int64_t total, bool quiet, FILE* stream = stderr,
                   bool force = false);
  ~ProgressReporter();

  // Adds `n` finished units; redraws at most every 100 ms.
  void Update(int64_t n = 1);

  // Finishes the line (called by the destructor too).
  void Done();

  // The line that would be drawn now, e.g. "fit  120/300 (40%)  85.2/s  ETA 2.1 s".
  std::string Line() const;

  // Whether anything is drawn at all.
  bool enabled() const { return enabled_; }

 private:
  double ElapsedSeconds() const;

  std::string title_;
  int64_t total_;
  int64_t done_ = 0;
  bool enabled_;
  bool finished_ = false;
  FILE* stream_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace pif
