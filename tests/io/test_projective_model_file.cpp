// The calibrated model file round trips, and a malformed one is rejected naming the key.
#include <gtest/gtest.h>

#include "experiments/projective/CalibrationReport.h"
#include "uvs/io/ProjectiveModelFile.h"

namespace {

using namespace uvs::experiments;
using namespace uvs::io;

TEST(ProjectiveModelFile, RoundTripsAndRejectsMalformedFiles) {
  uvs::projective::ProjectiveModel m;
  for (int j = 0; j < 6; ++j) m.operators.push_back(uvs::projective::operatorFromFrame(Eigen::Matrix4d::Identity() + 0.1 * j * Eigen::Matrix4d::Ones()));
  m.P.setRandom();
  m.Pp.setRandom();
  m.markers = Eigen::Matrix4Xd::Random(4, 4);
  const nlohmann::json j = projectiveModelToJson(m);
  const auto back = projectiveModelFromJson(nlohmann::json::parse(j.dump()), "model.json");
  ASSERT_EQ(back.joints(), 6);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(back.operators[static_cast<std::size_t>(i)], m.operators[static_cast<std::size_t>(i)]);
  EXPECT_EQ(back.P, m.P);
  EXPECT_EQ(back.Pp, m.Pp);
  EXPECT_EQ(back.markers, m.markers);
  auto error = [](nlohmann::json doc) -> std::string {
    try {
      projectiveModelFromJson(doc, "model.json");
    } catch (const uvs::common::InputError& e) {
      return e.what();
    }
    return "no error";
  };
  nlohmann::json wrong = j;
  wrong["joints"] = 5;
  EXPECT_EQ(error(wrong).rfind("model.json: operators_at_zero: must hold one 16-number operator per joint (5)", 0), 0u);
  wrong = j;
  wrong["format"] = "other";
  EXPECT_EQ(error(wrong).rfind("model.json: format:", 0), 0u);
  wrong = j;
  wrong["P"] = {1, 2, 3};
  EXPECT_EQ(error(wrong).rfind("model.json: P: must be a list of 12 numbers", 0), 0u);
}

}  // namespace
