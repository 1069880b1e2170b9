#include "pif/util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace pif {

ProgressReporter::ProgressReporter(std::string title, int64_t total, bool quiet, FILE* stream,
                                   bool force)
    : title_(std::move(title)),
      total_(std::max<int64_t>(total, 0)),
      enabled_(!quiet && stream != nullptr && (force || isatty(fileno(stream)))),
      stream_(stream),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressReporter::~ProgressReporter() { Done(); }

double ProgressReporter::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string ProgressReporter::Line() const {
  const double elapsed = ElapsedSeconds();
  const double rate = elapsed > 0.0 ? static_cast<double>(done_) / elapsed : 0.0;
  char buf[256];
  const int pct = total_ > 0 ? static_cast<int>(100 * done_ / total_) : 100;
  if (rate > 0.0 && done_ < total_) {
    const double eta = static_cast<double>(total_ - done_) / rate;
    std::snprintf(buf, sizeof buf, "%s  %lld/%lld (%d%%)  %.1f/s  ETA %.1f s", title_.c_str(),
                  static_cast<long long>(done_), static_cast<long long>(total_), pct, rate, eta);
  } else {
    std::snprintf(buf, sizeof buf, "%s  %lld/%lld (%d%%)  %.1f s", title_.c_str(),
                  static_cast<long long>(done_), static_cast<long long>(total_), pct, elapsed);
  }
  return buf;
}

void ProgressReporter::Update(int64_t n) {
  done_ = std::min(total_, done_ + n);
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100) && done_ < total_) return;
  last_draw_ = now;
  std::fprintf(stream_, "\r\033[K%s", Line().c_str());
  std::fflush(stream_);
}

void ProgressReporter::Done() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  std::fprintf(stream_, "\r\033[K%s\n", Line().c_str());
  std::fflush(stream_);
}

}  // namespace pif
