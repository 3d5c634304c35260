#pragma once
/// \file Status.h
/// The outcome of a fallible step: a code and a message, as Ceres' `Solver::Summary` or absl's `Status`.
///
/// uvs has three kinds of failure, and three mechanisms (docs/conventions.md):
/// - a broken precondition is a programmer's error: `assert`, or `std::invalid_argument` at the API boundary
///   (an options struct's `validate()`);
/// - bad user input (a file, a key, an argument) throws `common::InputError`, naming the input;
/// - an expected numerical or geometric failure (a point outside a model's domain, degenerate geometry, an
///   estimate that does not converge, an infeasible or unsafe plan) is a returned `Status`, or a result struct
///   holding one, or a `Result<T>` (a value or the status that says why there is none).

#include <cassert>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace uvs::common {

/// What happened, in the words every layer shares.
enum class StatusCode {
  ok,              ///< the step succeeded
  invalid_input,   ///< inputs the step cannot use (sizes that disagree, too few points, non-finite values)
  outside_domain,  ///< a point or pixel outside a model's valid domain (not projectable, not liftable)
  degenerate,      ///< the geometry does not determine the answer (collinear points, a null space too large)
  not_converged,   ///< an iterative solver stopped without a valid minimum
  infeasible,      ///< no solution satisfies the constraints (e.g. no path keeps every margin positive)
  not_found,       ///< what the step looks for is not in the data (a feature lost, merged or hidden in an image)
  declined,        ///< a solution exists but is not safe under the estimate's uncertainty: nothing moved
};

/// The code's name, e.g. "not_converged".
const char* toString(StatusCode code);

/// A code and, unless ok, one line saying why (naming the point, pair, joint or hypothesis concerned).
struct Status {
  StatusCode code = StatusCode::ok;
  std::string message;

  static Status success() { return {}; }
  static Status failure(StatusCode code, std::string message) {
    assert(code != StatusCode::ok);
    return {code, std::move(message)};
  }
  bool ok() const { return code == StatusCode::ok; }
  explicit operator bool() const { return ok(); }
};

/// A value, or the Status that says why there is none (absl's StatusOr). Dereferencing a failed result is a
/// programmer's error; value() checks and throws std::logic_error with the status' message.
template <typename T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit, so that a function can `return value;`
  Result(Status status) : status_(std::move(status)) {  // NOLINT: implicit, `return Status::failure(...)`
    assert(!status_.ok());
  }
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Status& status() const { return status_; }
  const T& value() const {
    if (!value_) throw std::logic_error("uvs::common::Result: no value (" + status_.message + ")");
    return *value_;
  }
  const T& operator*() const { return *value_; }
  const T* operator->() const { return &*value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

inline const char* toString(StatusCode code) {
  switch (code) {
    case StatusCode::ok: return "ok";
    case StatusCode::invalid_input: return "invalid_input";
    case StatusCode::outside_domain: return "outside_domain";
    case StatusCode::degenerate: return "degenerate";
    case StatusCode::not_converged: return "not_converged";
    case StatusCode::infeasible: return "infeasible";
    case StatusCode::not_found: return "not_found";
    case StatusCode::declined: return "declined";
  }
  return "unknown";
}

}  // namespace uvs::common
