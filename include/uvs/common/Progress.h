#pragma once
/// \file Progress.h
/// Progress of long work, for a person watching: the closed loops (uvs::servo::runEyeInHandLoop,
/// uvs::arm::runArmLoop) report each period to the sink installed on their thread, if any. Nothing is
/// reported where none is installed (the default): a loop then pays one thread-local load per period. The
/// sink decides what to show and how often (the `uvs` program: one line rewritten in place on a terminal, a
/// plain line every few seconds in a log); it must not throw.
///
/// \code
///   uvs::common::ScopedProgressSink watch([](const uvs::common::ProgressTick& t) {
///     if (t.done % 100 == 0) std::fprintf(stderr, "%ld %s\n", t.done, t.what);
///   });
///   runEyeInHandLoop(robot, source, controller, limits);  // reports to `watch` until it returns
/// \endcode

#include <functional>
#include <utility>

namespace uvs::common {

/// One report: `done` units of `what` (e.g. "periods") since the work began (0 when it begins), and an upper
/// bound of the total (0: unknown; a loop may end before it, on convergence).
struct ProgressTick {
  const char* what = "";
  long done = 0;
  long bound = 0;
};
using ProgressSink = std::function<void(const ProgressTick&)>;

namespace detail {
inline thread_local const ProgressSink* progress_sink = nullptr;
}  // namespace detail

/// Installs `sink` on the calling thread while the object lives (the previous sink is restored after).
/// Work on other threads (a study's workers) does not report to it.
class ScopedProgressSink {
 public:
  explicit ScopedProgressSink(ProgressSink sink) : sink_(std::move(sink)), previous_(detail::progress_sink) {
    detail::progress_sink = sink_ ? &sink_ : nullptr;
  }
  ~ScopedProgressSink() { detail::progress_sink = previous_; }
  ScopedProgressSink(const ScopedProgressSink&) = delete;
  ScopedProgressSink& operator=(const ScopedProgressSink&) = delete;

 private:
  ProgressSink sink_;
  const ProgressSink* previous_;
};

/// Reports to the calling thread's sink, if one is installed.
inline void reportProgress(const char* what, long done, long bound = 0) {
  if (const ProgressSink* sink = detail::progress_sink) (*sink)(ProgressTick{what, done, bound});
}

}  // namespace uvs::common
