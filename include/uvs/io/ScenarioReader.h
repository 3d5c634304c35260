#pragma once
/// \file ScenarioReader.h
/// Loading scenario files (JSON or YAML) and reading them key by key with
/// type and range checks. Every failure throws uvs::common::InputError with one line
/// "<file>: <key.path>: <problem>".

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvs/common/Error.h"

namespace uvs::io {

/// The names of an enum's values in scenario files, e.g.
/// `constexpr NamedValue<Interaction> kInteractions[] = {{"current", Interaction::current}, ...};`.
template <typename E>
struct NamedValue {
  const char* name;
  E value;
};

/// The file name of an enum value. \throws std::logic_error when the table lacks it (a programming error).
template <typename E, std::size_t N>
const char* nameOf(E value, const NamedValue<E> (&table)[N]) {
  for (const auto& nv : table)
    if (nv.value == value) return nv.name;
  throw std::logic_error("nameOf: an enum value without a name");
}

/// Parses a JSON (.json) or YAML (.yaml, .yml) file into a JSON document.
/// Other extensions are read as JSON. \throws InputError (missing file, syntax error).
nlohmann::json loadDocument(const std::filesystem::path& file);
/// Parses YAML text into JSON (plain scalars become numbers or booleans where
/// they read as such; quoted scalars stay strings). \throws InputError.
nlohmann::json parseYaml(const std::string& text, const std::string& source);

/// Reads the keys of one JSON object. Each reader method leaves `value`
/// unchanged when the key is absent (the caller's default), and throws
/// InputError when it has the wrong type or range. finish() rejects any key
/// that no reader asked for.
class ObjectReader {
 public:
  /// \throws InputError if `object` is not a JSON object.
  ObjectReader(const nlohmann::json& object, std::string source, std::string prefix = "");

  bool has(const char* key) const { return object_->contains(key); }
  /// value must lie in [lo, hi]; with open_lo, in (lo, hi].
  void number(const char* key, double& value, double lo, double hi, bool open_lo = false);
  void integer(const char* key, int& value, int lo, int hi);
  void seed(const char* key, std::uint64_t& value);
  void boolean(const char* key, bool& value);
  void text(const char* key, std::string& value);
  void choice(const char* key, std::string& value, std::initializer_list<const char*> allowed);
  /// The enum value named by the key's string (one of the table's names).
  template <typename E, std::size_t N>
  void choice(const char* key, E& value, const NamedValue<E> (&table)[N]) {
    std::string v = nameOf(value, table);
    text(key, v);
    for (const auto& nv : table)
      if (v == nv.name) {
        value = nv.value;
        return;
      }
    std::string list;
    for (const auto& nv : table) list += std::string(list.empty() ? "" : ", ") + nv.name;
    fail(key, "must be one of " + list + " (got \"" + v + "\")");
  }
  void vector3(const char* key, Eigen::Vector3d& value);
  /// A list of numbers, each in [lo, hi]: exactly `count` of them, or (count = 0) at least one.
  void numbers(const char* key, std::vector<double>& value, std::size_t count, double lo, double hi);
  /// Six joint angles in degrees, each in [-720, 720], stored in radians (left as it is when the key is absent).
  void jointAnglesDeg(const char* key, Eigen::Matrix<double, 6, 1>& radians);
  void vector3List(const char* key, std::vector<Eigen::Vector3d>& value, std::size_t min_count);
  /// The value under key as it is (null if absent), marking the key as known;
  /// for structures the typed readers do not cover (lists of objects).
  const nlohmann::json& raw(const char* key) { return get(key); }
  /// The nested object under key (an empty one if absent).
  ObjectReader child(const char* key);
  /// \throws InputError naming the first unknown key and the known ones.
  void finish() const;

  /// Full dotted name of a key, e.g. "camera.xi".
  std::string name(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  [[noreturn]] void fail(const char* key, const std::string& problem) const;
  const std::string& source() const { return source_; }

 private:
  const nlohmann::json& get(const char* key);

  const nlohmann::json* object_;
  std::string source_, prefix_;
  std::set<std::string> known_;
  static const nlohmann::json kEmpty;
};

}  // namespace uvs::io
