// The uvs program as a user runs it: exit codes, messages, run folders.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class App : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uvs-app-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) {
    const std::string cmd = std::string("cd '") + dir_.string() + "' && '" + UVS_EXE + "' " + args +
                            " >stdout.txt 2>stderr.txt </dev/null";
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "stdout.txt"), slurp(dir_ / "stderr.txt")};
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  // Only the scenario files this test wrote are left: no run folder, no staging folder.
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
};

TEST_F(App, DefaultIbvsConvergesAndWritesTheRunFolder) {
  const Result r = run("ibvs --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("converged"), std::string::npos);
  std::ifstream in(dir_ / "run" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["converged"], true);
  EXPECT_EQ(s["features_lost"], false);
  EXPECT_EQ(s["seed"], 1);
  EXPECT_LT(s["final_image_error_px"].get<double>(), 0.1);
  EXPECT_EQ(s["perspective_baseline"]["features_lost"], true);
  EXPECT_TRUE(fs::exists(dir_ / "run" / "image_trajectories.png"));
}

TEST_F(App, SameSeedSameOutputs) {
  write("noisy.json", R"({"noise": {"amplitude_px": 0.5}, "simulation": {"convergence_px": 0.6}})");
  ASSERT_EQ(run("ibvs noisy.json --seed 5 --out a -q").code, 0);
  ASSERT_EQ(run("ibvs noisy.json --seed 5 --out b -q").code, 0);
  ASSERT_EQ(run("ibvs noisy.json --seed 6 --out c -q").code, 0);
  EXPECT_EQ(slurp(dir_ / "a" / "log.csv"), slurp(dir_ / "b" / "log.csv"));
  EXPECT_NE(slurp(dir_ / "a" / "log.csv"), slurp(dir_ / "c" / "log.csv"));
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "a" / "summary.json"));
  EXPECT_EQ(s["seed"], 5);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "a" / "scenario.json"))["seed"], 5);
}

TEST_F(App, DumpScenarioIsTheResolvedScenarioAndRunsAgain) {
  const Result r = run("ibvs --dump-scenario");
  ASSERT_EQ(r.code, 0);
  const nlohmann::json dumped = nlohmann::json::parse(r.out);
  EXPECT_EQ(dumped["camera"]["xi"], 1.0);
  write("copy.json", r.out);
  ASSERT_EQ(run("ibvs copy.json --out run -q").code, 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "run" / "scenario.json")), dumped);
}

TEST_F(App, MissedGoalExitsWithOne) {
  write("short.yaml", "simulation:\n  max_iterations: 3\n");
  const Result r = run("ibvs short.yaml --out run");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("no convergence within 3 iterations"), std::string::npos) << r.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"))["converged"], false);
}

TEST_F(App, HelpAndVersion) {
  EXPECT_EQ(run("--help").code, 0);
  const Result h = run("ibvs --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--dump-scenario"), std::string::npos);
  const Result v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("uvs 0."), std::string::npos);
}

TEST_F(App, BadUsageExitsWithTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("fly").code, 2);
  EXPECT_EQ(run("ibvs --bogus").code, 2);
  EXPECT_EQ(run("ibvs --seed minus-one").code, 2);
  EXPECT_EQ(entries(), 0u);
}

TEST_F(App, EachBadInputGivesOneLineExitTwoAndNoRunFolder) {
  struct Case {
    const char* file;
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"missing.json", nullptr, "missing.json: no such file"},
      {"syntax.json", "{\"camera\": {\"xi\": 1,,}}", "syntax.json: JSON parse error at line 1"},
      {"syntax.yaml", "camera: [1, 2\n", "syntax.yaml: YAML syntax error"},
      {"key.json", R"({"camera": {"xii": 1}})", "key.json: camera.xii: unknown key"},
      {"type.json", R"({"control": {"gain": "fast"}})", "type.json: control.gain: must be a number, not a string"},
      {"range.json", R"({"simulation": {"dt": -0.1}})", "range.json: simulation.dt: must be in (0, 10]"},
      {"xi.yaml", "camera:\n  xi: -0.5\n", "xi.yaml: camera.xi: must be in [0, 10] (got -0.5)"},
      {"three.json", R"({"points": [[0,0,0],[0.1,0,0],[0,0.1,0]]})", "three.json: points: needs at least 4 points (got 3)"},
      {"behind.json", R"({"camera": {"xi": 0.0}, "initial": {"position": [0, 0, 0.5], "angle_deg": 0}})",
       "behind.json: initial: point 1 is not projectable"},
  };
  for (const Case& c : cases) {
    if (c.text) write(c.file, c.text);
    const std::size_t before = entries();
    const Result r = run(std::string("ibvs ") + c.file + " --out run");
    EXPECT_EQ(r.code, 2) << c.file;
    EXPECT_EQ(r.err.rfind(std::string("uvs ibvs: ") + c.expected, 0), 0u) << c.file << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.file << ": " << r.err;
    EXPECT_EQ(entries(), before) << c.file << ": something was written";
    EXPECT_FALSE(fs::exists(dir_ / "run")) << c.file;
  }
}

TEST_F(App, ShippedExampleScenariosRun) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(UVS_EXAMPLES)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("ibvs_", 0) != 0) continue;
    ++count;
    const Result r = run("ibvs '" + entry.path().string() + "' --out run -q");
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"))["converged"], true) << name;
  }
  EXPECT_GE(count, 2);
}

TEST_F(App, RefusesToOverwriteAFolderThatIsNotARunFolder) {
  fs::create_directories(dir_ / "mine");
  write("mine/notes.txt", "keep me");
  const Result r = run("ibvs --out mine");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("refusing to overwrite"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "mine" / "notes.txt"));
}

}  // namespace
