// The uvs program as a user runs it: exit codes, messages, run folders.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
           ("uvs-app-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args, const std::string& input = "") {
    std::ofstream(dir_ / "stdin.txt") << input;
    const std::string cmd = std::string("cd '") + dir_.string() + "' && '" + UVS_EXE + "' " + args +
                            " >stdout.txt 2>stderr.txt <stdin.txt";
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "stdout.txt"), slurp(dir_ / "stderr.txt")};
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    fs::remove(dir_ / "stdin.txt");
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
      {"fault.yaml", "faults: {latency: 3}", "fault.yaml: faults.latency: unknown key"},
      {"drop.yaml", "faults: {drop_rate: 1.5}", "drop.yaml: faults.drop_rate: must be in [0, 0.99]"},
      {"outlier.yaml", "faults: {outlier_px: [50, 20]}", "outlier.yaml: faults.outlier_px: must be [min, max] with 0 < min <= max"},
      {"occlusion.yaml", "faults: {occlusion: [{feature: 9, from_s: 1, to_s: 2}]}",
       "occlusion.yaml: faults: occlusion of feature 9: the scene has 8 points"},
      {"occlusion2.yaml", "faults: {occlusion: [{feature: 2, from_s: 2, to_s: 1}]}",
       "occlusion2.yaml: faults.occlusion[1].to_s: must be after from_s"},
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

// An estimated camera far from the camera it estimates is bad input in every scenario that has one, named;
// not an internal error (a fuzzed homography scenario with estimated_camera.v0 = -1e300 ended in exit 3).
TEST_F(App, AnEstimatedCameraOutOfRangeIsBadInput) {
  const struct {
    const char* command;
    const char* text;
    const char* expected;
  } cases[] = {
      {"homography", "estimated_camera: {px: 400, py: 400, u0: 320, v0: -1e300}", "estimated_camera.v0: must be in [-480, 960]"},
      {"homography", "estimated_camera: {px: 1e300, py: 400, u0: 320, v0: 240}", "estimated_camera.px: must be in (0, 64000]"},
      {"plan", "estimated_camera: {px: 412, py: 390, u0: 1e9, v0: 302}", "estimated_camera.u0: must be in [-800, 1600]"},
  };
  for (const auto& c : cases) {
    write("estimated.yaml", c.text);
    const std::size_t before = entries();
    const Result r = run(std::string(c.command) + " estimated.yaml --out run");
    EXPECT_EQ(r.code, 2) << c.command << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(entries(), before);
  }
}

TEST_F(App, IbvsOnRenderedImagesConvergesAndShowsWhatTheCameraSaw) {
  for (const char* example : {"ibvs_images.yaml", "ibvs_images_distorted.yaml"}) {
    const Result r = run(std::string("ibvs '") + UVS_EXAMPLES + "/images/" + example + "' --out run -q");
    ASSERT_EQ(r.code, 0) << example << ": " << r.err;
    const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
    EXPECT_EQ(s["converged"], true) << example;
    EXPECT_EQ(s["measurement"]["source"], "images") << example;
    EXPECT_GT(s["measurement"]["frames"].get<int>(), 100) << example;
    // vpDot2's centroids against the true projections of the dots' centres, along the whole run.
    EXPECT_LT(s["measurement"]["detection_rms_px"].get<double>(), 0.5) << example;
    EXPECT_LT(s["final_translation_error_m"].get<double>(), 0.005) << example;
    for (const char* f : {"frames.png", "bias.png", "run.avi"})
      EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << example << ": " << f;
    EXPECT_EQ(s["measurement"]["video_frames"].get<int>(), s["measurement"]["frames"].get<int>()) << example;
  }
}

// Every loop behind the fisheye models users calibrate today (Kannala-Brandt from a kalibr file, Double
// Sphere inline or from its file): the frames rendered through the model, the dots detected in its pixels,
// the controllers on the model's own coordinates. The truth (the simulator's pose) decides.
TEST_F(App, IbvsAndHomographyConvergeBehindKannalaBrandtAndDoubleSphereLensesOnImages) {
  for (const char* model : {"kannala_brandt", "double_sphere"})
    for (const char* command : {"ibvs", "homography"}) {
      const std::string example = std::string(command) + "_" + model + ".yaml";
      const Result r = run(std::string(command) + " '" + UVS_EXAMPLES + "/images/" + example + "' --out run -q");
      ASSERT_EQ(r.code, 0) << example << ": " << r.err;
      const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
      EXPECT_EQ(s["converged"], true) << example;
      EXPECT_EQ(s["measurement"]["source"], "images") << example;
      EXPECT_LT(s["measurement"]["detection_rms_px"].get<double>(), 0.3) << example;
      EXPECT_LT(s["final_translation_error_m"].get<double>(), 0.01) << example;
      EXPECT_LT(s["final_rotation_error_deg"].get<double>(), 1.0) << example;
      const nlohmann::json scenario = nlohmann::json::parse(slurp(dir_ / "run" / "scenario.json"));
      EXPECT_EQ(scenario["camera"]["model"], std::string(model) == "kannala_brandt" ? "kannala-brandt" : "double-sphere")
          << example;
    }
}

