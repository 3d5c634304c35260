#include "uvs/io/ProjectiveModelFile.h"

#include <vector>

#include "uvs/io/ScenarioReader.h"

namespace uvs::io {

nlohmann::json projectiveModelToJson(const projective::ProjectiveModel& m) {
  auto flat = [](const auto& M) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index r = 0; r < M.rows(); ++r)
      for (Eigen::Index c = 0; c < M.cols(); ++c) a.push_back(M(r, c));
    return a;
  };
  nlohmann::json ops = nlohmann::json::array();
  for (const auto& H : m.operators) ops.push_back(flat(H));
  nlohmann::json mk = nlohmann::json::array();
  for (Eigen::Index k = 0; k < m.markers.cols(); ++k) mk.push_back(flat(Eigen::Vector4d(m.markers.col(k)).transpose()));
  return {{"format", "uvs-projective-model-1"},
          {"joints", m.joints()},
          {"operators_at_zero", ops},
          {"P", flat(m.P)},
          {"P_right", flat(m.Pp)},
          {"markers_at_zero", mk}};
}

projective::ProjectiveModel projectiveModelFromJson(const nlohmann::json& doc, const std::string& source) {
  ObjectReader r(doc, source);
  std::string format;
  r.text("format", format);
  if (format != "uvs-projective-model-1") r.fail("format", "must be \"uvs-projective-model-1\"");
  int joints = 0;
  r.integer("joints", joints, 1, 32);
  auto numbers = [&](const char* key, const nlohmann::json& a, std::size_t count) {
    if (!a.is_array() || a.size() != count) r.fail(key, "must be a list of " + std::to_string(count) + " numbers");
    std::vector<double> v;
    for (const auto& x : a) {
      if (!x.is_number()) r.fail(key, "must contain numbers only");
      v.push_back(x.get<double>());
    }
    return v;
  };
  projective::ProjectiveModel m;
  const nlohmann::json& ops = r.raw("operators_at_zero");
  if (!ops.is_array() || static_cast<int>(ops.size()) != joints)
    r.fail("operators_at_zero", "must hold one 16-number operator per joint (" + std::to_string(joints) + ")");
  for (const auto& o : ops) {
    const auto v = numbers("operators_at_zero", o, 16);
    m.operators.push_back(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data()));
  }
  const auto p = numbers("P", r.raw("P"), 12), pr = numbers("P_right", r.raw("P_right"), 12);
  m.P = Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>(p.data());
  m.Pp = Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>(pr.data());
  const nlohmann::json& mk = r.raw("markers_at_zero");
  if (!mk.is_array() || mk.size() < 3) r.fail("markers_at_zero", "must hold at least 3 markers of 4 numbers");
  m.markers.resize(4, static_cast<Eigen::Index>(mk.size()));
  for (std::size_t k = 0; k < mk.size(); ++k) {
    const auto v = numbers("markers_at_zero", mk[k], 4);
    m.markers.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::Vector4d>(v.data());
  }
  r.finish();
  return m;
}

projective::ProjectiveModel loadProjectiveModel(const std::filesystem::path& file) {
  return projectiveModelFromJson(loadDocument(file), file.string());
}

}  // namespace uvs::io
