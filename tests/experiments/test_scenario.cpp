// Scenario files: defaults round trip, YAML = JSON, and one clear error per bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "uvs/report/RunFolder.h"
#include "experiments/ibvs/IbvsScenario.h"
#include "uvs/io/ScenarioReader.h"

namespace {

using namespace uvs;

using uvs::common::InputError;
using uvs::experiments::IbvsScenario;
using nlohmann::json;

std::string errorOf(const json& doc) {
  try {
    IbvsScenario::fromJson(doc, "s.json").checkGeometry("s.json");
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(IbvsScenario, DefaultsRoundTripThroughJson) {
  const IbvsScenario d = IbvsScenario::defaults();
  const IbvsScenario r = IbvsScenario::fromJson(d.toJson(), "d");
  EXPECT_EQ(r.toJson(), d.toJson());
  EXPECT_NO_THROW(d.checkGeometry("default"));
  EXPECT_EQ(d.camera.px, 400.0);  // the seed paper's K, eq. 32
  EXPECT_EQ(d.camera.u0, 400.0);
  EXPECT_EQ(d.camera.v0, 300.0);
  EXPECT_EQ(d.camera.xi, 1.0);
}

TEST(IbvsScenario, PartialFileOverridesDefaults) {
  const IbvsScenario s = IbvsScenario::fromJson(json::parse(R"({"camera": {"xi": 0.5}, "seed": 9})"), "p");
  EXPECT_EQ(s.camera.xi, 0.5);
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.points.size(), IbvsScenario::defaults().points.size());
}

// A study's trial seeds are 64-bit: YAML reads one above 2^63 as JSON does, and a negative one is refused.
TEST(IbvsScenario, YamlReadsASixtyFourBitSeed) {
  const IbvsScenario s = IbvsScenario::fromJson(uvs::io::parseYaml("seed: 16836161867980068218\n", "s.yaml"), "s.yaml");
  EXPECT_EQ(s.seed, 16836161867980068218ULL);
  EXPECT_THROW(IbvsScenario::fromJson(uvs::io::parseYaml("seed: -3\n", "n.yaml"), "n.yaml"), uvs::common::InputError);
}

TEST(IbvsScenario, YamlReadsLikeJson) {
  const std::string yaml =
      "name: 'from yaml'\n"
      "seed: 4\n"
      "camera: {xi: 0.8, width: 640}\n"
      "control:\n  gain: 0.25\n  interaction: mean\n"
      "perspective_baseline: false\n";
  const json doc = uvs::io::parseYaml(yaml, "y.yaml");
  const IbvsScenario y = IbvsScenario::fromJson(doc, "y.yaml");
  const IbvsScenario j = IbvsScenario::fromJson(
      json::parse(R"({"name": "from yaml", "seed": 4, "camera": {"xi": 0.8, "width": 640},
                      "control": {"gain": 0.25, "interaction": "mean"}, "perspective_baseline": false})"),
      "j.json");
  EXPECT_EQ(y.toJson(), j.toJson());
}

TEST(IbvsScenario, EachBadInputGivesOneLineNamingTheKey) {
  struct Case {
    const char* doc;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"camera": {"focal": 3}})", "s.json: camera.focal: unknown key"},
      {R"({"colour": 3})", "s.json: colour: unknown key"},
      {R"({"camera": {"xi": "wide"}})", "s.json: camera.xi: must be a number, not a string"},
      {R"({"camera": {"xi": -1}})", "s.json: camera.xi: must be in [0, 10] (got -1)"},
      {R"({"camera": {"px": 0}})", "s.json: camera.px: must be > 0 (got 0)"},
      {R"({"camera": {"width": 10.5}})", "s.json: camera.width: must be an integer"},
      {R"({"camera": 3})", "s.json: camera: must be an object"},
      {R"({"points": [[0,0,0],[1,0,0],[0,1,0]]})", "s.json: points: needs at least 4 points (got 3)"},
      {R"({"points": [[0,0,0],[1,0,0],[0,1,0],[1,1]]})", "s.json: points: item 4 must be a list of 3 numbers"},
      {R"({"control": {"interaction": "both"}})", "s.json: control.interaction: must be one of current, desired, mean"},
      {R"({"control": {"gain": 0}})", "s.json: control.gain: must be in (0, 1000]"},
      {R"({"initial": {"position": [0, 0]}})", "s.json: initial.position: must be a list of 3 numbers"},
      {R"({"simulation": {"max_iterations": 0}})", "s.json: simulation.max_iterations: must be in [1,"},
      {R"({"noise": {"model": "salt"}})", "s.json: noise.model: must be one of uniform, gaussian"},
      {R"({"seed": -3})", "s.json: seed: must be a non-negative integer"},
      {R"({"perspective_baseline": 1})", "s.json: perspective_baseline: must be true or false"},
      {R"([1, 2])", "s.json: the scenario must be an object"},
      // Geometry: behind a perspective camera, outside the image.
      {R"({"camera": {"xi": 0}, "initial": {"position": [0, 0, 0.5]}})", "s.json: initial: point 1 is not projectable"},
      {R"({"camera": {"xi": 0}})", "s.json: initial: point 2 projects to (1021.0"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(json::parse(c.doc));
    EXPECT_EQ(msg.rfind(c.expected, 0), 0u) << "doc " << c.doc << "\n got: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("uvs-test-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  std::filesystem::path dir_;
};

using LoadDocument = TempDir;

TEST_F(LoadDocument, ReportsMissingFilesAndSyntaxErrorsWithTheirPlace) {
  auto error = [](const std::filesystem::path& p) -> std::string {
    try {
      uvs::io::loadDocument(p);
    } catch (const common::InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error(dir_ / "none.json").find("none.json: no such file"), std::string::npos);
  EXPECT_NE(error(dir_).find("is a directory"), std::string::npos);
  const std::string json_msg = error(write("bad.json", "{\n  \"camera\": {\"xi\": 1,}\n}\n"));
  EXPECT_NE(json_msg.find("bad.json: JSON parse error at line 2"), std::string::npos) << json_msg;
  const std::string yaml_msg = error(write("bad.yaml", "camera:\n  xi: [1, 2\nseed: 3\n"));
  EXPECT_NE(yaml_msg.find("bad.yaml: YAML syntax error at line"), std::string::npos) << yaml_msg;
  EXPECT_EQ(uvs::io::loadDocument(write("ok.yml", "seed: 5\n"))["seed"], 5);
}

using RunFolder = TempDir;

TEST_F(RunFolder, IsWrittenCompletelyOrNotAtAll) {
  const auto target = dir_ / "run";
  {
    uvs::report::RunFolder f(target);
    f.writeText("a.txt", "partial");
    // destroyed without commit: as if the run had failed
  }
  EXPECT_FALSE(std::filesystem::exists(target));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), std::filesystem::directory_iterator()), 0);
  {
    uvs::report::RunFolder f(target);
    f.writeJson("summary.json", json{{"ok", true}});
    f.commit();
  }
  EXPECT_TRUE(std::filesystem::exists(target / "summary.json"));
  {  // an earlier run is replaced whole
    uvs::report::RunFolder f(target);
    f.writeJson("summary.json", json{{"ok", false}});
    f.writeText("b.txt", "x");
    f.commit();
  }
  EXPECT_TRUE(std::filesystem::exists(target / "b.txt"));
  // A folder that is not a run folder is never overwritten.
  write("keep.txt", "user data");
  EXPECT_THROW(uvs::report::RunFolder{dir_}, common::InputError);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "keep.txt"));
}

}  // namespace
