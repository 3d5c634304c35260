#pragma once
/// \file AprilTagCorners.h
/// The corners of AprilTags (family 36h11) found by vpDetectorAprilTag, a FeatureDetector (FeatureDetector.h),
/// and the printed image of a tag of that family.

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "uvs/imaging/FeatureDetector.h"
#include "uvs/imaging/PixelBox.h"

class vpDetectorAprilTag;

namespace uvs::imaging {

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
/// found in a frame after the first leaves NaN at its four corners and detect() succeeds while one tag is found
/// (the first frame, which starts the tracking, must show every tag unless setPartialOnFirstFrame).
class AprilTagCorners final : public FeatureDetector {
 public:
  enum class Assignment { by_id, nearest };
  explicit AprilTagCorners(std::vector<int> ids, Assignment assignment = Assignment::nearest, bool partial = false);
  /// After the first frame, look for each tag only in a box about its last corners (moved by predict()), half
  /// 0.3 of its size wider on each side (at least 10 px: the white border and the quad's edges), and detect in
  /// those crops: regions() then gives the boxes.
  /// A tag not in its box is lost (partial) or a failure, as on the full frame.
  void setCropping(bool crop) { crop_ = crop; }
  /// With `partial` and `by_id`: the first frame too may miss tags (NaN at their corners), as a one-shot detection of a
  /// board in a photo does (detectAprilTags). \throws std::invalid_argument with `nearest` (its first frame assigns
  /// every tag's corners to the expected ones).
  void setPartialOnFirstFrame(bool on);
  bool regions(std::vector<PixelBox>& boxes) const override;
  void predict(const Eigen::Matrix2Xd& displacement) override;
  ~AprilTagCorners() override;
  using FeatureDetector::detect;
  using FeatureDetector::initialise;
  const Eigen::Matrix2Xd& pixels() const override { return pixels_; }

 protected:
  bool doInitialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) override;
  bool doDetect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) override;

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
  bool partial_first_ = false;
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

}  // namespace uvs::imaging