// The main job on rendered images behind both fisheyes (the tag scene, its corners detected in the fisheye's
// pixels): planned (certified), tracked, the goal reached, and the executed path inside the fisheye's image
// and apart from the obstacle by the truth.
TEST_F(App, PlanOnImagesBehindAKannalaBrandtFisheyeReachesTheGoalSafely) {
  const Result r = run(std::string("plan '") + UVS_EXAMPLES + "/images/plan_kannala_brandt.yaml' --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["success"], true);
  EXPECT_EQ(s["tracking"]["converged"], true);
  EXPECT_EQ(s["tracking"]["safe"], true);
  EXPECT_TRUE(s["tracking"]["violations"].empty()) << s["tracking"]["violations"].dump();
  EXPECT_EQ(s["measurement"]["source"], "images");
  EXPECT_LT(s["tracking"]["final_image_error_px"].get<double>(), 1.0);
}

TEST_F(App, PlanOnImagesBehindADoubleSphereFisheyeReachesTheGoalSafely) {
  const Result r = run(std::string("plan '") + UVS_EXAMPLES + "/images/plan_double_sphere.yaml' --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["success"], true);
  EXPECT_EQ(s["tracking"]["converged"], true);
  EXPECT_EQ(s["tracking"]["safe"], true);
  EXPECT_TRUE(s["tracking"]["violations"].empty()) << s["tracking"]["violations"].dump();
  EXPECT_LT(s["tracking"]["final_image_error_px"].get<double>(), 1.0);
}

TEST_F(App, HomographyOnRenderedDotsAndOnAnAprilTagConverges) {
  struct Case {
    const char* example;
    const char* detector;
    double max_translation_m, max_rotation_deg;
  };
  // The tag's 4 corners, 0.24 m apart at 1 m, leave the translation along x and the rotation about y nearly
  // ambiguous (their image differs by a fraction of a pixel at 2 cm): the 7 dots fix the pose about 3x better.
  for (const Case& c : {Case{"homography_images.yaml", "dots", 0.01, 0.5}, Case{"homography_apriltag.yaml", "apriltag", 0.04, 2.5}}) {
    const Result r = run(std::string("homography '") + UVS_EXAMPLES + "/images/" + c.example + "' --out run -q");
    ASSERT_EQ(r.code, 0) << c.example << ": " << r.err;
    const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
    EXPECT_EQ(s["converged"], true) << c.example;
    EXPECT_EQ(s["true_solution_identified"], true) << c.example;
    EXPECT_EQ(s["measurement"]["source"], "images") << c.example;
    EXPECT_EQ(s["measurement"]["detector"], c.detector) << c.example;
    EXPECT_LT(s["measurement"]["detection_rms_px"].get<double>(), 0.3) << c.example;
    EXPECT_LT(s["final_translation_error_m"].get<double>(), c.max_translation_m) << c.example;
    EXPECT_LT(s["final_rotation_error_deg"].get<double>(), c.max_rotation_deg) << c.example;
    for (const char* f : {"frames.png", "bias.png", "run.avi", "task.png"})
      EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << c.example << ": " << f;
  }
}

// The main job on images: the tag scene at the paper's 800x600 reaches the goal, and the same scene with its
// tags listed in the reverse order too (the correspondences come from the ids, not from the list or the
// images); the paper's dice at 800x600 are declined before moving, naming the merged pips, with the image
// they were merged in left for the user.
TEST_F(App, PlanOnRenderedTagsReachesTheGoalWhateverTheTagsOrder) {
  // The example with its tag lines (one a tag) in the reverse order.
  const std::string example = std::string(UVS_EXAMPLES) + "/images/plan_tags.yaml";
  std::istringstream in(slurp(example));
  std::vector<std::string> lines, tag_lines;
  for (std::string line; std::getline(in, line);) (line.rfind("  - {id:", 0) == 0 ? tag_lines : lines).push_back(line);
  ASSERT_EQ(tag_lines.size(), 5u);
  std::string reversed;
  for (const std::string& line : lines) {
    reversed += line + "\n";
    if (line == "tags:")
      for (auto it = tag_lines.rbegin(); it != tag_lines.rend(); ++it) reversed += *it + "\n";
    if (line == "  source: images") reversed += "  video: false\n";  // and in regions of interest
  }
  write("reversed.yaml", reversed);
  for (const std::string& scenario : {example, (dir_ / "reversed.yaml").string()}) {
    const bool video = scenario == example;
    const Result r = run("plan '" + scenario + "' --out run -q");
    ASSERT_EQ(r.code, 0) << scenario << ": " << r.err;
    const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
    EXPECT_EQ(s["success"], true) << scenario;
    EXPECT_EQ(s["measurement"]["detector"], "apriltag") << scenario;
    EXPECT_EQ(s["measurement"]["point_samples"].get<int>(), 20 * s["measurement"]["frames"].get<int>()) << scenario;
    EXPECT_LT(s["real"]["tracking"]["final_image_error_px"].get<double>(), 0.5) << scenario;
    EXPECT_EQ(s["real"]["tracking"]["violations"].size(), 0u) << scenario;
    for (const char* f : {"measured_start.png", "measured_goal.png"}) EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << scenario << ": " << f;
    for (const char* f : {"frames.png", "run.avi"}) EXPECT_EQ(fs::exists(dir_ / "run" / f), video) << scenario << ": " << f;
  }
  write("dice.yaml", "measurement: {source: images}\n");
  const Result r = run("plan dice.yaml --out run -q");
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["success"], false);
  EXPECT_EQ(s["failure"].get<std::string>().rfind("the measured start image: points 1 and 2 merged into one blob", 0), 0u)
      << s["failure"];
  EXPECT_TRUE(fs::exists(dir_ / "run" / "measured_start.png"));
}

// The studies on images: the homography study's variants are its modes on images (the sensor's noise),
// every trial reached by the truth on the tag's rendered frames.
TEST_F(App, HomographyStudyRunsOnRenderedImages) {
  const Result r = run(std::string("homography study '") + UVS_EXAMPLES + "/images/homography_apriltag.yaml' --trials 2 --jobs 2 --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  for (const char* v : {"switching on images", "mean on images", "oracle on images"}) {
    ASSERT_TRUE(s["variants"].contains(v)) << v;
    EXPECT_EQ(s["variants"][v]["outcomes"]["reached"]["count"], 2) << v;
    EXPECT_EQ(s["variants"][v]["moved_and_violated"], 0) << v;
  }
}

TEST_F(App, ProjectiveServoOnRenderedImagesFromBothCamerasConverges) {
  write("stereo.yaml", "measurement: {source: images, record_frames: true}\ngains: [1.0]\n"
                       "adaptive_gain: {enabled: false}\n"
                       "baselines: {metric_ibvs: {enabled: false}}\n");
  const Result r = run("projective servo stereo.yaml --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["converged"], true);
  EXPECT_EQ(s["measurement"]["source"], "images");
  for (const char* side : {"left", "right"}) {
    EXPECT_GT(s["measurement"][side]["frames"].get<int>(), 100) << side;
    EXPECT_LT(s["measurement"][side]["detection_rms_px"].get<double>(), 0.3) << side;
    for (const std::string f : {"_frames.png", "_bias.png", "_features.csv", "_replay.json"})
      EXPECT_TRUE(fs::exists(dir_ / "run" / (side + f))) << side << f;
    EXPECT_TRUE(fs::exists(dir_ / "run" / (std::string("run_") + side + ".avi"))) << side;
  }
  // The truth: the tool where the goal images were taught.
  EXPECT_LT(s["runs"][0]["final_tool_error_m"].get<double>(), 0.003);
  EXPECT_LT(s["runs"][0]["final_tool_error_deg"].get<double>(), 0.5);
  // Broyden's probe moves measured on images too, and its loop.
  EXPECT_EQ(s["baselines"]["broyden"]["converged"], true);
  EXPECT_LT(s["baselines"]["broyden"]["final_tool_error_m"].get<double>(), 0.01);
  // The right camera's recording replays to its live features.
  const Result replay = run("replay run/right_replay.json --out rep -q");
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_EQ(slurp(dir_ / "rep" / "features.csv"), slurp(dir_ / "run" / "right_features.csv"));
}

TEST_F(App, TheFisheyeCentroidBiasIsTheOutlinesAndGrowsWithTheDotsArea) {
  const Result r = run("bias --out bias -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "bias" / "summary.json"));
  const nlohmann::json& radii = s["radii"];
  ASSERT_EQ(radii.size(), 3u);
  for (const auto& k : radii) EXPECT_EQ(k["dots"], 63);
  // The outline's centroid moves from the projected centre as the square of the radius (a second-order
  // effect of the projection's curvature): x4 for each doubling.
  for (int k = 0; k < 2; ++k) {
    const double ratio = radii[k + 1]["max_area_centroid_bias_px"].get<double>() / radii[k]["max_area_centroid_bias_px"].get<double>();
    EXPECT_GT(ratio, 3.0) << k;
    EXPECT_LT(ratio, 5.0) << k;
  }
  // At the largest dots vpDot2 sees that bias (several tenths of a pixel at the border) and agrees with the
  // outline's centroid to a fraction of it.
  EXPECT_GT(radii[2]["max_bias_px"].get<double>(), 0.3);
  EXPECT_LT(radii[2]["max_detector_error_px"].get<double>(), 0.25);
  ASSERT_EQ(s["loops"].size(), 4u);
  for (const auto& l : s["loops"]) EXPECT_EQ(l["converged"], true) << l["loop"];
  EXPECT_TRUE(fs::exists(dir_ / "bias" / "bias.png"));
}

TEST_F(App, ReplayingARecordedRunGivesTheLiveRunsFeatures) {
  write("rec.yaml", "measurement: {source: images, record_frames: true}\nsimulation: {max_iterations: 40}\n"
                    "perspective_baseline: false\n");
  const Result live = run("ibvs rec.yaml --out rec -q");
  ASSERT_EQ(live.code, 1) << live.err;  // stopped before convergence: 41 frames are enough
  ASSERT_TRUE(fs::exists(dir_ / "rec" / "replay.json"));
  const Result replay = run("replay rec/replay.json --out rep -q");
  ASSERT_EQ(replay.code, 0) << replay.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "rep" / "summary.json"));
  EXPECT_EQ(s["frames_read"], 41);
  EXPECT_EQ(s["complete"], true);
  // The same detector on the same (lossless) frames: the same features, to the last digit.
  EXPECT_EQ(slurp(dir_ / "rep" / "features.csv"), slurp(dir_ / "rec" / "features.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "rep" / "frames.png"));

  // Started where there is no dot: the point and the frame are named, exit 1.
  nlohmann::json wrong = nlohmann::json::parse(slurp(dir_ / "rec" / "replay.json"));
  wrong["frames"] = (dir_ / "rec" / "frames" / "%06d.png").string();
  wrong["start_pixels"][2] = {20.0, 20.0};
  write("wrong.json", wrong.dump());
  const Result lost = run("replay wrong.json --out lost");
  EXPECT_EQ(lost.code, 1);
  EXPECT_NE(lost.out.find("point 2"), std::string::npos) << lost.out;
  EXPECT_NE(lost.out.find("frame 0"), std::string::npos) << lost.out;

  // An unreadable video, a missing one, no scenario: one line, exit 2, nothing written.
  write("junk.avi", "not a video");
  struct Case {
    std::string args, expected;
  };
  for (const Case& c : {Case{"replay rec/replay.json --frames junk.avi --out bad", "junk.avi: cannot read frames (not a video FFmpeg can decode)"},
                        Case{"replay rec/replay.json --frames none.avi --out bad", "none.avi: cannot read frames (no such file)"},
                        Case{"replay --out bad", "a replay scenario is required"}}) {
    const std::size_t before = entries();
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
    EXPECT_EQ(entries(), before) << c.args;
  }
}

TEST_F(App, ImageInputsThatCannotBeUsedGiveOneLineAndExitTwo) {
  struct Case {
    const char* file;
    const char* text;
    const char* expected;
    const char* command = "ibvs";
  };
  const Case cases[] = {
      {"auto4.yaml", "measurement: {source: images, detector: apriltag}",
       "auto4.yaml: control: detection.noise_px: auto estimates the noise from the homography's residuals, and 4 "
       "points leave none", "homography"},
      {"tagdots.yaml", "measurement: {source: images, detector: apriltag, dot_radius_m: 0.01}",
       "tagdots.yaml: measurement.dot_radius_m: is for dots", "homography"},
      {"hstudy.yaml", "measurement: {source: images}\nstudy: {noise_levels_px: [0.5]}",
       "hstudy.yaml: study.noise_levels_px: on images the noise is the sensor's", "homography study"},
      {"tagpts.yaml", "points: [[0, 0, 1], [0.1, 0, 1], [0, 0.1, 1], [0.1, 0.1, 1.1]]\n"
                      "tags: [{id: 1, centre: [0, 0, 0.5], facing: [0, 0, -1], size: 0.05}]",
       "tagpts.yaml: tags: replaces points", "plan"},
      {"tagtwice.yaml", "tags: [{id: 1, centre: [0, 0, 0.5], facing: [0, 0, -1], size: 0.05},"
                        " {id: 1, centre: [0.1, 0, 0.5], facing: [0, 0, -1], size: 0.05}]",
       "tagtwice.yaml: tags[2].id: 1 is listed twice", "plan"},
      {"tagaway.yaml", "tags: [{id: 1, centre: [0.05, 0, 0.45], facing: [0, 0, 1], size: 0.05},"
                       " {id: 2, centre: [0.15, 0, 0.45], facing: [0, 0, -1], size: 0.05}]",
       "tagaway.yaml: tags[1] (id 1) faces away from the initial camera", "plan"},
      {"tagdots2.yaml", "tags: [{id: 1, centre: [0, 0, 0.5], facing: [0, 0, -1], size: 0.05}]\n"
                        "measurement: {source: images, detector: dots}",
       "tagdots2.yaml: measurement: detector: a tag scene is detected as AprilTags", "plan"},
      {"texture.yaml", "measurement: {source: images, texture: nowhere.png}",
       "texture.yaml: measurement.texture: no such image file: nowhere.png"},
      {"model.yaml", "camera: {model: kannala-brandt, fx: 400, fy: 400, cx: 400, cy: 300, width: 800, height: 600, "
                     "k1: 0, k2: 0, k3: 0}",
       "model.yaml: camera.k4: missing (the kannala-brandt model needs it)"},
      {"model2.yaml", "camera: {model: scaramuzza}", "model2.yaml: camera.model: unknown camera model 'scaramuzza'"},
      {"model3.yaml", "camera: {model: double-sphere, xi: 0.5, alpha: 0.6, fx: 300, fy: 300, cx: 400, cy: 300, "
                      "width: 800, height: 600, px: 300}",
       "model3.yaml: camera.px: not a parameter of the double-sphere model"},
      {"model4.yaml", "camera: {model: eucm, alpha: 0.6, beta: -1, fx: 300, fy: 300, cx: 400, cy: 300, width: 800, "
                      "height: 600}",
       "model4.yaml: camera.beta:"},
      {"tag.yaml", "measurement: {source: images, detector: apriltag}",
       "tag.yaml: measurement.detector: apriltag needs a planar target"},
      {"source.yaml", "measurement: {source: camera}", "source.yaml: measurement.source: must be one of geometric, images"},
  };
  for (const Case& c : cases) {
    write(c.file, c.text);
    const std::size_t before = entries();
    const Result r = run(std::string(c.command) + " " + c.file + " --out run");
    EXPECT_EQ(r.code, 2) << c.file;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.file << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.file << ": " << r.err;
    EXPECT_EQ(entries(), before) << c.file;
  }
}

// The defaults through a measurement 3 periods late, and with a feature hidden for 1 s mid-path: they
// converge and stay safe, and the summary says what the loop met.
TEST_F(App, TheDefaultsConvergeThroughLatencyAndAnOcclusion) {
  write("ibvs_late.yaml", "faults: {latency_periods: 3, occlusion: [{feature: 2, from_s: 2, to_s: 3}]}\nperspective_baseline: false");
  Result r = run("ibvs ibvs_late.yaml --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["converged"], true);
  EXPECT_GT(s["min_image_margin_px"].get<double>(), 0.0);
  EXPECT_EQ(s["faults"]["latency_periods"], 3);
  EXPECT_EQ(s["faults"]["occluded_feature_periods"], 25);
  write("plan_late.yaml", "faults: {latency_periods: 3, occlusion: [{feature: 4, from_s: 3.5, to_s: 4.5}]}");
  r = run("plan plan_late.yaml --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["success"], true);
  EXPECT_EQ(s["tracking"]["safe"], true);
  EXPECT_GT(s["tracking"]["faults"]["occluded_feature_periods"].get<int>(), 0);
}

// The arm servo through a measurement 2 periods late, dropped frames, wrong detections, the drives' limits
// and a marker hidden from both cameras for 1 s: it converges within the joint ranges, and says what it met.
TEST_F(App, TheArmServoGoesOnThroughFaultsAndAnOcclusion) {
  write("arm_faults.yaml",
        "gains: [0.5]\nadaptive_gain: {enabled: false}\nbaselines: {metric_ibvs: {enabled: false}, broyden: {enabled: false}}\n"
        "faults: {latency_periods: 2, drop_rate: 0.05, outlier_rate: 0.01, outlier_px: [20, 50], max_joint_speed: 0.7,\n"
        "         max_acceleration: 3, occlusion: [{feature: 2, from_s: 3, to_s: 4}]}\n");
  const Result r = run("projective servo arm_faults.yaml --out run -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  const nlohmann::json& loop = s["runs"][0];
  EXPECT_EQ(loop["converged"], true) << loop["stop_reason"];
  EXPECT_EQ(loop["left_joint_range"], false);
  EXPECT_LT(loop["final_tool_error_m"].get<double>(), 5e-3);
  const nlohmann::json& f = loop["faults"];
  // 1 s at 50 Hz, less the frames dropped meanwhile (the last one comes again, counted once).
  EXPECT_LE(f["occluded_marker_periods"].get<int>(), 50);
  EXPECT_GT(f["occluded_marker_periods"].get<int>(), 40);
  EXPECT_GT(f["dropped_frames"].get<int>(), 0);
  EXPECT_EQ(f["points_rejected"], f["outliers_injected"]);  // every wrong detection rejected, no right one
  EXPECT_EQ(f["plant_clipped_periods"], 0);                 // the command within the drives' limits
  // The arm's form of the limits is checked: one acceleration for every joint.
  write("arm_bad.yaml", "faults: {max_acceleration: [1, 2]}\n");
  const Result b = run("projective servo arm_bad.yaml --out bad");
  EXPECT_EQ(b.code, 2);
  EXPECT_EQ(b.err.rfind("uvs projective servo: arm_bad.yaml: faults.max_acceleration: must be a number", 0), 0u) << b.err;
  write("arm_bad2.yaml", "faults: {occlusion: [{feature: 6, from_s: 1, to_s: 2}]}\n");
  const Result o = run("projective servo arm_bad2.yaml --out bad");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("occlusion of feature 6"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(App, ShippedExampleScenariosRun) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(UVS_EXAMPLES)) {
    const std::string name = entry.path().filename().string();
    const std::string command = name.substr(0, name.find('_'));
    if (command != "ibvs" && command != "plan" && command != "homography" && command != "projective" &&
        command != "projective-servo")
      continue;
    ++count;
    const std::string sub = command == "projective"         ? "projective calibrate"
                            : command == "projective-servo" ? "projective servo"
                                                            : command;
    const Result r = run(sub + " '" + entry.path().string() + "' --out run -q");
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
    const char* key = command == "plan" ? "success" : command == "projective" ? "ok" : "converged";
    EXPECT_EQ(s[key], true) << name;
  }
  EXPECT_GE(count, 7);
}

TEST_F(App, DefaultPlanIsFeasibleTracksAndWritesTheRunFolder) {
  const Result r = run("plan --out run");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["feasible"], true);
  EXPECT_EQ(s["unified_image_inside"], true);
  EXPECT_EQ(s["ideal"]["feasible"], true);
  EXPECT_EQ(s["tracking"]["converged"], true);
  EXPECT_LT(s["ideal"]["tracking"]["final_image_error_px"].get<double>(), 1.0);
  EXPECT_LT(s["tracking"]["final_image_error_px"].get<double>(), 2.0);
  EXPECT_EQ(s["baselines"]["straight_path"]["feasible"], false);
  EXPECT_TRUE(fs::exists(dir_ / "run" / "camera_path.png"));
}

TEST_F(App, InfeasiblePlanExitsWithOneAndSaysWhy) {
  write("enclosed.json", R"({"obstacles": [{"centre": [0, 0.01, 0], "radius": 0.05}], "baselines": {"ibvs": false}})");
  const Result r = run("plan enclosed.json --out run");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("obstacle constraint of obstacle 1 is violated at w = 0"), std::string::npos) << r.out;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["feasible"], false);
  EXPECT_EQ(s["violated"][0], "obstacle");
}

TEST_F(App, PlanBadInputGivesOneLineExitTwoAndNoRunFolder) {
  struct Case {
    const char* file;
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"missing.yaml", nullptr, "missing.yaml: no such file"},
      {"key.json", R"({"planer": {}})", "key.json: planer: unknown key"},
      {"obstacle.json", R"({"obstacles": [{"centre": [0, 0], "radius": 0.1}]})",
       "obstacle.json: obstacles[1].centre: must be a list of 3 numbers"},
      {"algorithm.yaml", "planner: {algorithm: newton}\n", "algorithm.yaml: planner.algorithm: must be one of slsqp, mma, cobyla"},
      {"three.json", R"({"points": [[0,0,0.4],[0.1,0,0.4],[0,0.1,0.4]]})", "three.json: points: needs at least 4 points"},
  };
  for (const Case& c : cases) {
    if (c.text) {
      std::string text = c.text;
      for (std::size_t p; (p = text.find("\\n")) != std::string::npos;) text.replace(p, 2, "\n");
      write(c.file, text);
    }
    const std::size_t before = entries();
    const Result r = run(std::string("plan ") + c.file + " --out run");
    EXPECT_EQ(r.code, 2) << c.file;
    EXPECT_EQ(r.err.rfind(std::string("uvs plan: ") + c.expected, 0), 0u) << c.file << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(entries(), before) << c.file;
  }
}

TEST_F(App, HomographyModesRunAndReport) {
  const Result r = run("homography --out sw");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "sw" / "summary.json"));
  EXPECT_EQ(s["mode"], "switching");
  EXPECT_EQ(s["converged"], true);
  EXPECT_EQ(s["true_solution_identified"], true);
  EXPECT_GT(s["detection_iteration"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(dir_ / "sw" / "task.png"));
  EXPECT_TRUE(fs::exists(dir_ / "sw" / "log.csv"));
  const Result m = run("homography --mode mean --out mean -q");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_GT(nlohmann::json::parse(slurp(dir_ / "mean" / "summary.json"))["final_translation_error_m"].get<double>(), 1e-3);
  EXPECT_EQ(run("homography --mode best").code, 2);
  write("grid.json", R"({"points": [[-0.1,-0.1,1],[0,-0.1,1],[0.1,-0.1,1],[0,0.1,1]]})");
  const Result g = run("homography grid.json --out g");
  EXPECT_EQ(g.code, 2);
  EXPECT_EQ(g.err.rfind("uvs homography: grid.json: points: degenerate target: points 1, 2 and 3 are collinear", 0), 0u) << g.err;
  EXPECT_FALSE(fs::exists(dir_ / "g"));
}

TEST_F(App, ProjectiveCalibrateReachesTheNoiseFloorAndWritesTheModel) {
  const Result r = run("projective calibrate --out cal");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "cal" / "summary.json"));
  EXPECT_EQ(s["ok"], true);
  const double floor = s["noise_floor_px"].get<double>();
  EXPECT_NEAR(s["total_rms_px"].get<double>(), floor, 0.2 * floor);
  EXPECT_LT(s["heldout_rms_px"].get<double>(), 3.0 * s["noise_sigma_px"].get<double>());
  EXPECT_EQ(s["table1"].size(), 6u);
  EXPECT_TRUE(s["table1"][0].contains("fixed_3d_points_px"));
  EXPECT_TRUE(s["table1"][0].contains("free_3d_points_px"));
  for (const char* f : {"model.json", "observations.csv", "trial_motions.png", "residuals_per_axis.png", "scenario.json"})
    EXPECT_TRUE(fs::exists(dir_ / "cal" / f)) << f;
  EXPECT_EQ(run("projective").code, 2);  // a subcommand is required
  write("bad.yaml", "trials: {positions: 2}\n");
  const Result b = run("projective calibrate bad.yaml --out bad");
  EXPECT_EQ(b.code, 2);
  EXPECT_EQ(b.err.rfind("uvs projective calibrate: bad.yaml: trials.positions: must be in [3,", 0), 0u) << b.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(App, ProjectiveServoConvergesAtTheCommandedRateAndChecksItsModel) {
  ASSERT_EQ(run("projective calibrate --out cal -q").code, 0);
  const Result r = run("projective servo --model cal/model.json --gain 0.5 1.0 --out servo");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "servo" / "summary.json"));
  EXPECT_EQ(s["converged"], true);
  ASSERT_EQ(s["runs"].size(), 3u);  // the two gains and the adaptive gain
  EXPECT_GT(s["start"]["tool_offset_m"].get<double>(), 0.2);
  EXPECT_GT(s["start"]["tool_offset_deg"].get<double>(), 20.0);
  for (const auto& run_ : s["runs"]) {
    EXPECT_EQ(run_["converged"], true);
    if (run_["gain"].is_number()) {
      EXPECT_NEAR(run_["fitted_rate_over_gain"].get<double>(), 1.0, 0.1);
    }
    // With 0.1 px noise on the current and the recorded goal images.
    EXPECT_LT(run_["final_tool_error_m"].get<double>(), 5e-3);
    EXPECT_LT(run_["final_image_error_left_px"].get<double>(), 0.6);
  }
  const nlohmann::json& base = s["baselines"];
  for (const char* c : {"projective", "metric-ibvs", "broyden"}) EXPECT_TRUE(base.contains(c)) << c;
  EXPECT_EQ(base["metric-ibvs"]["sweep"].size(), 5u);
  for (const char* f : {"marker_trajectories.png", "joints.png", "error.png", "baselines_trajectories.png",
                        "baselines_error.png", "miscalibration_sweep.png", "log_gain_0.5.csv", "log_adaptive.csv",
                        "baseline_metric-ibvs.csv", "baseline_broyden.csv", "model.json"})
    EXPECT_TRUE(fs::exists(dir_ / "servo" / f)) << f;
  // A model that does not match the scenario (five markers expected, four calibrated).
  write("five.yaml", "markers: [[0, 0, 0.1], [0.05, 0, 0.1], [0, 0.05, 0.1], [0.05, 0.05, 0.12], [0.02, 0.01, 0.15]]\n");
  const Result m = run("projective servo five.yaml --model cal/model.json --out bad");
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.err.rfind("uvs projective servo: cal/model.json: has 6 joints and 4 markers; the scenario needs 6 and 5", 0), 0u)
      << m.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
  write("broken.json", R"({"format": "uvs-projective-model-1", "joints": 6})");
  const Result b = run("projective servo --model broken.json --out bad");
  EXPECT_EQ(b.code, 2);
  EXPECT_EQ(b.err.rfind("uvs projective servo: broken.json: operators_at_zero: must hold one 16-number operator per joint", 0), 0u)
      << b.err;
  EXPECT_EQ(run("projective servo --gain -1").code, 2);
  // The Monte Carlo study on the same model.
  const Result st = run("projective study --model cal/model.json --trials 3 --jobs 2 --out study");
  ASSERT_EQ(st.code, 0) << st.err << st.out;
  const nlohmann::json ss = nlohmann::json::parse(slurp(dir_ / "study" / "summary.json"));
  EXPECT_EQ(ss["trials"], 3);
  for (const char* c : {"projective", "projective-planned", "metric-ibvs", "broyden"})
    EXPECT_EQ(ss["variants"][c]["trials"], 3) << c;
  for (const char* f : {"trials.csv", "failures.csv", "study.png", "study.json"}) EXPECT_TRUE(fs::exists(dir_ / "study" / f)) << f;
  // Two shards merged give the single run's outputs, byte for byte.
  ASSERT_EQ(run("projective study --model cal/model.json --trials 3 --shard 0/2 --out s0").code, 0);
  ASSERT_EQ(run("projective study --model cal/model.json --trials 3 --shard 1/2 --out s1").code, 0);
  ASSERT_EQ(run("study merge s0 s1 --out merged").code, 0);
  for (const char* f : {"trials.csv", "failures.csv", "summary.json", "study.json"})
    EXPECT_EQ(slurp(dir_ / "merged" / f), slurp(dir_ / "study" / f)) << f;
  const Result zero = run("projective study --model cal/model.json --trials 0 --out bad");
  EXPECT_EQ(zero.code, 2);
  EXPECT_EQ(zero.err.rfind("uvs projective study: --trials: must be in [1, 10000000] (got 0)", 0), 0u) << zero.err;
  EXPECT_EQ(run("projective study --model cal/model.json --spread-deg 500 --out bad").code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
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

namespace {

std::string fileText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A study's outputs do not depend on the number of threads, and its shards, run as separate processes in
// the background (as a cluster's scheduler or GNU parallel would), merge into exactly the outputs of one run.
TEST_F(App, PlanStudyIsTheSameOnAnyThreadsAndItsShardsMergeIntoOneRun) {
  ASSERT_EQ(run("plan study --trials 6 --jobs 1 --out one -q").code, 0);
  ASSERT_EQ(run("plan study --trials 6 --jobs 2 --out two -q").code, 0);
  const std::string shards = "('" + std::string(UVS_EXE) + "' plan study --trials 6 --shard 0/2 --out s0 -q & '" +
                             UVS_EXE + "' plan study --trials 6 --shard 1/2 --out s1 -q & wait)";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " + shards).c_str()), 0);
  ASSERT_EQ(run("study merge s0 s1 --out merged -q").code, 0);
  for (const char* f : {"trials.csv", "failures.csv", "summary.json", "study.json"}) {
    const std::string a = fileText(dir_ / "one" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, fileText(dir_ / "two" / f)) << f;
    EXPECT_EQ(a, fileText(dir_ / "merged" / f)) << f;
  }
  EXPECT_TRUE(fs::exists(dir_ / "merged" / "study.png"));
  const nlohmann::json s = nlohmann::json::parse(fileText(dir_ / "one" / "summary.json"));
  int total = 0;
  for (const char* o : {"reached", "declined", "failed"}) total += s["outcomes"][o]["count"].get<int>();
  EXPECT_EQ(total, 6);
  EXPECT_EQ(s["moved_and_violated"].get<int>(), 0);
  const double lo = s["outcomes"]["reached"]["ci95"][0], hi = s["outcomes"]["reached"]["ci95"][1];
  EXPECT_LE(lo, s["outcomes"]["reached"]["rate"].get<double>());
  EXPECT_GE(hi, s["outcomes"]["reached"]["rate"].get<double>());
  // A shard alone holds its own trials only; merging it twice is refused.
  EXPECT_EQ(fileText(dir_ / "s0" / "trials.csv").find("\n1,"), std::string::npos);
  const Result twice = run("study merge s0 s0 --out bad");
  EXPECT_EQ(twice.code, 2);
  EXPECT_NE(twice.err.find("trial 0 is in two shards"), std::string::npos) << twice.err;
}

// A shard killed (SIGKILL, as a scheduler's preemption) after some trials and run again in its folder resumes
// from its journal and gives the outputs of an uninterrupted shard byte for byte; progress goes to a log
// file in plain lines, and --quiet is silent.
TEST_F(App, AKilledShardRunAgainResumesToTheOutputsOfAnUninterruptedOne) {
  const std::string study = "plan study --trials 80 --shard 1/2 --jobs 1 ";
  ASSERT_EQ(run(study + "--out whole -q").code, 0);
  const std::string kill = "cd '" + dir_.string() + "' && ('" + UVS_EXE + "' " + study +
                           "--out k >/dev/null 2>&1 & p=$!; for i in $(seq 2000); do "
                           "n=$(cat k/trials.partial.jsonl 2>/dev/null | wc -l); [ \"$n\" -ge 4 ] && break; sleep 0.02; "
                           "done; kill -9 $p; wait $p; true) 2>/dev/null";
  ASSERT_EQ(std::system(kill.c_str()), 0);
  ASSERT_TRUE(fs::exists(dir_ / "k" / "trials.partial.jsonl"));
  ASSERT_FALSE(fs::exists(dir_ / "k" / "summary.json")) << "the shard finished before it was killed";
  const Result unfinished = run("study merge k --out m");
  EXPECT_EQ(unfinished.code, 2);
  EXPECT_NE(unfinished.err.find("is an unfinished shard"), std::string::npos) << unfinished.err;
  const Result again = run(study + "--out k --progress-every 0.000001");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("resuming k: "), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("40/40 trials"), std::string::npos) << again.err;  // a plain line, not rewritten
  EXPECT_EQ(again.err.find('\r'), std::string::npos);
  for (const char* f : {"trials.csv", "failures.csv", "summary.json", "study.json"})
    EXPECT_EQ(fileText(dir_ / "k" / f), fileText(dir_ / "whole" / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "k" / "trials.partial.jsonl"));
  // Another seed in the killed shard's folder is refused by name, and --quiet prints nothing.
  ASSERT_EQ(std::system(kill.c_str()), 0);
  const Result other = run(study + "--out k --seed 9");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("holds an unfinished shard of another study (its seed differs"), std::string::npos) << other.err;
  const Result quiet = run(study + "--out k -q --progress-every 0.000001");
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(quiet.out, "");
}

