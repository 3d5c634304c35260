#pragma once
// Progress lines on stderr for the `uvs` program: on a terminal one line rewritten in place, shown once the
// work has lasted a second; otherwise (a cluster job's log) a plain line every --progress-every seconds.
// Nothing with --quiet.

#include <chrono>
#include <string>

#include "uvs/common/Progress.h"

namespace uvs::app {

class ProgressPrinter {
 public:
  /// `who`: the line's prefix ("uvs plan study"); every_s <= 0: no plain lines (a terminal still gets its line).
  ProgressPrinter(std::string who, bool quiet, double every_s);
  ~ProgressPrinter();  ///< ends a line drawn in place
  /// Whether anything can be shown (not quiet, and a terminal or a period for plain lines).
  bool active() const { return active_; }
  bool terminal() const { return terminal_; }
  /// Shows `text` now if due (force: whatever the time, e.g. the last one).
  void show(const std::string& text, bool force = false);
  /// A plain line at once, ending an in-place one (e.g. "resuming ..."), even without progress lines.
  void note(const std::string& text);
  /// The sink for the closed loops of this thread: "loop 2: period 340 of at most 3001, 450 periods/s".
  common::ProgressSink loopSink();
  double elapsedSeconds() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string who_;
  bool terminal_ = false, active_ = false, drawn_ = false;
  double every_s_ = 0;
  Clock::time_point start_ = Clock::now(), last_ = start_;
  // loopSink's state
  int loop_ = 0;
  long last_done_ = -1;
  Clock::time_point loop_start_ = start_;
};

/// "45 s", "3 min 05 s", "2 h 07 min"; "?" when not finite.
std::string durationText(double seconds);

}  // namespace uvs::app
