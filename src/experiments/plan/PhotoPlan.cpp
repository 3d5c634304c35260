#include "experiments/plan/PhotoPlan.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include <nlohmann/json.hpp>

#include <visp3/core/vpImageConvert.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

#include "experiments/common/Config.h"
#include "uvs/common/Error.h"
#include "uvs/io/CameraCalibrationFile.h"
#include "uvs/io/ScenarioReader.h"
#include "uvs/planning/PlannedTrajectory.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

namespace {

using common::InputError;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

imaging::TargetDetection detect(const vpImage<unsigned char>& I, const TargetSpec& t, const std::filesystem::path& file) {
  using Kind = TargetSpec::Kind;
  const auto d = t.kind == Kind::chessboard ? imaging::detectChessboard(I, t.board)
                 : t.kind == Kind::dots     ? imaging::detectDotGrid(I, t.dots)
                                            : imaging::detectAprilTags(I, t.tags);
  if (!d.ok()) throw InputError(file.string() + ": " + d.status().message);
  return *d;
}

nlohmann::json vec(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v(i));
  return j;
}

nlohmann::json decisionJson(const PhotoPlanSetup& s, const PhotoPlanOutcome& o) {
  const planning::TwoViewPlan& p = o.decision;
  nlohmann::json j;
  j["decision"] = p.planned() ? "planned" : p.declined() ? "declined" : p.estimated() ? "infeasible" : "not estimated";
  j["status"] = {{"code", common::toString(p.status.code)}, {"message", p.status.message}};
  j["inputs"] = {{"now", s.now_image.string()},     {"goal", s.goal_image.string()},
                 {"calibration", s.calibration.string()}, {"camera_model", o.camera->model()},
                 {"target", s.target},              {"pixel_sigma_px", s.pixel_sigma_px}};
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& ob : s.obstacles) obstacles.push_back({{"centre_m", vec(ob.centre)}, {"radius_m", ob.radius}});
  j["inputs"]["obstacles"] = obstacles;
  if (s.baseline_m)
    j["inputs"]["scale"] = {{"source", "robot motion"}, {"baseline_m", *s.baseline_m}, {"relative_error", s.baseline_relative_error}};
  else
    j["inputs"]["scale"] = {{"source", "target size"}};
  j["features"] = {{"matched", o.features.ids.size()}, {"ids", o.features.ids}};
  j["timing_ms"] = {{"detect_and_match", o.detect_ms}, {"estimate_and_plan", o.plan_ms}};
  const planning::TwoViewEstimate& e = p.estimate;
  if (!e.ok()) return j;
  const auto& ba = e.bundle;
  j["estimate"] = {
      {"frames", "the goal camera in the current camera's frame (ViSP's cMc*: R = c R c*, centre d)"},
      {"rotation_theta_u_deg", vec(thetaU(e.pose.R) * kDegPerRad)},
      {"centre_m", vec(e.pose.d * e.scale)},
      {"scale_m_per_unit", e.scale},
      {"rotation_sigma_deg", ba.rotationSigma() * kDegPerRad},
      {"direction_sigma_deg", ba.directionSigma() * kDegPerRad},
      {"uncertainty", p.uncertainty},
      {"planar", e.planar},
      {"other_minima_kept", e.rival_minima.size()},
      {"removed", e.removed}};
  if (p.planned() || p.declined()) {
    j["plan"] = {{"degrees", {{"sigma", p.plan.path.sigma()}, {"tau", p.plan.path.tau()}}},
                 {"re_plans", p.replans},
                 {"hypotheses_checked", p.hypotheses.size()},
                 {"worst_clearance_m", std::isfinite(p.certificate.clearance) ? nlohmann::json(p.certificate.clearance * p.metres_per_unit) : nlohmann::json()},
                 {"duration_s", s.duration_s}};
  }
  return j;
}

