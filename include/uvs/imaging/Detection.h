#pragma once
/// \file Detection.h
/// Features from images, on the measurement seam (PointSource of EyeInHandLoop.h): frames come from a
/// FrameSource (rendered live, or recorded: a folder of images or a video), a FeatureDetector finds the
/// scenario's points in them with the correspondence kept from frame to frame, and ImagePointSource maps the
/// detected (real, distorted) pixels to the ideal camera's pixels that the controllers work on.
///
/// Pixel convention: ViSP's. The centre of column u, row v is (u, v); Eigen columns are (u, v), vpImagePoint
/// is (i = v, j = u).

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <array>
#include <functional>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/UnifiedRadTanCamera.h"
#include "uvs/camera/CentralCamera.h"
#include "uvs/imaging/PixelBox.h"
#include "uvs/servo/EyeInHandLoop.h"

class vpDot2;
class vpVideoReader;
class vpDetectorAprilTag;

namespace uvs::imaging {

/// A source of 8-bit frames.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame. False when there is none (the end of a recording, or a camera that failed).
  virtual bool grab(vpImage<unsigned char>& I) = 0;
};

/// Frames read by vpVideoReader: a video file (e.g. .avi, .mp4) or a numbered image sequence given as a
/// printf pattern ("frames/%06d.png").
class RecordedFrames final : public FrameSource {
 public:
  /// \throws uvs::InputError "<path>: ..." when it cannot be opened or read.
  explicit RecordedFrames(const std::string& path);
  ~RecordedFrames() override;
  bool grab(vpImage<unsigned char>& I) override;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::unique_ptr<vpVideoReader> reader_;
  bool first_pending_ = true;
  int width_ = 0, height_ = 0;
};

/// Finds n points in frames and keeps which is which from frame to frame.
class FeatureDetector {
 public:
  virtual ~FeatureDetector() = default;
  /// Starts on the first frame, near the points' expected pixels (2 x n, real pixels): the projections at a
  /// known initial pose in a simulation, a user's clicks or a previous detection on a real cell.
  /// False (problem() says why, naming the point) when a point is not found or two are one.
  virtual bool initialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) = 0;
  /// The points in the next frame (2 x n, real pixels). False when a point is lost or merged with another.
  virtual bool detect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) = 0;
  /// Centres found by the last initialise or detect (2 x n; NaN where none).
  virtual const Eigen::Matrix2Xd& pixels() const = 0;
  /// Each feature's image radius in the last frame (px; a blob's sqrt(area / pi)); empty for features of no
  /// size (corners).
  virtual Eigen::VectorXd radii() const { return {}; }
  /// Where each feature is expected to move by the next frame (2 x n real pixels, e.g. the planned image
  /// trajectory's step): a detector that predicts its features uses it for the next detect() alone; others
  /// ignore it.
  virtual void predict(const Eigen::Matrix2Xd& /*displacement*/) {}
  /// Where the next detect() looks, after predict() (its regions of interest, in real pixels): true with the
  /// boxes when it reads no pixel outside them, so that a frame source may render or read only those (the
  /// rest of the frame left flat); false (the default) when it needs the whole frame.
  virtual bool regions(std::vector<PixelBox>& /*boxes*/) const { return false; }
  /// Why the last call failed ("point 3 lost", ...); empty after a success.
  const std::string& problem() const { return problem_; }
  /// 0-based index of the point that failed, -1 if none.
  int failedPoint() const { return failed_point_; }

 protected:
  bool fail(int point, const std::string& problem) {
    failed_point_ = point;
    problem_ = problem;
    return false;
  }
  void clearProblem() {
    failed_point_ = -1;
    problem_.clear();
  }

 private:
  std::string problem_;
  int failed_point_ = -1;
};