// A single run's closed loops report their periods: plain lines in a log, none with --quiet.
TEST_F(App, ALoopReportsItsPeriodsInALogAndNothingWhenQuiet) {
  const Result logged = run("ibvs --out i --progress-every 0.000001");
  ASSERT_EQ(logged.code, 0) << logged.err;
  EXPECT_NE(logged.err.find("uvs ibvs: loop 1: 100 periods of at most "), std::string::npos) << logged.err.substr(0, 300);
  EXPECT_EQ(logged.err.find('\r'), std::string::npos);
  const Result quiet = run("ibvs --out i -q --progress-every 0.000001");
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.err, "");
  const Result bad = run("ibvs --out j --progress-every -1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--progress-every"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "j"));
}

TEST_F(App, HomographyStudyRunsEveryModeAtEveryNoiseLevelAndMergesItsShards) {
  write("h.yaml", "study: {noise_levels_px: [0, 0.5]}\n");
  ASSERT_EQ(run("homography study h.yaml --trials 6 --jobs 2 --out one -q").code, 0);
  ASSERT_EQ(run("homography study h.yaml --trials 6 --shard 0/2 --out s0 -q").code, 0);
  ASSERT_EQ(run("homography study h.yaml --trials 6 --shard 1/2 --out s1 -q").code, 0);
  ASSERT_EQ(run("study merge s0 s1 --out merged -q").code, 0);
  for (const char* f : {"trials.csv", "failures.csv", "summary.json", "study.json"})
    EXPECT_EQ(fileText(dir_ / "one" / f), fileText(dir_ / "merged" / f)) << f;
  const nlohmann::json s = nlohmann::json::parse(fileText(dir_ / "one" / "summary.json"));
  EXPECT_EQ(s["trials"], 6);
  ASSERT_EQ(s["variant_order"].size(), 6u);  // 3 modes x 2 levels
  for (const auto& v : s["variant_order"]) EXPECT_EQ(s["variants"][v.get<std::string>()]["trials"], 6) << v;
  // Without noise every start is reached, and the modes at one level share the trial's start.
  EXPECT_EQ(s["variants"]["switching at 0 px"]["outcomes"]["reached"]["count"], 6);
  EXPECT_EQ(s["variants"]["oracle at 0 px"]["outcomes"]["reached"]["count"], 6);
  const Result bad = run("homography study h.yaml --trials 0 --out bad");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.rfind("uvs homography study: --trials: must be in [1, 10000000] (got 0)", 0), 0u) << bad.err;
  write("bad.yaml", "study: {noise_levels_px: []}\n");
  const Result levels = run("homography study bad.yaml --out bad");
  EXPECT_EQ(levels.code, 2);
  EXPECT_EQ(levels.err.rfind("uvs homography study: bad.yaml: study.noise_levels_px: must be a non-empty list", 0), 0u)
      << levels.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(App, PlanStudyRejectsBadOptionsInOneLine) {
  const Result shard = run("plan study --trials 4 --shard 2/2 --out bad");
  EXPECT_EQ(shard.code, 2);
  EXPECT_EQ(shard.err.rfind("uvs plan study: --shard: must be I/K with 0 <= I < K (got 2/2)", 0), 0u) << shard.err;
  const Result form = run("plan study --trials 4 --shard half --out bad");
  EXPECT_EQ(form.code, 2);
  EXPECT_EQ(form.err.rfind("uvs plan study: --shard: must be I/K", 0), 0u) << form.err;
  const Result trials = run("plan study --trials 0 --out bad");
  EXPECT_EQ(trials.code, 2);
  EXPECT_EQ(trials.err.rfind("uvs plan study: --trials: must be in [1, 10000000] (got 0)", 0), 0u) << trials.err;
  const Result missing = run("study merge nowhere --out bad");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nowhere/study.json: missing"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

// The main job on a set-up where an obstacle the planner was not told about stands on the executed path:
// the controller converges, the truth sees the collision, the program says so and exits 1.
TEST_F(App, AnUnsafeExecutedPathExitsOneNamingTheObstacle) {
  write("real.yaml", "runs: {ideal: false}\n");
  ASSERT_EQ(run("plan real.yaml --out first -q").code, 0);
  // The camera centre a third of the way along the executed path (columns x, y, z of executed_real.csv).
  std::ifstream csv(dir_ / "first" / "executed_real.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(csv, l);) lines.push_back(l);
  ASSERT_GT(lines.size(), 10u);
  std::stringstream row(lines[lines.size() / 3]);
  std::string cell;
  std::vector<std::string> cells;
  while (std::getline(row, cell, ',')) cells.push_back(cell);
  write("hit.yaml", "runs: {ideal: false}\nunmodelled_obstacles: [{centre: [" + cells[2] + ", " + cells[3] + ", " + cells[4] +
                        "], radius: 0.03}]\n");
  const Result r = run("plan hit.yaml --out hit");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("UNSAFE: obstacle 2 safe sphere was entered by the camera"), std::string::npos) << r.err;
  const nlohmann::json s = nlohmann::json::parse(fileText(dir_ / "hit" / "summary.json"));
  EXPECT_FALSE(s["success"].get<bool>());
  EXPECT_FALSE(s["real"]["tracking"]["safe"].get<bool>());
  EXPECT_EQ(s["real"]["tracking"]["violations"][0]["kind"], "obstacle");
}

// uvs camera: a published fisheye calibration (TUM VI, kalibr pinhole + equidistant) described, and its
// --project agreeing with cv::fisheye to 1e-9 px; --lift back onto the rays; nan outside the domain; a bad
// line, a missing file and a model uvs does not have refused in one line, exit 2, nothing on stdout.
TEST_F(App, CameraDescribesAFileAndProjectsAsOpenCv) {
  write("camchain.yaml",
        "cam0:\n  camera_model: pinhole\n  intrinsics: [190.97847715128717, 190.9733070521226, 254.93170605935475, "
        "256.8974428996504]\n  distortion_model: equidistant\n  distortion_coeffs: [0.0034823894022493434, "
        "0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182]\n  resolution: [512, 512]\n"
        "cam1:\n  camera_model: fov\n  intrinsics: [0.9, 190, 190, 256, 256]\n  resolution: [512, 512]\n");
  const Result d = run("camera camchain.yaml");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("kannala-brandt, 512 x 512"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("k4     0.00020293673591811182"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("field of view"), std::string::npos) << d.out;
  std::vector<cv::Point3d> points;
  std::string input;
  for (int i = 0; i < 50; ++i) {
    const double t = 0.03 * i, a = 0.7 * i;  // up to 84 deg off the axis
    points.emplace_back(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
    std::ostringstream line;
    line.precision(17);
    line << points.back().x << ' ' << points.back().y << ' ' << points.back().z << '\n';
    input += line.str();
  }
  input += "0 0 -1\n";  // straight behind: outside
  const Result p = run("camera camchain.yaml --project", input);
  ASSERT_EQ(p.code, 0) << p.err;
  std::vector<cv::Point2d> image;
  cv::fisheye::projectPoints(points, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             cv::Matx33d(190.97847715128717, 0, 254.93170605935475, 0, 190.9733070521226,
                                         256.8974428996504, 0, 0, 1),
                             cv::Vec4d(0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
                                       0.00020293673591811182));
  std::istringstream out(p.out);
  std::string pixels;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double u = 0, v = 0;
    ASSERT_TRUE(out >> u >> v);
    EXPECT_NEAR(u, image[i].x, 1e-9);
    EXPECT_NEAR(v, image[i].y, 1e-9);
    std::ostringstream px;
    px.precision(17);
    px << u << ' ' << v << '\n';
    pixels += px.str();
  }
  std::string nan1, nan2;
  ASSERT_TRUE(out >> nan1 >> nan2);
  EXPECT_EQ(nan1 + nan2, "nannan");
  const Result l = run("camera camchain.yaml --lift", pixels);
  ASSERT_EQ(l.code, 0) << l.err;
  std::istringstream rays(l.out);
  for (const auto& X : points) {
    double x = 0, y = 0, z = 0;
    ASSERT_TRUE(rays >> x >> y >> z);
    EXPECT_NEAR(x, X.x, 1e-9);
    EXPECT_NEAR(y, X.y, 1e-9);
    EXPECT_NEAR(z, X.z, 1e-9);
  }
  const Result bad = run("camera camchain.yaml --project", "0.1 0.2 1\n0.1 0.2\n");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.out, "");
  EXPECT_EQ(bad.err, "uvs camera: stdin line 2: expected 3 numbers\n");
  const Result fov = run("camera camchain.yaml --camera cam1");
  EXPECT_EQ(fov.code, 2);
  EXPECT_NE(fov.err.find("camera_model: \"fov\" is not supported"), std::string::npos) << fov.err;
  const Result missing = run("camera nowhere.yaml");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nowhere.yaml: cannot open"), std::string::npos) << missing.err;
}

}  // namespace

