#pragma once
/// \file Error.h
/// The error types for bad user input (scenario files, command-line values), and for a method that refuses
/// to move.

#include <stdexcept>
#include <string>

namespace uvs::common {

/// Bad user input: the message is one complete line naming the source (file
/// or option), the key and the problem, e.g.
/// "scene.json: camera.xi: must be >= 0 (got -1)". Programs print it and exit 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// A method that refuses, before moving, a goal it cannot reach safely (e.g. a planned path whose predicted
/// images leave the camera's): the message names why. Programs print it and exit 1, as for a goal not
/// reached; the input itself was valid.
class Declined : public std::runtime_error {
 public:
  explicit Declined(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace uvs::common
