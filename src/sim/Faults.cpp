#include "uvs/sim/Faults.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace uvs::sim {

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw std::invalid_argument("MeasurementFaults: '" + field + "' " + what);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

bool MeasurementFaults::any() const {
  return latency_periods > 0 || drop_rate > 0 || outlier_rate > 0 || swap_rate > 0 || !occlusions.empty();
}

void MeasurementFaults::validate() const {
  if (latency_periods < 0 || latency_periods > 100) bad("latency_periods", "must be in [0, 100]");
  if (!(drop_rate >= 0 && drop_rate < 1)) bad("drop_rate", "must be in [0, 1)");
  if (!(outlier_rate >= 0 && outlier_rate <= 1)) bad("outlier_rate", "must be in [0, 1]");
  if (!(outlier_min_px > 0) || !std::isfinite(outlier_min_px)) bad("outlier_px", "must be finite and > 0");
  if (!(outlier_max_px >= outlier_min_px) || !std::isfinite(outlier_max_px)) bad("outlier_px", "must be [min, max] with max >= min");
  if (!(swap_rate >= 0 && swap_rate <= 1)) bad("swap_rate", "must be in [0, 1]");
  for (const Occlusion& o : occlusions) {
    if (o.feature < 0) bad("occlusion", "feature must be >= 1");
    if (!(o.to_s > o.from_s) || !std::isfinite(o.from_s) || !std::isfinite(o.to_s)) bad("occlusion", "needs from_s < to_s");
  }
}

FaultyPointSource::FaultyPointSource(servo::PointSource& inner, const MeasurementFaults& faults, double dt,
                                     std::uint64_t seed, int images)
    : inner_(inner), faults_(faults), dt_(dt), rng_(seed ^ 0xFA017FA017ULL), images_(images) {
  faults_.validate();
  if (!(dt > 0)) throw std::invalid_argument("FaultyPointSource: dt must be > 0");
  if (images < 1) throw std::invalid_argument("FaultyPointSource: images must be >= 1");
}

bool FaultyPointSource::measure(servo::PointMeasurement& out) {
  const int k = period_++;
  // The camera takes a frame every period; what it delivers now was taken latency periods ago.
  Frame taken;
  taken.ok = inner_.measure(taken.m);
  taken.taken = k;
  frames_.push_back(std::move(taken));
  while (static_cast<int>(frames_.size()) > faults_.latency_periods + 1) frames_.pop_front();
  // Every draw is made every period, whatever the outcome, so that one fault's draws do not shift another's.
  const double u_drop = rng_.uniform(), u_swap = rng_.uniform(), u_pick = rng_.uniform();
  if (have_last_ && u_drop < faults_.drop_rate) {
    ++dropped_;
    out = last_.m;
    out.fresh = false;
    out.age_periods = k - last_.taken;
    return last_.ok;
  }
  Frame f = frames_.front();
  servo::PointMeasurement& m = f.m;
  const Eigen::Index n = m.pixels.cols();
  // Wrong detections: a feature found away from where it is.
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = rng_.uniform(), r = rng_.uniform(faults_.outlier_min_px, faults_.outlier_max_px),
                 a = rng_.uniform(0.0, 2.0 * EIGEN_PI);
    if (u < faults_.outlier_rate && m.pixels.col(i).allFinite()) {
      m.pixels.col(i) += r * Eigen::Vector2d(std::cos(a), std::sin(a));
      ++outliers_;
    }
  }
  // A swap: a feature and its nearest neighbour exchanged.
  const Eigen::Index block = n / images_;  // the points of one image
  if (block >= 2 && u_swap < faults_.swap_rate) {
    const Eigen::Index i = std::min<Eigen::Index>(n - 1, static_cast<Eigen::Index>(u_pick * n));
    Eigen::Index j = -1;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index q = (i / block) * block; q < (i / block + 1) * block; ++q) {
      if (q == i || !m.pixels.col(q).allFinite()) continue;
      const double d = (m.pixels.col(q) - m.pixels.col(i)).norm();
      if (d < best) best = d, j = q;
    }
    if (j >= 0 && m.pixels.col(i).allFinite()) {
      m.pixels.col(i).swap(m.pixels.col(j));
      ++swaps_;
    }
  }
  // Features hidden at the frame's instant.
  const double t = f.taken * dt_;
  for (const Occlusion& o : faults_.occlusions) {
    if (o.feature >= block || !(t >= o.from_s && t < o.to_s)) continue;
    for (Eigen::Index b = 0; b < images_; ++b) {
      const int p = static_cast<int>(b * block + o.feature);
      m.pixels.col(p).setConstant(kNaN);
      if (std::find(m.lost.begin(), m.lost.end(), p) == m.lost.end()) m.lost.push_back(p);
    }
    ++occluded_;
  }
  m.age_periods = k - f.taken;
  m.fresh = true;
  last_ = f;
  have_last_ = true;
  out = m;
  return f.ok;
}

