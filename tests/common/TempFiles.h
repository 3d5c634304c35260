#pragma once
// Test helper (not installed): a fresh temporary folder per test process, and a file written into it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace uvs_test {

/// <temp>/<prefix>_<pid>, emptied and created.
inline std::filesystem::path freshTempDir(const std::string& prefix) {
  const auto dir = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// dir/name with `text`; its path.
inline std::filesystem::path write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

}  // namespace uvs_test
