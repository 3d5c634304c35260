#pragma once
// Shared pieces of the uvs subcommands: exit codes and the error wrapper.

#include <exception>
#include <functional>
#include <iostream>
#include <string>

#include "uvs/common/Error.h"

namespace uvs::app {

enum ExitCode : int { kSuccess = 0, kGoalFailed = 1, kBadInput = 2, kInternalError = 3 };

/// Runs a subcommand body; bad input prints one line "uvs <cmd>: <message>" and gives 2.
inline int guarded(const std::string& command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "uvs " << command << ": " << e.what() << '\n';
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "uvs " << command << ": internal error: " << e.what() << '\n';
    return kInternalError;
  }
}

}  // namespace uvs::app
