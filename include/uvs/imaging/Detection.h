#pragma once
/// \file Detection.h
/// Features from images, on the measurement seam (PointSource of EyeInHandLoop.h): frames come from a
/// FrameSource (rendered live, or recorded: a folder of images or a video), a FeatureDetector finds the
/// scenario's points in them with the correspondence kept from frame to frame, and ImagePointSource maps the
/// detected (real, distorted) pixels to the ideal camera's pixels that the controllers work on.
///
/// One header each: FrameSource.h, RecordedFrames.h (a video or an image sequence), FeatureDetector.h,
/// DotTracker.h (vpDot2 dots), AprilTagCorners.h (AprilTag 36h11 corners, aprilTag36h11Image) and
/// ImagePointSource.h (the seam, controllerPixel); this header includes them all.
///
/// Pixel convention: ViSP's. The centre of column u, row v is (u, v); Eigen columns are (u, v), vpImagePoint
/// is (i = v, j = u).

#include "uvs/camera/UnifiedRadTanCamera.h"
#include "uvs/imaging/AprilTagCorners.h"
#include "uvs/imaging/DotTracker.h"
#include "uvs/imaging/FeatureDetector.h"
#include "uvs/imaging/FrameSource.h"
#include "uvs/imaging/ImagePointSource.h"
#include "uvs/imaging/PixelBox.h"
#include "uvs/imaging/RecordedFrames.h"