/// Options of DotTracker.
struct DotTrackerOptions {
  /// A dot whose area grows by more than this factor (and 30 px) from one frame to the next is two dots merged.
  double merge_area_ratio = 1.8;
  /// Two dots closer than this (px) are one blob.
  double merge_distance_px = 1.5;
  /// Accept any shape: a dot seen through a fisheye is not an ellipse (vpDot2's ellipse test off).
  bool any_shape = true;
  /// vpDot2's size precision in [0, 1] (its default 0.65; 0 = no size test between frames).
  double size_precision = 0.2;
  /// Identity keeping, for runs where dots approach each other. Each dot is predicted (its last position moved
  /// by predict()'s displacement, else at its last velocity); two dots whose predicted discs come within
  /// apart_px are both set aside, too close to tell apart; a blob that grew beyond merge_area_ratio or lies
  /// farther than gate_px from its prediction is not taken; a dot not measured is searched for again at its
  /// prediction in the next frames (its position follows the prediction meanwhile). detect() then succeeds
  /// with NaN for the dots not measured (why: notMeasured()), and fails only when every dot is lost.
  bool keep_identities = false;
  double gate_px = 4.0;
  double apart_px = 2.0;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// Bright or dark dots tracked by ViSP's vpDot2 (centroid of the connected blob of the dot's gray levels).
/// Each point's dot starts at its expected pixel, with the threshold halfway between the dot's level there
/// and the background's around it.
class DotTracker final : public FeatureDetector {
 public:
  explicit DotTracker(DotTrackerOptions options = {});
  ~DotTracker() override;
  bool initialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) override;
  bool detect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) override;
  const Eigen::Matrix2Xd& pixels() const override { return pixels_; }
  Eigen::VectorXd radii() const override;
  void predict(const Eigen::Matrix2Xd& displacement) override;
  /// A box about each dot's prediction (its last position moved by the hint or its last step), 3 radii of the
  /// largest dot plus the step and the gate on each side: the dot's blob and any blob it could merge with.
  bool regions(std::vector<PixelBox>& boxes) const override;
  /// With keep_identities: why each dot was not measured in the last frame (empty where it was).
  const std::vector<std::string>& notMeasured() const { return reasons_; }

 private:
  bool checkSeparate(int frame);
  bool detectKeeping(const vpImage<unsigned char>& I);
  /// Starts dot i's vpDot2 at the blob nearest `expected` (the germ, the background, the threshold).
  bool startDot(const vpImage<unsigned char>& I, int i, const Eigen::Vector2d& expected, std::string& why);
  Eigen::Vector2d cog(int i) const;
  DotTrackerOptions options_;
  std::vector<vpDot2> dots_;
  std::vector<double> previous_area_;  // each dot's area when last measured
  Eigen::Matrix2Xd pixels_, expected_;
  Eigen::Matrix2Xd position_, velocity_, hint_;  // identity keeping: last position (or prediction), step, hint
  std::vector<char> measured_;
  std::vector<std::string> reasons_;
  int frame_ = 0;
};

/// Corners of AprilTags (family 36h11) detected by vpDetectorAprilTag in every frame: the corners of each tag's
/// black square, in ViSP's pixel convention (a pixel's centre at integer coordinates; the AprilTag library's
/// corners, which put it at +1/2, are moved by -1/2). Point 4 k + c is corner c of the k-th tag id in `ids`,
/// the corners numbered as in the tag's printed image (aprilTag36h11Image): 0 top-left, 1 top-right,
/// 2 bottom-right, 3 bottom-left. How the corners are assigned on the first frame:
/// - `by_id`: by the tag's id and its decoded orientation alone (the expected pixels are not used): the
///   correspondences of a tag scene between two views, whatever the tags' order or layout in the images;
/// - `nearest`: to the four expected pixels 4 k .. 4 k + 3 by the rotation or reflection of the square that
///   fits them best (worse than a quarter of its size is a failure): a target whose corners a user numbered
///   in their own order.
/// The assignment is kept from frame to frame (the decoded orientation keeps the corners' order). A tag not
/// found, seen twice, or not fitting is a failure naming its points and the frame; with `partial`, a tag not
/// found in a frame leaves NaN at its four corners and detect() succeeds while one tag is found.
class AprilTagCorners final : public FeatureDetector {
 public:
  enum class Assignment { by_id, nearest };
  explicit AprilTagCorners(std::vector<int> ids, Assignment assignment = Assignment::nearest, bool partial = false);
  /// After the first frame, look for each tag only in a box about its last corners (moved by predict()), half
  /// 0.3 of its size wider on each side (at least 10 px: the white border and the quad's edges), and detect in
  /// those crops: regions() then gives the boxes.
  /// A tag not in its box is lost (partial) or a failure, as on the full frame.
  void setCropping(bool crop) { crop_ = crop; }
  bool regions(std::vector<PixelBox>& boxes) const override;
  void predict(const Eigen::Matrix2Xd& displacement) override;
  ~AprilTagCorners() override;
  bool initialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) override;
  bool detect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) override;
  const Eigen::Matrix2Xd& pixels() const override { return pixels_; }

 private:
  bool detectCorners(const vpImage<unsigned char>& I);
  /// vpDetectorAprilTag on I, or on a crop of it searched for tag `only` alone: the tags of `ids_` it finds
  /// into raw_ (the detector's corner order), offset back to I's pixels.
  bool detectIn(const vpImage<unsigned char>& I, const PixelBox* crop, std::size_t only, std::vector<char>& found);
  PixelBox tagBox(std::size_t k) const;
  void assign();
  std::vector<int> ids_;
  Assignment assignment_;
  bool partial_;
  std::unique_ptr<vpDetectorAprilTag> detector_;
  Eigen::Matrix2Xd raw_, pixels_;   // corners in the detector's order; in the points' order
  std::vector<int> order_;          // point 4 k + c is raw corner order_[4 k + c]
  std::array<int, 4> printed_{};    // printed corner c is the detector's corner printed_[c] of a tag
  bool crop_ = false;
  Eigen::Matrix2Xd track_;          // each corner's last position (points' order), moved by predict()
  vpImage<unsigned char> crop_image_;
  std::vector<PixelBox> crops_;     // this frame's crop of each tag
  int width_ = 0, height_ = 0;
  int frame_ = 0;
};