// The planned reference a robot program reads: t, the camera centre (m) and orientation (theta-u, rad) in
// the current camera's frame, then u, v of every matched feature (ids in the header).
std::string referenceCsv(const PhotoPlanSetup& s, const PhotoPlanOutcome& o, std::vector<Eigen::Matrix2Xd>& tracks) {
  const planning::TwoViewPlan& p = o.decision;
  std::ostringstream out;
  out << std::setprecision(10) << "t_s,x_m,y_m,z_m,theta_u_x,theta_u_y,theta_u_z";
  for (int id : o.features.ids) out << ",u_" << id << ",v_" << id;
  out << "\n";
  const int steps = 200;
  const Eigen::Index n = p.problem.points.cols();
  for (int k = 0; k <= steps; ++k) {
    const double t = s.duration_s * k / steps;
    double w, w_dot;
    planning::quinticTimeLaw(t, s.duration_s, w, w_dot);
    const Eigen::Vector3d c = p.plan.path.d(w) * p.metres_per_unit, tu = thetaU(p.plan.path.R(w));
    out << t << "," << c.x() << "," << c.y() << "," << c.z() << "," << tu.x() << "," << tu.y() << "," << tu.z();
    Eigen::Matrix2Xd px(2, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector2d q;
      if (!planning::plannedPixel(p.problem, p.plan.path, static_cast<int>(i), w, q))
        q.setConstant(std::numeric_limits<double>::quiet_NaN());
      px.col(i) = q;
      out << "," << q.x() << "," << q.y();
    }
    tracks.push_back(px);
    out << "\n";
  }
  return out.str();
}

cv::Mat colourOf(const vpImage<unsigned char>& I) {
  cv::Mat grey, c;
  vpImageConvert::convert(I, grey, false);
  cv::cvtColor(grey, c, cv::COLOR_GRAY2BGR);
  return c;
}

