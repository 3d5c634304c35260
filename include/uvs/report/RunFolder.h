#pragma once
/// \file RunFolder.h
/// A run folder that is written completely or not at all.

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <string>

namespace uvs::report {

/// Files are written into a hidden staging folder beside the target; commit()
/// replaces the target by it in one rename. If commit() is never called (an
/// exception, a failed run that should leave nothing), the destructor removes
/// the staging folder and the target is untouched.
///
/// To avoid deleting user data, an existing target is replaced only if it is
/// empty or holds a previous run (a summary.json) or an unfinished study shard
/// (its journal, trials.partial.jsonl); otherwise the constructor throws
/// uvs::common::InputError.
class RunFolder {
 public:
  explicit RunFolder(std::filesystem::path target);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  /// Whether `p` may be replaced by a run folder: absent, empty, or a run folder (see above).
  static bool replaceable(const std::filesystem::path& p);

  const std::filesystem::path& target() const { return target_; }
  /// Path of a file inside the staging folder (write there, then commit()).
  std::filesystem::path path(const std::string& name) const { return staging_ / name; }
  void writeText(const std::string& name, const std::string& text) const;
  /// Pretty-printed JSON with a trailing newline.
  void writeJson(const std::string& name, const nlohmann::json& value) const;
  /// Moves the staging folder into place. \throws std::runtime_error on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace uvs::report