FaultySimulatorCamera::FaultySimulatorCamera(int delay_periods, double max_linear_acceleration,
                                             double max_angular_acceleration, double max_linear_speed,
                                             double max_angular_speed)
    : delay_(delay_periods),
      max_linear_acceleration_(max_linear_acceleration),
      max_angular_acceleration_(max_angular_acceleration),
      max_linear_speed_(max_linear_speed),
      max_angular_speed_(max_angular_speed),
      applied_(6, 0.0) {
  if (!(max_linear_speed >= 0) || !(max_angular_speed >= 0))
    throw std::invalid_argument("FaultySimulatorCamera: the speed limits must be >= 0");
  if (delay_periods < 0 || delay_periods > 100)
    throw std::invalid_argument("FaultySimulatorCamera: actuation_delay_periods must be in [0, 100]");
  if (!(max_linear_acceleration >= 0) || !(max_angular_acceleration >= 0))
    throw std::invalid_argument("FaultySimulatorCamera: the acceleration limits must be >= 0");
}

void FaultySimulatorCamera::setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& v) {
  queue_.push_back(v);
  vpColVector now(6, 0.0);
  if (static_cast<int>(queue_.size()) > delay_) {
    now = queue_.front();
    queue_.pop_front();
  }
  const double dt = getSamplingTime();
  bool clipped = false;
  for (unsigned j = 0; j < 6; ++j) {
    const double speed = j < 3 ? max_linear_speed_ : max_angular_speed_;
    if (speed > 0 && std::abs(now[j]) > speed * (1 + 1e-12)) {
      now[j] = std::copysign(speed, now[j]);
      clipped = true;
    }
    const double limit = (j < 3 ? max_linear_acceleration_ : max_angular_acceleration_) * dt;
    if (limit <= 0) continue;
    const double change = now[j] - applied_[j];
    if (std::abs(change) > limit * (1 + 1e-12)) {
      now[j] = applied_[j] + std::copysign(limit, change);
      clipped = true;
    }
  }
  if (clipped) ++clipped_;
  applied_ = now;
  vpSimulatorCamera::setVelocity(frame, now);
}

bool FaultyStereoSource::Packed::measure(servo::PointMeasurement& out) {
  const bool ok = inner.measure(left, right);
  const Eigen::Index m = left.cols();
  out.pixels.resize(2, 2 * m);
  out.pixels.leftCols(m) = left;
  out.pixels.rightCols(m) = right;
  out.ranges.resize(0);
  out.lost.clear();
  out.age_periods = 0;
  out.fresh = true;
  return ok;
}

FaultyStereoSource::FaultyStereoSource(arm::StereoPointSource& inner, const MeasurementFaults& faults, double dt,
                                       std::uint64_t seed)
    : packed_(inner), faulty_(packed_, faults, dt, seed, 2) {}

bool FaultyStereoSource::measureFrame(arm::StereoMeasurement& out) {
  const bool ok = faulty_.measure(points_);
  const Eigen::Index m = points_.pixels.cols() / 2;
  out.left = points_.pixels.leftCols(m);
  out.right = points_.pixels.rightCols(m);
  out.lost_left.clear();
  out.lost_right.clear();
  for (int p : points_.lost) (p < m ? out.lost_left : out.lost_right).push_back(static_cast<int>(p < m ? p : p - m));
  out.age_periods = points_.age_periods;
  out.fresh = points_.fresh;
  return ok;
}

bool FaultyStereoSource::measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) {
  arm::StereoMeasurement frame;
  const bool ok = measureFrame(frame);
  left = frame.left;
  right = frame.right;
  return ok && frame.lost_left.empty() && frame.lost_right.empty();
}

FaultyArm::FaultyArm(const Eigen::Matrix<double, 6, 1>& q0, double dt, int delay_periods, double max_joint_speed,
                     double max_joint_acceleration)
    : q_(q0), dt_(dt), max_speed_(max_joint_speed), max_acceleration_(max_joint_acceleration), delay_(delay_periods) {
  if (!(dt > 0)) throw std::invalid_argument("FaultyArm: dt must be > 0");
  if (delay_periods < 0 || delay_periods > 100) throw std::invalid_argument("FaultyArm: the delay must be in [0, 100]");
  if (!(max_joint_speed >= 0) || !(max_joint_acceleration >= 0))
    throw std::invalid_argument("FaultyArm: the limits must be >= 0");
}

void FaultyArm::setJointVelocity(const Eigen::Matrix<double, 6, 1>& dq) {
  queue_.push_back(dq);
  Eigen::Matrix<double, 6, 1> now = Eigen::Matrix<double, 6, 1>::Zero();
  if (static_cast<int>(queue_.size()) > delay_) {
    now = queue_.front();
    queue_.pop_front();
  }
  bool clipped = false;
  for (int j = 0; j < 6; ++j) {
    if (max_speed_ > 0 && std::abs(now(j)) > max_speed_ * (1 + 1e-12)) {
      now(j) = std::copysign(max_speed_, now(j));
      clipped = true;
    }
    const double limit = max_acceleration_ * dt_, change = now(j) - applied_(j);
    if (limit > 0 && std::abs(change) > limit * (1 + 1e-12)) {
      now(j) = applied_(j) + std::copysign(limit, change);
      clipped = true;
    }
  }
  clipped_ += clipped;
  applied_ = now;
  q_ += now * dt_;
}

}  // namespace uvs::sim
