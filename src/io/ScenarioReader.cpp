#include "uvs/io/ScenarioReader.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace uvs::io {

namespace {

std::string typeName(const nlohmann::json& j) {
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_boolean()) return "a boolean";
  if (j.is_array()) return "a list";
  if (j.is_object()) return "an object";
  return "null";
}

std::string formatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

nlohmann::json yamlToJson(const YAML::Node& node, const std::string& source) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& item : node) a.push_back(yamlToJson(item, source));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : node) o[kv.first.as<std::string>()] = yamlToJson(kv.second, source);
      return o;
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (node.Tag() == "!") return s;  // quoted: a string
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
      if (s == "null" || s == "~") return nullptr;
      std::int64_t i = 0;
      auto [pi, ei] = std::from_chars(s.data(), s.data() + s.size(), i);
      if (ei == std::errc() && pi == s.data() + s.size()) return i;
      std::uint64_t u = 0;  // above 2^63: a study's 64-bit trial seed, as JSON reads it
      auto [pu, eu] = std::from_chars(s.data(), s.data() + s.size(), u);
      if (eu == std::errc() && pu == s.data() + s.size()) return u;
      char* end = nullptr;
      const double d = std::strtod(s.c_str(), &end);
      if (!s.empty() && end == s.c_str() + s.size()) return d;
      return s;
    }
  }
  return nullptr;
}

}  // namespace

const nlohmann::json ObjectReader::kEmpty = nlohmann::json::object();

nlohmann::json parseYaml(const std::string& text, const std::string& source) {
  try {
    return yamlToJson(YAML::Load(text), source);
  } catch (const YAML::Exception& e) {
    throw common::InputError(source + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

nlohmann::json loadDocument(const std::filesystem::path& file) {
  const std::string source = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw common::InputError(source + ": no such file");
  if (std::filesystem::is_directory(file, ec)) throw common::InputError(source + ": is a directory, not a scenario file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw common::InputError(source + ": cannot open for reading");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  const std::string ext = file.extension().string();
  if (ext == ".yaml" || ext == ".yml") return parseYaml(text, source);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw common::InputError(source + ": JSON " + what);
  }
}

ObjectReader::ObjectReader(const nlohmann::json& object, std::string source, std::string prefix)
    : object_(&object), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (!object.is_object()) {
    if (prefix_.empty()) throw common::InputError(source_ + ": the scenario must be an object (a map of keys), not " + typeName(object));
    throw common::InputError(source_ + ": " + prefix_ + ": must be an object, not " + typeName(object));
  }
}

void ObjectReader::fail(const char* key, const std::string& problem) const {
  throw common::InputError(source_ + ": " + name(key) + ": " + problem);
}

const nlohmann::json& ObjectReader::get(const char* key) {
  known_.insert(key);
  auto it = object_->find(key);
  return it == object_->end() ? kEmpty : *it;
}

void ObjectReader::number(const char* key, double& value, double lo, double hi, bool open_lo) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_number()) fail(key, "must be a number, not " + typeName(j));
  const double v = j.get<double>();
  const bool below = open_lo ? !(v > lo) : !(v >= lo);
  if (!std::isfinite(v) || below || v > hi) {
    std::string range = std::isinf(hi) ? (open_lo ? "must be > " : "must be >= ") + formatNumber(lo)
                                       : std::string("must be in ") + (open_lo ? "(" : "[") + formatNumber(lo) + ", " +
                                             formatNumber(hi) + "]";
    fail(key, range + " (got " + formatNumber(v) + ")");
  }
  value = v;
}

void ObjectReader::integer(const char* key, int& value, int lo, int hi) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_number_integer()) fail(key, "must be an integer, not " + (j.is_number() ? std::string("a fraction") : typeName(j)));
  const auto v = j.get<std::int64_t>();
  if (v < lo || v > hi)
    fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + std::to_string(v) + ")");
  value = static_cast<int>(v);
}

void ObjectReader::seed(const char* key, std::uint64_t& value) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_number_integer() || (j.is_number_integer() && !j.is_number_unsigned() && j.get<std::int64_t>() < 0))
    fail(key, "must be a non-negative integer");
  value = j.get<std::uint64_t>();
}

void ObjectReader::boolean(const char* key, bool& value) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_boolean()) fail(key, "must be true or false, not " + typeName(j));
  value = j.get<bool>();
}

void ObjectReader::text(const char* key, std::string& value) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_string()) fail(key, "must be a string, not " + typeName(j));
  value = j.get<std::string>();
}

void ObjectReader::choice(const char* key, std::string& value, std::initializer_list<const char*> allowed) {
  std::string v = value;
  text(key, v);
  std::string list;
  for (const char* a : allowed) {
    if (v == a) { value = v; return; }
    list += list.empty() ? "" : ", ";
    list += a;
  }
  fail(key, "must be one of " + list + " (got \"" + v + "\")");
}

void ObjectReader::vector3(const char* key, Eigen::Vector3d& value) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_array() || j.size() != 3) fail(key, "must be a list of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const auto& e = j[static_cast<std::size_t>(i)];
    if (!e.is_number()) fail(key, "must be a list of 3 numbers (item " + std::to_string(i + 1) + " is " + typeName(e) + ")");
    v(i) = e.get<double>();
  }
  value = v;
}

void ObjectReader::vector3List(const char* key, std::vector<Eigen::Vector3d>& value, std::size_t min_count) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  if (!j.is_array()) fail(key, "must be a list of [x, y, z] points");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& p = j[i];
    bool ok = p.is_array() && p.size() == 3;
    for (std::size_t k = 0; ok && k < 3; ++k) ok = p[k].is_number();
    if (!ok) fail(key, "item " + std::to_string(i + 1) + " must be a list of 3 numbers [x, y, z]");
    out.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  if (out.size() < min_count)
    fail(key, "needs at least " + std::to_string(min_count) + " points (got " + std::to_string(out.size()) + ")");
  value = std::move(out);
}

void ObjectReader::numbers(const char* key, std::vector<double>& value, std::size_t count, double lo, double hi) {
  if (!has(key)) { known_.insert(key); return; }
  const nlohmann::json& j = get(key);
  const std::string what = (count ? "a list of " + std::to_string(count) : std::string("a non-empty list of")) +
                           " numbers in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]";
  if (!j.is_array() || (count ? j.size() != count : j.empty())) fail(key, "must be " + what);
  std::vector<double> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    if (!e.is_number()) fail(key, "must be " + what + " (item " + std::to_string(i + 1) + " is " + typeName(e) + ")");
    const double v = e.get<double>();
    if (!(v >= lo && v <= hi)) fail(key, "must be " + what + " (item " + std::to_string(i + 1) + " is " + formatNumber(v) + ")");
    out.push_back(v);
  }
  value = std::move(out);
}

void ObjectReader::jointAnglesDeg(const char* key, Eigen::Matrix<double, 6, 1>& radians) {
  std::vector<double> v;
  numbers(key, v, 6, -720.0, 720.0);
  for (std::size_t i = 0; i < v.size(); ++i) radians(static_cast<Eigen::Index>(i)) = v[i] * EIGEN_PI / 180.0;
}

ObjectReader ObjectReader::child(const char* key) {
  const nlohmann::json& j = get(key);
  return ObjectReader(j, source_, name(key));
}

void ObjectReader::finish() const {
  for (const auto& kv : object_->items()) {
    if (known_.count(kv.key())) continue;
    std::string list;
    for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
    throw common::InputError(source_ + ": " + name(kv.key().c_str()) + ": unknown key (known here: " + list + ")");
  }
}

}  // namespace uvs::io
