#pragma once
/// \file Error.h
/// The error type for bad user input (scenario files, command-line values).

#include <stdexcept>
#include <string>

namespace uvs {

/// Bad user input: the message is one complete line naming the source (file
/// or option), the key and the problem, e.g.
/// "scene.json: camera.xi: must be >= 0 (got -1)". Programs print it and exit 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace uvs