cv::Point2d pt(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

// A photo with the features detected in it (filled, green), those of the other view (hollow, red) and the
// planned tracks between them (yellow).
void drawTracks(const std::filesystem::path& file, const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& here,
                const Eigen::Matrix2Xd& there, const std::vector<Eigen::Matrix2Xd>& tracks, const std::string& caption) {
  cv::Mat c = colourOf(I);
  for (std::size_t k = 1; k < tracks.size(); ++k)
    for (Eigen::Index i = 0; i < tracks[k].cols(); ++i)
      if (tracks[k].col(i).allFinite() && tracks[k - 1].col(i).allFinite())
        cv::line(c, pt(tracks[k - 1].col(i)), pt(tracks[k].col(i)), cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
  for (Eigen::Index i = 0; i < there.cols(); ++i) cv::circle(c, pt(there.col(i)), 4, cv::Scalar(40, 40, 230), 1, cv::LINE_AA);
  for (Eigen::Index i = 0; i < here.cols(); ++i) cv::circle(c, pt(here.col(i)), 3, cv::Scalar(40, 200, 40), -1, cv::LINE_AA);
  cv::putText(c, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  cv::putText(c, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::imwrite(file.string(), c);
}

// The camera path from above (x right, z up the page) and from the side (z right, y down), the obstacles'
// safe spheres, the target's points, start (green) and goal (red).
void drawPath(const std::filesystem::path& file, const PhotoPlanSetup& s, const PhotoPlanOutcome& o,
              const std::string& caption) {
  const planning::TwoViewPlan& p = o.decision;
  std::vector<Eigen::Vector3d> path;
  for (int k = 0; k <= 100; ++k) path.push_back(p.plan.path.d(k / 100.0) * p.metres_per_unit);
  const Eigen::Matrix3Xd points = p.problem.points * p.metres_per_unit;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  const auto grow = [&](const Eigen::Vector3d& x, double r) {
    lo = lo.cwiseMin(x - Eigen::Vector3d::Constant(r));
    hi = hi.cwiseMax(x + Eigen::Vector3d::Constant(r));
  };
  for (const auto& x : path) grow(x, 0);
  for (Eigen::Index i = 0; i < points.cols(); ++i) grow(points.col(i), 0);
  for (const auto& ob : s.obstacles) grow(ob.centre, ob.radius);
  const int size = 420, pad = 30;
  cv::Mat c(size, 2 * size, CV_8UC3, cv::Scalar(255, 255, 255));
  const double span = std::max((hi - lo).maxCoeff(), 1e-6), scale = (size - 2 * pad) / span;
  // View 0: (x, z) from above; view 1: (z, y) from the side.
  const auto at = [&](int view, const Eigen::Vector3d& x) {
    const double a = view == 0 ? x.x() - lo.x() : x.z() - lo.z(), b = view == 0 ? hi.z() - x.z() : x.y() - lo.y();
    return cv::Point2d(view * size + pad + a * scale, pad + b * scale);
  };
  for (int view = 0; view < 2; ++view) {
    for (const auto& ob : s.obstacles) cv::circle(c, at(view, ob.centre), static_cast<int>(ob.radius * scale), cv::Scalar(180, 180, 250), -1, cv::LINE_AA);
    for (Eigen::Index i = 0; i < points.cols(); ++i) cv::circle(c, at(view, points.col(i)), 2, cv::Scalar(90, 90, 90), -1);
    for (std::size_t k = 1; k < path.size(); ++k) cv::line(c, at(view, path[k - 1]), at(view, path[k]), cv::Scalar(200, 90, 0), 2, cv::LINE_AA);
    cv::circle(c, at(view, path.front()), 5, cv::Scalar(40, 200, 40), -1, cv::LINE_AA);
    cv::circle(c, at(view, path.back()), 5, cv::Scalar(40, 40, 230), -1, cv::LINE_AA);
    cv::putText(c, view == 0 ? "from above: x right, z up (m)" : "from the side: z right, y down (m)", cv::Point(view * size + 8, 18),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  }
  cv::line(c, cv::Point(size, 0), cv::Point(size, size), cv::Scalar(200, 200, 200), 1);
  std::ostringstream bar;
  bar << caption << "; " << std::setprecision(2) << span << " m across";
  cv::putText(c, bar.str(), cv::Point(8, size - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::imwrite(file.string(), c);
}

}  // namespace

imaging::AprilTagBoard readAprilTagBoard(const std::filesystem::path& file) {
  const nlohmann::json doc = io::loadDocument(file);
  io::ObjectReader root(doc, file.string());
  std::string family = "36h11";
  root.choice("family", family, {"36h11"});
  const nlohmann::json& list = root.raw("tags");
  if (!list.is_array()) root.fail("tags", "must be a list of {id, size, centre}");
  imaging::AprilTagBoard board;
  for (std::size_t k = 0; k < list.size(); ++k) {
    io::ObjectReader t(list[k], file.string(), "tags[" + std::to_string(k) + "]");
    imaging::AprilTagBoard::Tag tag;
    for (const char* key : {"id", "size", "centre"})
      if (!t.has(key)) t.fail(key, "is missing");
    t.integer("id", tag.id, 0, 586);
    t.number("size", tag.size_m, 0.0, 100.0, true);
    std::vector<double> c;
    t.numbers("centre", c, 2, -100.0, 100.0);
    tag.centre_m = Eigen::Vector2d(c[0], c[1]);
    t.finish();
    for (const auto& other : board.tags)
      if (other.id == tag.id) t.fail("id", std::to_string(tag.id) + " is listed twice");
    board.tags.push_back(tag);
  }
  root.finish();
  if (board.tags.size() < 2) root.fail("tags", "at least 2 tags (got " + std::to_string(board.tags.size()) + ")");
  return board;
}

TargetSpec parseTarget(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return InputError("--target \"" + text + "\": " + why +
                      " (chessboard:COLSxROWS:SQUARE_M, dots:COLSxROWS:SPACING_M[:light] or apriltag:LAYOUT.yaml)");
  };
  TargetSpec t;
  if (text.rfind("apriltag:", 0) == 0) {
    t.kind = TargetSpec::Kind::apriltag;
    if (text.size() == 9) throw bad("the layout file is missing");
    t.tags = readAprilTagBoard(text.substr(9));
    return t;
  }
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  if (parts.size() < 3 || parts.size() > 4) throw bad("three or four fields separated by ':'");
  if (parts[0] == "chessboard") t.kind = TargetSpec::Kind::chessboard;
  else if (parts[0] == "dots") t.kind = TargetSpec::Kind::dots;
  else throw bad("unknown kind \"" + parts[0] + "\"");
  const bool chessboard = t.kind == TargetSpec::Kind::chessboard;
  int cols = 0, rows = 0;
  char x = 0, extra = 0;
  if (std::sscanf(parts[1].c_str(), "%d%c%d%c", &cols, &x, &rows, &extra) != 3 || x != 'x') throw bad("grid size must be COLSxROWS");
  double size = 0;
  try {
    std::size_t used = 0;
    size = std::stod(parts[2], &used);
    if (used != parts[2].size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw bad("size must be a number (metres)");
  }
  if (parts.size() == 4 && (chessboard || parts[3] != "light")) throw bad("the fourth field is 'light', for dots only");
  t.board = {cols, rows, size};
  t.dots = {cols, rows, size, parts.size() == 4};
  try {
    if (chessboard) t.board.validate(); else t.dots.validate();
  } catch (const std::invalid_argument& e) {
    throw bad(e.what());
  }
  return t;
}

PhotoPlanOutcome planFromPhotos(const PhotoPlanSetup& s) {
  const TargetSpec target = parseTarget(s.target);
  if (!(s.pixel_sigma_px > 0) || !std::isfinite(s.pixel_sigma_px)) throw InputError("--pixel-sigma: must be positive");
  if (!(s.duration_s > 0) || !std::isfinite(s.duration_s)) throw InputError("--duration: must be positive");
  if (s.baseline_m) try {
      planning::ScaleSource::robotMotion(*s.baseline_m, s.baseline_relative_error).validate();
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--baseline: ") + e.what());
    }
  const std::shared_ptr<const camera::CentralCamera> cam = io::readCentralCamera(s.calibration, s.camera_entry);
  PhotoPlanOutcome o{camera::AnyCamera(cam)};
  const auto t0 = std::chrono::steady_clock::now();
  o.now = imaging::readGrayImage(s.now_image);
  o.goal = imaging::readGrayImage(s.goal_image);
  for (const auto& [I, f] : {std::pair{&o.now, &s.now_image}, std::pair{&o.goal, &s.goal_image}})
    if (static_cast<int>(I->getWidth()) != cam->width() || static_cast<int>(I->getHeight()) != cam->height())
      throw InputError(f->string() + ": the photo is " + std::to_string(I->getWidth()) + " x " +
                       std::to_string(I->getHeight()) + ", the calibration " + std::to_string(cam->width()) + " x " +
                       std::to_string(cam->height()));
  const auto a = detect(o.now, target, s.now_image), b = detect(o.goal, target, s.goal_image);
  // The goal's features numbered like the current view's (a grid's symmetry resolved by the views' poses;
  // tags carry their ids).
  common::Result<imaging::TargetDetection> b_like_a = b;
  if (target.kind != TargetSpec::Kind::apriltag) b_like_a = imaging::numberedLike(*cam, a, b);
  if (!b_like_a.ok()) throw InputError(s.goal_image.string() + ": " + b_like_a.status().message);
  const auto m = imaging::matchById(a, *b_like_a);
  if (!m.ok()) throw InputError(s.now_image.string() + ", " + s.goal_image.string() + ": " + m.status().message);
  o.features = *m;
  o.detect_ms = msSince(t0);
  planning::TwoViewPlannerOptions options;
  options.pixel_sigma_px = s.pixel_sigma_px;
  options.uncertainty.estimate_intrinsics = s.focal_sigma_rel > 0 || s.principal_sigma_px > 0;
  options.uncertainty.focal_sigma_rel = s.focal_sigma_rel;
  options.uncertainty.principal_sigma_px = s.principal_sigma_px;
  planning::TwoViewPlanConstraints constraints;
  constraints.obstacles = s.obstacles;
  constraints.image_margin_px = s.image_margin_px;
  const auto t1 = std::chrono::steady_clock::now();
  const planning::ScaleSource scale = s.baseline_m ? planning::ScaleSource::robotMotion(*s.baseline_m, s.baseline_relative_error)
                                                  : planning::ScaleSource::knownObject(o.features.target_points);
  o.decision = planning::planFromImages(*cam, o.features.first, o.features.second, scale, constraints, options);
  o.plan_ms = msSince(t1);
  return o;
}

void writePhotoPlanFolder(const std::filesystem::path& out, const PhotoPlanSetup& s, const PhotoPlanOutcome& o) {
  report::RunFolder folder(out);
  std::vector<Eigen::Matrix2Xd> tracks;
  // A reference only for a certified plan; a declined one's nominal path is drawn, marked so.
  if (o.decision.planned()) folder.writeText("reference.csv", referenceCsv(s, o, tracks));
  if (o.decision.planned() || o.decision.declined())
    drawPath(folder.path("path.png"), s, o, o.decision.planned() ? "certified" : "DECLINED: nominal path, not certified");
  const std::string verdict = o.decision.planned() ? "planned and certified" : o.decision.status.message;
  drawTracks(folder.path("tracks_now.png"), o.now, o.features.first, o.features.second, tracks, "current view: " + verdict.substr(0, 70));
  drawTracks(folder.path("tracks_goal.png"), o.goal, o.features.second, o.features.first, tracks, "goal view");
  const nlohmann::json decision = decisionJson(s, o);
  folder.writeJson("decision.json", decision);
  // What the run folder holds (and what marks it as uvs's, so that the same command may replace it).
  nlohmann::json files = nlohmann::json::array();
  for (const auto& entry : std::filesystem::directory_iterator(folder.path(""))) files.push_back(entry.path().filename().string());
  files.push_back("summary.json");
  std::sort(files.begin(), files.end());
  folder.writeJson("summary.json", {{"command", "uvs plan photos"}, {"decision", decision["decision"]}, {"files", files}});
  folder.commit();
}

}  // namespace uvs::experiments
