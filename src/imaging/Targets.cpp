#include "uvs/imaging/Targets.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "uvs/common/Error.h"

namespace uvs::imaging {

using common::Result;
using common::Status;
using common::StatusCode;

void ChessboardTarget::validate() const {
  if (columns < 3 || rows < 3)
    throw std::invalid_argument("ChessboardTarget.columns, rows: at least 3 inner corners a side (got " +
                                std::to_string(columns) + " x " + std::to_string(rows) + ")");
  if (!(square_m > 0) || !std::isfinite(square_m))
    throw std::invalid_argument("ChessboardTarget.square_m: must be positive and finite");
}

void DotGridTarget::validate() const {
  if (columns < 2 || rows < 2)
    throw std::invalid_argument("DotGridTarget.columns, rows: at least 2 dots a side (got " + std::to_string(columns) +
                                " x " + std::to_string(rows) + ")");
  if (!(spacing_m > 0) || !std::isfinite(spacing_m))
    throw std::invalid_argument("DotGridTarget.spacing_m: must be positive and finite");
}

vpImage<unsigned char> readGrayImage(const std::filesystem::path& file) {
  cv::Mat image;
  if (std::filesystem::is_regular_file(file)) image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw common::InputError(file.string() + ": cannot be read as an image");
  vpImage<unsigned char> I(static_cast<unsigned>(image.rows), static_cast<unsigned>(image.cols));
  for (int r = 0; r < image.rows; ++r)
    std::copy(image.ptr<unsigned char>(r), image.ptr<unsigned char>(r) + image.cols, I[static_cast<unsigned>(r)]);
  return I;
}

namespace {

// The grid's features (OpenCV's order: row by row) numbered as Targets.h states: the first row pointing to
// the image's right (else the grid turned by 180 deg, and for a square grid also by ±90 deg, whichever puts
// the first row most to the right and the first column down).
TargetDetection numbered(const std::vector<cv::Point2f>& found, int columns, int rows, double spacing) {
  const auto at = [&](int r, int c) {
    const cv::Point2f p = found[static_cast<std::size_t>(r * columns + c)];
    return Eigen::Vector2d(p.x, p.y);
  };
  // Candidates: the map from (row, column) of the numbering to (row, column) of OpenCV's order.
  struct Turn {
    int quarter;  // 0: as found, 2: 180 deg, 1 and 3 (square grids): ±90 deg
  };
  std::vector<Turn> turns = {{0}, {2}};
  if (columns == rows) turns = {{0}, {1}, {2}, {3}};
  const auto source = [&](int quarter, int r, int c) {
    switch (quarter) {
      case 0: return std::pair{r, c};
      case 2: return std::pair{rows - 1 - r, columns - 1 - c};
      case 1: return std::pair{columns - 1 - c, r};
      default: return std::pair{c, rows - 1 - r};
    }
  };
  // The grid's axes as the means of its first and last columns and rows (a turn by 180 deg negates them
  // exactly, whatever the perspective).
  const auto axes = [&](int quarter, Eigen::Vector2d& row_axis, Eigen::Vector2d& column_axis) {
    row_axis.setZero();
    column_axis.setZero();
    for (int r = 0; r < rows; ++r) {
      const auto [a0, b0] = source(quarter, r, 0);
      const auto [a1, b1] = source(quarter, r, columns - 1);
      row_axis += at(a1, b1) - at(a0, b0);
    }
    for (int c = 0; c < columns; ++c) {
      const auto [a0, b0] = source(quarter, 0, c);
      const auto [a1, b1] = source(quarter, rows - 1, c);
      column_axis += at(a1, b1) - at(a0, b0);
    }
  };
  int best = 0;
  double best_score = -1e300;
  for (const Turn& t : turns) {
    Eigen::Vector2d row, col;
    axes(t.quarter, row, col);
    const double score = row.normalized().x() + 1e-6 * col.normalized().y();
    if (score > best_score) best_score = score, best = t.quarter;
  }
  TargetDetection d;
  d.columns = columns;
  d.rows = rows;
  d.spacing = spacing;
  const int n = columns * rows;
  d.pixels.resize(2, n);
  d.target_points.resize(3, n);
  d.ids.resize(static_cast<std::size_t>(n));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      const int id = r * columns + c;
      const auto [sr, sc] = source(best, r, c);
      d.pixels.col(id) = at(sr, sc);
      d.target_points.col(id) = Eigen::Vector3d(c * spacing, r * spacing, 0.0);
      d.ids[static_cast<std::size_t>(id)] = id;
    }
  return d;
}

Status checkGray(const vpImage<unsigned char>& gray) {
  if (gray.getWidth() == 0 || gray.getHeight() == 0) return Status::failure(StatusCode::invalid_input, "the image is empty");
  return Status::success();
}

// The image's pixels as an OpenCV matrix (no copy; read only).
cv::Mat view(const vpImage<unsigned char>& I) {
  return cv::Mat(static_cast<int>(I.getHeight()), static_cast<int>(I.getWidth()), CV_8UC1,
                 const_cast<unsigned char*>(I.bitmap));
}

}  // namespace

Result<TargetDetection> detectChessboard(const vpImage<unsigned char>& I, const ChessboardTarget& target) {
  target.validate();
  if (Status s = checkGray(I); !s) return s;
  const cv::Mat gray = view(I);
  const cv::Size pattern(target.columns, target.rows);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(gray, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK))
    return Status::failure(StatusCode::not_found, "no " + std::to_string(target.columns) + " x " +
                                                      std::to_string(target.rows) + " chessboard seen whole in the image");
  cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-3));
  return numbered(corners, target.columns, target.rows, target.square_m);
}