/// The image of tag `id` of the AprilTag family 36h11 (OpenCV's aruco dictionary of the same codes): 10 x 10
/// cells of `cell_px` pixels, a white border of one cell around the tag's black square (the central 8 x 8
/// cells, whose corners AprilTagCorners detects). \throws std::invalid_argument for an id outside 0..586 or
/// cell_px < 1.
vpImage<unsigned char> aprilTag36h11Image(int id, int cell_px);

/// What the image source saw in one frame, for an observer (a recorder, a report).
struct FrameView {
  int index = 0;                          ///< frame index from 0
  const vpImage<unsigned char>* image = nullptr;
  const Eigen::Matrix2Xd* detected = nullptr;  ///< real pixels found (2 x n; NaN where not)
  bool ok = true;                         ///< all points found
};

/// The measurement seam on images: a frame, the detector, the ideal pixels. On a failure the measurement's
/// `lost` names the point and problem() names the point and the frame. A detector that keeps identities may
/// succeed without some features (NaN): they are in `lost` and the measurement succeeds, partial.
/// The pixel a controller of `camera` works with for the detected pixel p: for the unified model with
/// distortion (UnifiedRadTanCamera) its ideal camera's pixel (toIdealPixel), for every other model p itself. False
/// (out untouched) where p is outside the model's domain (it does not lift).
bool controllerPixel(const camera::CentralCamera& camera, const Eigen::Vector2d& p, Eigen::Vector2d& out);

class ImagePointSource final : public servo::PointSource {
 public:
  /// `frames` and `detector` must outlive the source. The detector finds pixels in `camera`'s image
  /// (`expected`, 2 x n, starts it on the first frame); the source reports them as controllerPixel gives
  /// them. A pixel that does not map is lost, and the measurement fails naming it.
  ImagePointSource(FrameSource& frames, FeatureDetector& detector, const camera::CentralCamera& camera,
                   Eigen::Matrix2Xd expected);
  bool measure(servo::PointMeasurement& out) override;
  /// Called for every frame, after detection.
  void setObserver(std::function<void(const FrameView&)> observer) { observer_ = std::move(observer); }
  /// The features' expected motion into frame k (2 x n real pixels, from frame k - 1; false: none known),
  /// handed to the detector before it looks (FeatureDetector::predict).
  void setMotion(std::function<bool(int frame, Eigen::Matrix2Xd& displacement)> motion) { motion_ = std::move(motion); }
  const std::string& problem() const { return problem_; }
  int frames() const { return frame_; }
  const vpImage<unsigned char>& lastFrame() const { return image_; }
  /// Real pixels detected in the last frame.
  const Eigen::Matrix2Xd& detected() const { return detected_; }

 private:
  FrameSource& frames_;
  FeatureDetector& detector_;
  camera::AnyCamera camera_;
  Eigen::Matrix2Xd expected_, detected_;
  vpImage<unsigned char> image_;
  std::function<void(const FrameView&)> observer_;
  std::function<bool(int, Eigen::Matrix2Xd&)> motion_;
  Eigen::Matrix2Xd displacement_;
  std::string problem_;
  int frame_ = 0;
};

}  // namespace uvs::imaging
