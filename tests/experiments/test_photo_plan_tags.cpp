// `uvs plan photos` with an AprilTag board (PhotoPlan.h): two views of four 36h11 tags rendered by uvs's
// ray tracer, written as PNG files with an OpenCV calibration file and the board's layout file, planned from
// the files alone; the estimate against the poses the views were rendered from, and bad layout files refused
// naming the key. (Detection of real AprilTags: tests/imaging/test_real_photos.cpp, ViSP's photo.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>

#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <visp3/core/vpImageConvert.h>

#include "experiments/common/Imaging.h"
#include "experiments/plan/PhotoPlan.h"
#include "uvs/camera/PinholeCamera.h"
#include "uvs/common/Error.h"
#include "uvs/imaging/Renderer.h"

namespace {

namespace fs = std::filesystem;
using namespace uvs;

struct TagPhotos : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("uvs-test-tag-photos-" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { if (!std::getenv("UVS_KEEP")) fs::remove_all(dir); }
  void write(const fs::path& name, const std::string& text) const { std::ofstream(dir / name) << text; }
};

vpHomogeneousMatrix cameraAt(const Eigen::Vector3d& centre, const Eigen::Matrix3d& wRc) {
  vpHomogeneousMatrix wMc;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) wMc[r][c] = wRc(r, c);
    wMc[r][3] = centre(r);
  }
  return wMc;
}

TEST_F(TagPhotos, AnAprilTagBoardIsPlannedFromTwoPhotoFilesAndTheEstimateIsTheRenderedPose) {
  const camera::PinholeCamera cam(600, 600, 320, 240, 640, 480);
  // The board (the world frame): four tags of 5 cm, ids 3, 7, 12, 20, their centres 6 cm apart.
  const int ids[4] = {3, 7, 12, 20};
  const double cx[4] = {-0.03, 0.03, -0.03, 0.03}, cy[4] = {-0.03, -0.03, 0.03, 0.03};
  imaging::Scene scene;
  scene.background = 0.6;
  std::string layout = "family: 36h11\ntags:\n";
  for (int k = 0; k < 4; ++k) {
    Eigen::Matrix3Xd corners(3, 4);
    const double s = 0.05, sx[4] = {-0.5, 0.5, 0.5, -0.5}, sy[4] = {-0.5, -0.5, 0.5, 0.5};
    for (int c = 0; c < 4; ++c) corners.col(c) = Eigen::Vector3d(cx[k] + sx[c] * s, cy[k] + sy[c] * s, 0.0);
    scene.planes.push_back(experiments::aprilTagPlane(corners, ids[k]));
    layout += "  - {id: " + std::to_string(ids[k]) + ", size: 0.05, centre: [" + std::to_string(cx[k]) + ", " +
              std::to_string(cy[k]) + "]}\n";
  }
  write("board.yaml", layout);
  // The current camera 0.45 m in front of the board, the goal one 0.3 m away, turned 25 deg about y.
  const vpHomogeneousMatrix wMc0 = cameraAt({0.01, -0.01, -0.45}, Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d wRc1 = Eigen::AngleAxisd(-25.0 * EIGEN_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const vpHomogeneousMatrix wMc1 = cameraAt(Eigen::Vector3d(0.0, 0.0, 0.0) - 0.3 * wRc1.col(2), wRc1);
  imaging::Renderer renderer(cam, imaging::SensorModel::typical());
  for (const auto& [name, wMc] : {std::pair{"now.png", wMc0}, std::pair{"goal.png", wMc1}}) {
    vpImage<unsigned char> I;
    renderer.render(scene, wMc.inverse(), 7, I);
    cv::Mat M;
    vpImageConvert::convert(I, M);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), M));
  }
  write("camera.yml",
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
        "   dt: d\n   data: [ 600., 0., 320., 0., 600., 240., 0., 0., 1. ]\ndistortion_coefficients: !!opencv-matrix\n"
        "   rows: 5\n   cols: 1\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n");
  experiments::PhotoPlanSetup setup;
  setup.now_image = dir / "now.png";
  setup.goal_image = dir / "goal.png";
  setup.calibration = dir / "camera.yml";
  setup.target = "apriltag:" + (dir / "board.yaml").string();
  setup.pixel_sigma_px = 0.3;
  const experiments::PhotoPlanOutcome o = experiments::planFromPhotos(setup);
  EXPECT_EQ(o.features.ids.size(), 16u);  // every corner of every tag, matched by id
  ASSERT_TRUE(o.decision.estimated()) << o.decision.status.message;
  EXPECT_TRUE(o.decision.planned()) << o.decision.status.message;
  // The truth: the goal camera's pose in the current camera's frame.
  const vpHomogeneousMatrix c0Mc1 = wMc0.inverse() * wMc1;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = c0Mc1[r][c];
    t(r) = c0Mc1[r][3];
  }
  const double rot_deg = Eigen::AngleAxisd(o.decision.estimate.pose.R.transpose() * R).angle() * 180 / EIGEN_PI;
  EXPECT_LT(rot_deg, 0.5);
  std::printf("rotation error %.4f deg, translation error %.2f mm, %s\n", rot_deg, 1e3 * (o.decision.problem.d_goal - t).norm(), o.decision.status.message.c_str());
  EXPECT_LT((o.decision.problem.d_goal - t).norm(), 0.005);  // metres: the tags' size gives the scale
  fs::path out = dir / "run";
  experiments::writePhotoPlanFolder(out, setup, o);
  for (const char* f : {"decision.json", "reference.csv", "tracks_now.png", "tracks_goal.png", "path.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST_F(TagPhotos, ABadLayoutFileIsRefusedNamingTheKey) {
  const auto problem = [&](const std::string& text) {
    write("bad.yaml", text);
    try {
      experiments::parseTarget("apriltag:" + (dir / "bad.yaml").string());
    } catch (const common::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(problem("tags:\n  - {id: 1, size: 0.05, centre: [0, 0]}\n  - {id: 2, centre: [0.1, 0]}\n").find("tags[1].size: is missing"),
            std::string::npos);
  EXPECT_NE(problem("tags:\n  - {id: 1, size: 0.05, centre: [0, 0]}\n  - {id: 1, size: 0.05, centre: [0.1, 0]}\n")
                .find("tags[1].id: 1 is listed twice"), std::string::npos);
  EXPECT_NE(problem("tags:\n  - {id: 1, size: -1, centre: [0, 0]}\n  - {id: 2, size: 0.05, centre: [0.1, 0]}\n").find("tags[0].size"),
            std::string::npos);
  EXPECT_NE(problem("tags:\n  - {id: 1, size: 0.05, centre: [0, 0], colour: red}\n  - {id: 2, size: 0.05, centre: [0.1, 0]}\n")
                .find("colour"), std::string::npos);
  EXPECT_NE(problem("family: 25h9\ntags: []\n").find("family"), std::string::npos);
  EXPECT_NE(problem("tags:\n  - {id: 1, size: 0.05, centre: [0, 0]}\n").find("at least 2 tags"), std::string::npos);
  EXPECT_NE(problem("tags: 3\n").find("tags"), std::string::npos);
  EXPECT_NE(experiments::parseTarget("chessboard:9x6:0.025").board.columns, 0);
  EXPECT_THROW(experiments::parseTarget("apriltag:" + (dir / "missing.yaml").string()), common::InputError);
}

}  // namespace
