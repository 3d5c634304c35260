// Closed loops of uvs ibvs: the default converges, the perspective baseline
// loses its points, noise and seeds are reproducible, every interaction mode
// converges, the run folder holds what it promises.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "experiments/common/Imaging.h"
#include "experiments/ibvs/IbvsReport.h"
#include "experiments/ibvs/IbvsRun.h"

namespace {

using uvs::experiments::IbvsOutcome;
using uvs::experiments::IbvsScenario;
using uvs::experiments::simulateIbvs;

TEST(IbvsSimulation, DefaultScenarioConvergesWhereAPerspectiveCameraCannotStart) {
  const IbvsScenario sc = IbvsScenario::defaults();
  const IbvsOutcome o = simulateIbvs(sc, sc.camera.make(), sc.seed);
  EXPECT_TRUE(o.converged) << o.failure;
  EXPECT_FALSE(o.features_lost);
  EXPECT_LT(o.final_image_error_px, sc.simulation.convergence_px);
  EXPECT_LT(o.final_translation_error_m, 1e-3);
  EXPECT_LT(o.final_rotation_error_deg, 0.1);
  EXPECT_EQ(o.min_rank, 6);
  // The initial rotation is large: the loop really travels.
  EXPECT_GT(o.samples.front().error_px, 100.0);

  const IbvsOutcome p = simulateIbvs(sc, sc.camera.make().withXi(0.0), sc.seed);
  EXPECT_FALSE(p.converged);
  EXPECT_TRUE(p.features_lost);
  EXPECT_EQ(p.lost_iteration, 0);
  EXPECT_GE(p.lost_points.size(), sc.points.size() / 2);
}

TEST(IbvsSimulation, NoiseIsReproducibleFromTheSeed) {
  IbvsScenario sc = IbvsScenario::defaults();
  sc.noise.amplitude_px = 0.5;
  sc.simulation.convergence_px = 0.6;
  const auto a = simulateIbvs(sc, sc.camera.make(), 17);
  const auto b = simulateIbvs(sc, sc.camera.make(), 17);
  const auto c = simulateIbvs(sc, sc.camera.make(), 18);
  ASSERT_TRUE(a.converged) << a.failure;
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].velocity, b.samples[k].velocity);
    EXPECT_EQ(a.samples[k].error_px, b.samples[k].error_px);
  }
  EXPECT_NE(a.samples[1].velocity, c.samples[1].velocity);
  EXPECT_LT(a.final_image_error_px, 1.0);
}

TEST(IbvsSimulation, EveryInteractionModeAndModelConverges) {
  for (const uvs::servo::Interaction mode : {uvs::servo::Interaction::current, uvs::servo::Interaction::desired, uvs::servo::Interaction::mean}) {
    for (double xi : {0.0, 0.6, 1.0, 1.4}) {
      IbvsScenario sc = IbvsScenario::defaults();
      sc.control.interaction = mode;
      sc.camera.xi = xi;
      sc.initial.angle_deg = 25.0;  // a start every model sees
      sc.initial.position = {0.05, -0.03, -0.6};
      ASSERT_NO_THROW(sc.checkGeometry("test"));
      const auto o = simulateIbvs(sc, sc.camera.make(), 1);
      EXPECT_TRUE(o.converged) << int(mode) << " xi " << xi << ": " << o.failure;
      EXPECT_LT(o.final_translation_error_m, 1e-3) << int(mode) << " xi " << xi;
    }
  }
}

TEST(IbvsSimulation, IterationBudgetExhaustedIsAFailure) {
  IbvsScenario sc = IbvsScenario::defaults();
  sc.simulation.max_iterations = 5;
  const auto o = simulateIbvs(sc, sc.camera.make(), 1);
  EXPECT_FALSE(o.converged);
  EXPECT_FALSE(o.features_lost);
  EXPECT_EQ(o.iterations, 5);
  EXPECT_NE(o.failure.find("no convergence"), std::string::npos);
}

TEST(IbvsReport, RunFolderHoldsSummaryLogScenarioAndFigures) {
  const IbvsScenario sc = IbvsScenario::defaults();
  const auto o = simulateIbvs(sc, sc.camera.make(), sc.seed);
  const auto p = simulateIbvs(sc, sc.camera.make().withXi(0.0), sc.seed);
  const auto dir = std::filesystem::temp_directory_path() / ("uvs-test-ibvs-run-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  uvs::experiments::writeIbvsRunFolder(dir, sc, o, &p);
  for (const char* f : {"summary.json", "log.csv", "scenario.json", "image_trajectories.png", "error.png", "velocity.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const char* key : {"converged", "iterations", "final_image_error_px", "final_translation_error_m",
                          "final_rotation_error_deg", "features_lost", "time_per_iteration_us", "seed"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["converged"], true);
  EXPECT_EQ(s["iterations"], o.iterations);
  EXPECT_EQ(s["perspective_baseline"]["features_lost"], true);
  std::ifstream csv(dir / "log.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("iteration,t,x,y,z,tux,tuy,tuz,vx,vy,vz,wx,wy,wz,error_px,u1,v1", 0), 0u);
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, o.samples.size());
  std::filesystem::remove_all(dir);
}

// Teaching by averaging: the taught image's scatter over noise seeds falls as 1/sqrt(frames) (x1/4 for 16).
TEST(SimulatedImaging, ATaughtImageAveragesItsFramesNoise) {
  const IbvsScenario sc = IbvsScenario::defaults();
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(sc.points.size()));
  for (std::size_t i = 0; i < sc.points.size(); ++i) points.col(static_cast<Eigen::Index>(i)) = sc.points[i];
  const vpHomogeneousMatrix cdMw = sc.desired.wMc().inverse();
  auto scatter = [&](int frames) {
    uvs::experiments::MeasurementConfig config;
    config.source = uvs::experiments::MeasurementConfig::Source::images;
    config.sensor.noise_sigma = 8.0;
    config.dot_radius_m = 0.008;  // big enough that the noise, not the pixel phase, moves the centroid
    config.teach_frames = frames;
    std::vector<Eigen::Matrix2Xd> taught;
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      uvs::experiments::SimulatedImaging im(config, sc.camera.makeReal(), points, {cdMw}, Eigen::Vector3d(sc.desired.position),
                                    [&] { return cdMw; }, seed, Eigen::Matrix2Xd(), {}, {});
      Eigen::Matrix2Xd ideal;
      std::string problem;
      EXPECT_TRUE(im.detectAt(cdMw, ideal, problem)) << problem;
      taught.push_back(ideal);
    }
    Eigen::Matrix2Xd mean = Eigen::Matrix2Xd::Zero(2, points.cols());
    for (const auto& t : taught) mean += t / double(taught.size());
    double ss = 0;
    for (const auto& t : taught) ss += (t - mean).squaredNorm();
    return std::sqrt(ss / double(taught.size() - 1) / double(2 * points.cols()));
  };
  const double one = scatter(1), sixteen = scatter(16);
  EXPECT_GT(one, 0.01);  // the noise moves a single frame's centroids
  EXPECT_LT(sixteen, 0.45 * one) << one << " " << sixteen;
}

}  // namespace
