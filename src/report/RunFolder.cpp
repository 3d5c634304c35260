#include "uvs/report/RunFolder.h"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <fstream>
#include <system_error>

#include "uvs/common/Error.h"

namespace uvs::report {

namespace fs = std::filesystem;

bool RunFolder::replaceable(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return true;
  if (!fs::is_directory(p, ec)) return false;
  return fs::is_empty(p, ec) || fs::exists(p / "summary.json", ec) || fs::exists(p / "trials.partial.jsonl", ec);
}

RunFolder::RunFolder(fs::path target) : target_(std::move(target)) {
  if (target_.empty()) throw common::InputError("--out: the output folder name is empty");
  if (!target_.has_filename()) target_ = target_.parent_path();
  if (!replaceable(target_))
    throw common::InputError("--out " + target_.string() +
                     ": exists and is not a uvs run folder (no summary.json); refusing to overwrite it");
  fs::path parent = target_.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw common::InputError("--out " + target_.string() + ": cannot create " + parent.string() + ": " + ec.message());
  staging_ = parent / ("." + target_.filename().string() + ".staging-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw common::InputError("--out " + target_.string() + ": cannot create " + staging_.string() + ": " + ec.message());
}

RunFolder::~RunFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void RunFolder::writeText(const std::string& name, const std::string& text) const {
  std::ofstream out(path(name), std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path(name).string());
}

void RunFolder::writeJson(const std::string& name, const nlohmann::json& value) const {
  writeText(name, value.dump(2) + "\n");
}

void RunFolder::commit() {
  std::error_code ec;
  const fs::path old = staging_.string() + ".old";
  bool had_old = false;
  if (fs::exists(target_, ec)) {
    fs::rename(target_, old, ec);
    if (ec) throw std::runtime_error("cannot replace " + target_.string() + ": " + ec.message());
    had_old = true;
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    if (had_old) fs::rename(old, target_, ec);
    throw std::runtime_error("cannot move the run folder into " + target_.string() + ": " + ec.message());
  }
  committed_ = true;
  if (had_old) fs::remove_all(old, ec);
}

}  // namespace uvs::report
