#include "uvs/imaging/Targets.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <visp3/core/vpImageConvert.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "uvs/common/Error.h"
#include "uvs/imaging/AprilTagCorners.h"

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

void AprilTagBoard::validate() const {
  if (tags.size() < 2) throw std::invalid_argument("AprilTagBoard.tags: at least 2 tags (got " + std::to_string(tags.size()) + ")");
  for (std::size_t k = 0; k < tags.size(); ++k) {
    const std::string where = "AprilTagBoard.tags[" + std::to_string(k) + "]";
    const Tag& t = tags[k];
    if (t.id < 0 || t.id > 586) throw std::invalid_argument(where + ".id: 36h11 has ids 0 to 586 (got " + std::to_string(t.id) + ")");
    for (std::size_t j = 0; j < k; ++j)
      if (tags[j].id == t.id) throw std::invalid_argument(where + ".id: " + std::to_string(t.id) + " is listed twice");
    if (!(t.size_m > 0) || !std::isfinite(t.size_m)) throw std::invalid_argument(where + ".size_m: must be positive and finite");
    if (!t.centre_m.allFinite()) throw std::invalid_argument(where + ".centre_m: must be finite");
  }
}

Result<TargetDetection> detectAprilTags(const vpImage<unsigned char>& gray, const AprilTagBoard& board) {
  board.validate();
  if (gray.getWidth() == 0 || gray.getHeight() == 0) return Status::failure(StatusCode::invalid_input, "an empty image");
  std::vector<int> ids;
  for (const auto& t : board.tags) ids.push_back(t.id);
  AprilTagCorners detector(ids, AprilTagCorners::Assignment::by_id, /*partial=*/true);
  detector.setPartialOnFirstFrame(true);
  const Status found = detector.initialise(gray, Eigen::Matrix2Xd::Zero(2, 4 * static_cast<Eigen::Index>(ids.size())));
  const Eigen::Matrix2Xd& corners = detector.pixels();
  // The corners' offsets from the tag's centre, in the printed order (x right, y down).
  const double sx[4] = {-0.5, 0.5, 0.5, -0.5}, sy[4] = {-0.5, -0.5, 0.5, 0.5};
  TargetDetection d;
  std::vector<Eigen::Vector2d> px;
  std::vector<Eigen::Vector3d> pts;
  int tags_found = 0;
  for (std::size_t k = 0; found.ok() && k < board.tags.size(); ++k) {
    const Eigen::Index first = 4 * static_cast<Eigen::Index>(k);
    if (!corners.middleCols(first, 4).allFinite()) continue;
    ++tags_found;
    const AprilTagBoard::Tag& t = board.tags[k];
    for (int c = 0; c < 4; ++c) {
      px.push_back(corners.col(first + c));
      pts.emplace_back(t.centre_m.x() + sx[c] * t.size_m, t.centre_m.y() + sy[c] * t.size_m, 0.0);
      d.ids.push_back(4 * t.id + c);
    }
  }
  if (tags_found < 2)
    return Status::failure(StatusCode::not_found, "found " + std::to_string(tags_found) + " of the board's " +
                                                      std::to_string(board.tags.size()) + " AprilTags (at least 2 needed)");
  d.pixels.resize(2, static_cast<Eigen::Index>(px.size()));
  d.target_points.resize(3, static_cast<Eigen::Index>(px.size()));
  for (std::size_t i = 0; i < px.size(); ++i) {
    d.pixels.col(static_cast<Eigen::Index>(i)) = px[i];
    d.target_points.col(static_cast<Eigen::Index>(i)) = pts[i];
  }
  return d;
}

vpImage<unsigned char> readGrayImage(const std::filesystem::path& file) {
  cv::Mat image;
  if (std::filesystem::is_regular_file(file)) image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw common::InputError(file.string() + ": cannot be read as an image");
  vpImage<unsigned char> I;
  vpImageConvert::convert(image, I);
  return I;
}

namespace {

// The grid's row and column axes: the mean of its last column minus its first, of its last row minus its first
// (a turn by 180 deg negates them exactly, whatever the perspective).
void gridAxes(const TargetDetection& d, Eigen::Vector2d& row_axis, Eigen::Vector2d& column_axis) {
  const auto at = [&](int r, int c) { return d.pixels.col(r * d.columns + c); };
  row_axis.setZero();
  column_axis.setZero();
  for (int r = 0; r < d.rows; ++r) row_axis += at(r, d.columns - 1) - at(r, 0);
  for (int c = 0; c < d.columns; ++c) column_axis += at(d.rows - 1, c) - at(0, c);
}

// The grid's features (OpenCV's order: row by row) numbered as Targets.h states: of the grid's turns (180
// deg; a square grid's also ±90 deg), the one whose row axis points most to the image's right (ties: the
// column axis down).
TargetDetection numbered(const std::vector<cv::Point2f>& found, int columns, int rows, double spacing) {
  TargetDetection d;
  d.columns = columns;
  d.rows = rows;
  d.spacing = spacing;
  const int n = columns * rows;
  d.pixels.resize(2, n);
  d.target_points.resize(3, n);
  d.ids.resize(static_cast<std::size_t>(n));
  for (int id = 0; id < n; ++id) {
    d.pixels.col(id) = Eigen::Vector2d(found[static_cast<std::size_t>(id)].x, found[static_cast<std::size_t>(id)].y);
    d.target_points.col(id) = Eigen::Vector3d((id % columns) * spacing, (id / columns) * spacing, 0.0);
    d.ids[static_cast<std::size_t>(id)] = id;
  }
  const std::vector<int> quarters = columns == rows ? std::vector<int>{0, 1, 2, 3} : std::vector<int>{0, 2};
  int best = 0;
  double best_score = -1e300;
  for (int q : quarters) {
    Eigen::Vector2d row, col;
    gridAxes(d.turned(q), row, col);
    const double score = row.normalized().x() + 1e-6 * col.normalized().y();
    if (score > best_score) best_score = score, best = q;
  }
  return d.turned(best);
}

Status checkGray(const vpImage<unsigned char>& gray) {
  if (gray.getWidth() == 0 || gray.getHeight() == 0) return Status::failure(StatusCode::invalid_input, "the image is empty");
  return Status::success();
}

// The image's pixels as an OpenCV matrix (no copy; read only).
cv::Mat view(const vpImage<unsigned char>& I) {
  cv::Mat m;
  vpImageConvert::convert(I, m, false);
  return m;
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