namespace {

// The main job on two real photos (OpenCV's sample chessboard photos left01.jpg and left03.jpg and its
// calibration of that camera, tests/data/opencv-stereo) with an obstacle between the two views: planned and
// certified, and the run folder a robot program reads. Checked from the files alone: the reference's first
// and last rows show the pixels detected in the two photos (within 1 px: the model image of the
// reconstruction), its camera centres keep clear of the obstacle, and the figures exist.
const std::string kPhotos = std::string(UVS_TEST_DATA) + "/opencv-stereo/";

std::vector<std::vector<double>> csvRows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::stringstream in(text);
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_F(App, PlanFromTwoRealPhotosAroundAnObstacleWritesTheReference) {
  const std::string args = "plan photos --now " + kPhotos + "left01.jpg --goal " + kPhotos + "left03.jpg --calibration " +
                           kPhotos + "left_intrinsics.yml --target chessboard:9x6:0.025 --pixel-sigma 0.4 " +
                           "--obstacle=-0.005,0.044,0.068,0.025 --out run";
  const Result r = run(args);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("54 features matched"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("planned and certified"), std::string::npos) << r.out;
  for (const char* f : {"decision.json", "reference.csv", "tracks_now.png", "tracks_goal.png", "path.png"})
    EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << f;
  const auto decision = nlohmann::json::parse(slurp(dir_ / "run" / "decision.json"));
  EXPECT_EQ(decision["decision"], "planned");
  const auto rows = csvRows(slurp(dir_ / "run" / "reference.csv"));
  ASSERT_GT(rows.size(), 100u);
  ASSERT_EQ(rows.front().size(), 7u + 2 * 54);
  // The detections, independently: OpenCV's detector on the two photos (the same corners, in the same order
  // up to the board's 180-deg turn, which the nearest of the two orders resolves).
  const auto corners = [&](const std::string& name) {
    std::vector<cv::Point2f> c;
    const cv::Mat I = cv::imread(kPhotos + name, cv::IMREAD_GRAYSCALE);
    EXPECT_TRUE(cv::findChessboardCorners(I, cv::Size(9, 6), c));
    cv::cornerSubPix(I, c, cv::Size(11, 11), cv::Size(-1, -1), cv::TermCriteria(3, 100, 1e-3));
    return c;
  };
  const auto worstAgainst = [](const std::vector<double>& row, std::vector<cv::Point2f> c) {
    double as_is = 0, turned = 0;
    for (std::size_t i = 0; i < 54; ++i) {
      const double u = row[7 + 2 * i], v = row[8 + 2 * i];
      as_is = std::max(as_is, std::hypot(u - c[i].x, v - c[i].y));
      turned = std::max(turned, std::hypot(u - c[53 - i].x, v - c[53 - i].y));
    }
    return std::min(as_is, turned);
  };
  EXPECT_LT(worstAgainst(rows.front(), corners("left01.jpg")), 1.0);
  EXPECT_LT(worstAgainst(rows.back(), corners("left03.jpg")), 1.0);
  EXPECT_DOUBLE_EQ(rows.front()[0], 0.0);
  EXPECT_DOUBLE_EQ(rows.back()[0], 10.0);
  double clearance = 1e9;
  for (const auto& row : rows)
    clearance = std::min(clearance, std::hypot(row[1] + 0.005, row[2] - 0.044, row[3] - 0.068) - 0.025);
  EXPECT_GT(clearance, 0.0);
  // The reference ends at the estimated goal camera.
  const double ex = decision["estimate"]["centre_m"][0], ey = decision["estimate"]["centre_m"][1],
               ez = decision["estimate"]["centre_m"][2];
  EXPECT_NEAR(rows.back()[1], ex, 1e-6);
  EXPECT_NEAR(rows.back()[2], ey, 1e-6);
  EXPECT_NEAR(rows.back()[3], ez, 1e-6);
  // The folder says what it holds, and the same command run again replaces it (a folder of other files is refused).
  const auto summary = nlohmann::json::parse(slurp(dir_ / "run" / "summary.json"));
  EXPECT_EQ(summary["decision"], "planned");
  EXPECT_EQ(summary["files"].size(), 6u);
  const Result again = run(args);
  EXPECT_EQ(again.code, 0) << again.err;
  // The scale from the robot's measured motion instead of the board's size: given the distance the board's
  // scale gives, the goal camera is where the board put it (the direction from the free points' estimate).
  const double baseline = std::sqrt(ex * ex + ey * ey + ez * ez);
  char measured[64];
  std::snprintf(measured, sizeof measured, " --baseline %.6f:0.01", baseline);
  const Result moved = run(args + "-motion" + measured);
  ASSERT_EQ(moved.code, 0) << moved.err;
  const auto by_motion = nlohmann::json::parse(slurp(dir_ / "run-motion" / "decision.json"));
  EXPECT_EQ(by_motion["inputs"]["scale"]["source"], "robot motion");
  const auto& c = by_motion["estimate"]["centre_m"];
  EXPECT_NEAR(std::sqrt(std::pow(double(c[0]), 2) + std::pow(double(c[1]), 2) + std::pow(double(c[2]), 2)), baseline, 1e-6);
  EXPECT_LT(std::hypot(double(c[0]) - ex, double(c[1]) - ey, double(c[2]) - ez), 0.003);
  for (const char* bad : {" --baseline=-0.1", " --baseline 0.1:1.5", " --baseline 0.1:x"}) {
    const Result r2 = run(args + "-bad" + bad);
    EXPECT_EQ(r2.code, 2) << bad;
    EXPECT_NE(r2.err.find("--baseline"), std::string::npos) << r2.err;
    EXPECT_FALSE(fs::exists(dir_ / "run-bad"));
  }
  fs::create_directories(dir_ / "mine");
  std::ofstream(dir_ / "mine" / "notes.txt") << "a user's file\n";
  const Result refused = run(args.substr(0, args.size() - 3) + "mine");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("refusing to overwrite"), std::string::npos) << refused.err;
  EXPECT_TRUE(fs::exists(dir_ / "mine" / "notes.txt"));
}