Result<TargetDetection> detectDotGrid(const vpImage<unsigned char>& I, const DotGridTarget& target) {
  target.validate();
  if (Status s = checkGray(I); !s) return s;
  const cv::Mat gray = view(I);
  cv::Mat image = gray;
  if (target.light_dots) cv::bitwise_not(gray, image);  // the blob detector looks for dark dots
  std::vector<cv::Point2f> centres;
  if (!cv::findCirclesGrid(image, cv::Size(target.columns, target.rows), centres, cv::CALIB_CB_SYMMETRIC_GRID))
    return Status::failure(StatusCode::not_found, "no " + std::to_string(target.columns) + " x " +
                                                      std::to_string(target.rows) + " dot grid seen whole in the image");
  return numbered(centres, target.columns, target.rows, target.spacing_m);
}

TargetDetection TargetDetection::turned(int quarter) const {
  if (quarter == 0) return *this;
  if (!(quarter == 2 || ((quarter == 1 || quarter == 3) && columns == rows)) || columns < 1 || rows < 1)
    throw std::invalid_argument("TargetDetection::turned: quarter " + std::to_string(quarter) + " of a " +
                                std::to_string(columns) + " x " + std::to_string(rows) + " grid");
  // Feature (r, c) of the turned numbering is the one numbered (r', c') here.
  TargetDetection t = *this;
  std::map<int, Eigen::Index> column_of;
  for (std::size_t k = 0; k < ids.size(); ++k) column_of[ids[k]] = static_cast<Eigen::Index>(k);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const int r = ids[k] / columns, c = ids[k] % columns;
    int rs = r, cs = c;
    if (quarter == 2) rs = rows - 1 - r, cs = columns - 1 - c;
    if (quarter == 1) rs = columns - 1 - c, cs = r;
    if (quarter == 3) rs = c, cs = rows - 1 - r;
    const auto it = column_of.find(rs * columns + cs);
    if (it == column_of.end()) throw std::invalid_argument("TargetDetection::turned: a partial grid");
    t.pixels.col(static_cast<Eigen::Index>(k)) = pixels.col(it->second);
  }
  return t;
}

namespace {

// The target's rotation in the camera frame (cRo) from its features, by OpenCV's planar IPPE on the
// camera's virtual plane.
Result<Eigen::Matrix3d> resect(const camera::CentralCamera& camera, const TargetDetection& d) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (Eigen::Index i = 0; i < d.pixels.cols(); ++i) {
    Eigen::Vector2d m;
    if (!camera.toVirtualPlane(d.pixels.col(i), m))
      return Status::failure(StatusCode::outside_domain, "feature " + std::to_string(d.ids[static_cast<std::size_t>(i)]) +
                                                             " does not lift in front of the camera");
    object.emplace_back(d.target_points(0, i), d.target_points(1, i), d.target_points(2, i));
    image.emplace_back(m.x(), m.y());
  }
  cv::Mat rvec, tvec;
  if (object.size() < 4 || !cv::solvePnP(object, image, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE))
    return Status::failure(StatusCode::degenerate, "the target's pose could not be resected");
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Re(r, c) = R.at<double>(r, c);
  return Re;
}

double rotationAngle(const Eigen::Matrix3d& R) { return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)); }

}  // namespace

Result<TargetDetection> numberedLike(const camera::CentralCamera& camera, const TargetDetection& reference,
                                     const TargetDetection& other, const camera::CentralCamera* other_camera) {
  if (reference.columns != other.columns || reference.rows != other.rows || reference.columns < 1)
    return Status::failure(StatusCode::invalid_input, "the two detections are not of the same grid");
  const auto a = resect(camera, reference);
  if (!a.ok()) return a.status();
  std::vector<int> quarters = {0, 2};
  if (other.columns == other.rows) quarters = {0, 1, 2, 3};
  int best = 0;
  double best_angle = 1e300;
  for (int q : quarters) {
    const auto b = resect(other_camera ? *other_camera : camera, other.turned(q));
    if (!b.ok()) return b.status();
    const double angle = rotationAngle(*a * b->transpose());
    if (angle < best_angle) best_angle = angle, best = q;
  }
  return other.turned(best);
}

Result<MatchedFeatures> matchById(const TargetDetection& first, const TargetDetection& second, int min_common) {
  std::map<int, Eigen::Index> in_second;
  for (std::size_t k = 0; k < second.ids.size(); ++k) in_second[second.ids[k]] = static_cast<Eigen::Index>(k);
  std::map<int, std::pair<Eigen::Index, Eigen::Index>> common_ids;
  for (std::size_t k = 0; k < first.ids.size(); ++k)
    if (const auto it = in_second.find(first.ids[k]); it != in_second.end())
      common_ids[first.ids[k]] = {static_cast<Eigen::Index>(k), it->second};
  if (static_cast<int>(common_ids.size()) < min_common)
    return Status::failure(StatusCode::not_found, "the two images share " + std::to_string(common_ids.size()) +
                                                      " features, fewer than " + std::to_string(min_common));
  MatchedFeatures m;
  const auto n = static_cast<Eigen::Index>(common_ids.size());
  m.first.resize(2, n);
  m.second.resize(2, n);
  m.target_points.resize(3, n);
  Eigen::Index j = 0;
  for (const auto& [id, ab] : common_ids) {
    if ((first.target_points.col(ab.first) - second.target_points.col(ab.second)).norm() > 1e-12)
      return Status::failure(StatusCode::invalid_input,
                             "feature " + std::to_string(id) + " has different target points in the two detections");
    m.first.col(j) = first.pixels.col(ab.first);
    m.second.col(j) = second.pixels.col(ab.second);
    m.target_points.col(j) = first.target_points.col(ab.first);
    m.ids.push_back(id);
    ++j;
  }
  return m;
}

}  // namespace uvs::imaging
