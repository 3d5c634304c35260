#include "Progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace uvs::app {

std::string durationText(double s) {
  char b[40];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 3600)
    std::snprintf(b, sizeof b, "%d min %02d s", int(s) / 60, int(s) % 60);
  else
    std::snprintf(b, sizeof b, "%d h %02d min", int(s) / 3600, int(s) % 3600 / 60);
  return b;
}

ProgressPrinter::ProgressPrinter(std::string who, bool quiet, double every_s)
    : who_(std::move(who)), terminal_(isatty(fileno(stderr)) != 0), every_s_(every_s) {
  active_ = !quiet && (terminal_ || every_s_ > 0);
}

ProgressPrinter::~ProgressPrinter() {
  if (drawn_) std::fputc('\n', stderr);
}

double ProgressPrinter::elapsedSeconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

void ProgressPrinter::show(const std::string& text, bool force) {
  if (!active_) return;
  const Clock::time_point now = Clock::now();
  const double since_start = std::chrono::duration<double>(now - start_).count();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  const std::string line = who_ + ": " + text;
  if (terminal_) {
    // In place, at most ten times a second, once the work has lasted a second (short runs stay clean).
    if (!force && (since_start < 1.0 || (drawn_ && since_last < 0.1))) return;
    std::fprintf(stderr, "\r%-78s", line.c_str());
    drawn_ = true;
  } else {
    if (!force && since_last < every_s_) return;
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  last_ = now;
  std::fflush(stderr);
}

void ProgressPrinter::note(const std::string& text) {
  if (drawn_) std::fputc('\n', stderr), drawn_ = false;
  std::fprintf(stderr, "%s: %s\n", who_.c_str(), text.c_str());
  std::fflush(stderr);
}

common::ProgressSink ProgressPrinter::loopSink() {
  if (!active_) return {};
  return [this](const common::ProgressTick& t) {
    const Clock::time_point now = Clock::now();
    if (t.done < last_done_ || last_done_ < 0) ++loop_, loop_start_ = now;  // a new loop began
    last_done_ = t.done;
    const double s = std::chrono::duration<double>(now - loop_start_).count();
    char b[160];
    std::snprintf(b, sizeof b, "loop %d: %ld %s%s%s, %.0f %s/s", loop_, t.done, t.what, t.bound > 0 ? " of at most " : "",
                  t.bound > 0 ? std::to_string(t.bound).c_str() : "", s > 0 ? t.done / s : 0.0, t.what);
    show(b);
  };
}

}  // namespace uvs::app