TEST_F(App, PlanFromPhotosDeclinesOrRefusesWithOneLine) {
  const std::string cal = " --calibration " + kPhotos + "left_intrinsics.yml";
  // left02.jpg fits its own calibration at 1.18 px RMS: at 0.5 px no pose explains the two photos.
  Result r = run("plan photos --now " + kPhotos + "left01.jpg --goal " + kPhotos + "left02.jpg" + cal +
                 " --target chessboard:9x6:0.025 --pixel-sigma 0.5 --out run");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("declined before moving: the images fit no relative pose at the stated noise"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "run" / "decision.json"));
  EXPECT_FALSE(fs::exists(dir_ / "run" / "reference.csv"));  // nothing for a robot to follow
  fs::remove_all(dir_ / "run");
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"--now nowhere.jpg --goal " + kPhotos + "left03.jpg" + cal + " --target chessboard:9x6:0.025",
       "nowhere.jpg: cannot be read as an image"},
      {"--now " + kPhotos + "left01.jpg --goal " + kPhotos + "left03.jpg" + cal + " --target chessboard:9x6",
       "--target \"chessboard:9x6\": three or four fields"},
      {"--now " + kPhotos + "left01.jpg --goal " + kPhotos + "left03.jpg" + cal + " --target chessboard:7x7:0.025",
       "left01.jpg: no 7 x 7 chessboard seen whole in the image"},
      {"--now " + kPhotos + "left01.jpg --goal " + kPhotos + "left03.jpg" + cal +
           " --target chessboard:9x6:0.025 --obstacle 1,2,3",
       "--obstacle \"1,2,3\": four numbers x,y,z,r"},
      {"--now " + kPhotos + "left01.jpg --goal " + kPhotos + "left03.jpg --calibration missing.yml --target chessboard:9x6:0.025",
       "missing.yml: cannot open the calibration file"},
  };
  for (const Case& c : cases) {
    const std::size_t before = entries();
    r = run("plan photos " + c.args + " --out run");
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("uvs plan photos: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(entries(), before) << c.args;
  }
}

// uvs replay on a real sequence: ViSP's cube (examples/images/replay_cube.yaml: 80 real frames of twelve
// white dots on a black square). Every dot found in every frame with its identity kept, checked
// independently: the twelve dots lie on one face, so each frame's dots are the first frame's mapped by one
// homography (OpenCV's least-squares fit) within 0.5 px RMS (a swapped or lost identity misses by pixels);
// and each tracked centre is within 0.5 px (the median) of the centroid of its bright blob as OpenCV's
// connected components find it at a threshold halfway between the dot and the square.
TEST_F(App, ReplayOfViSPsRealCubeSequenceKeepsEveryDotsIdentity) {
  const std::string frames = "/usr/share/visp-images-data/ViSP-images/cube/image.0000.pgm";
  ASSERT_TRUE(fs::exists(frames)) << "install visp-images-data (scripts/install-deps.sh)";
  const Result r = run("replay '" + std::string(UVS_EXAMPLES) + "/images/replay_cube.yaml' --out rep -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "rep" / "summary.json"));
  EXPECT_EQ(s["frames_read"], 80);
  EXPECT_EQ(s["complete"], true);
  const auto rows = csvRows(slurp(dir_ / "rep" / "features.csv"));
  ASSERT_EQ(rows.size(), 80u);
  std::vector<cv::Point2d> first;
  for (int i = 0; i < 12; ++i) first.emplace_back(rows[0][1 + 2 * i], rows[0][2 + 2 * i]);
  double worst_rms = 0;
  std::vector<double> offsets;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    std::vector<cv::Point2d> here;
    for (int i = 0; i < 12; ++i) here.emplace_back(rows[k][1 + 2 * i], rows[k][2 + 2 * i]);
    const cv::Mat H = cv::findHomography(first, here, 0);
    std::vector<cv::Point2d> mapped;
    cv::perspectiveTransform(first, mapped, H);
    double sum = 0;
    for (int i = 0; i < 12; ++i) sum += std::pow(cv::norm(mapped[i] - here[i]), 2);
    worst_rms = std::max(worst_rms, std::sqrt(sum / 12));
    if (k % 10 != 0) continue;
    char name[128];
    std::snprintf(name, sizeof name, "/usr/share/visp-images-data/ViSP-images/cube/image.%04zu.pgm", k);
    const cv::Mat I = cv::imread(name, cv::IMREAD_GRAYSCALE);
    cv::Mat bright, labels, stats, centroids;
    cv::threshold(I, bright, 128, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponentsWithStats(bright, labels, stats, centroids);
    for (const auto& p : here) {
      const int label = labels.at<int>(static_cast<int>(std::lround(p.y)), static_cast<int>(std::lround(p.x)));
      if (label <= 0 || label >= n || stats.at<int>(label, cv::CC_STAT_AREA) > 400) continue;
      offsets.push_back(std::hypot(centroids.at<double>(label, 0) - p.x, centroids.at<double>(label, 1) - p.y));
    }
  }
  EXPECT_LT(worst_rms, 0.5);
  ASSERT_GT(offsets.size(), 80u);  // most dots' blobs found by the independent threshold
  std::sort(offsets.begin(), offsets.end());
  EXPECT_LT(offsets[offsets.size() / 2], 0.5);
  std::printf("cube: homography RMS worst %.3f px; blob centroid offset median %.3f px, 90th %.3f px (%zu)\n", worst_rms,
              offsets[offsets.size() / 2], offsets[offsets.size() * 9 / 10], offsets.size());
}
