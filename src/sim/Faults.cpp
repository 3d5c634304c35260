#include "uvs/sim/Faults.h"

#include "uvs/arm/ArmServoController.h"
#include "uvs/homography/HomographyController.h"
#include "uvs/servo/IbvsController.h"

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
  if (!(outlier_min_px > 0) || !std::isfinite(outlier_min_px)) bad("outlier_min_px", "must be finite and > 0");
  if (!(outlier_max_px >= outlier_min_px) || !std::isfinite(outlier_max_px))
    bad("outlier_max_px", "must be finite and >= outlier_min_px");
  if (!(swap_rate >= 0 && swap_rate <= 1)) bad("swap_rate", "must be in [0, 1]");
  for (std::size_t i = 0; i < occlusions.size(); ++i) {
    const Occlusion& o = occlusions[i];
    const std::string field = "occlusions[" + std::to_string(i) + "]";
    if (o.feature < 0) bad(field + ".feature", "must be >= 0 (0-based)");
    if (!(o.from_s >= 0) || !std::isfinite(o.from_s)) bad(field + ".from_s", "must be finite and >= 0");
    if (!(o.to_s > o.from_s) || !std::isfinite(o.to_s)) bad(field + ".to_s", "must be finite and > from_s");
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

bool ActuationFaults::any() const {
  return delay_periods > 0 || max_linear_speed > 0 || max_angular_speed > 0 || max_linear_acceleration > 0 ||
         max_angular_acceleration > 0 || max_joint_speed > 0 || max_joint_acceleration > 0;
}

void ActuationFaults::validate() const {
  if (delay_periods < 0 || delay_periods > 100)
    throw std::invalid_argument("ActuationFaults: 'delay_periods' must be in [0, 100]");
  const std::pair<const char*, double> limits[] = {{"max_linear_speed", max_linear_speed},
                                                   {"max_angular_speed", max_angular_speed},
                                                   {"max_linear_acceleration", max_linear_acceleration},
                                                   {"max_angular_acceleration", max_angular_acceleration},
                                                   {"max_joint_speed", max_joint_speed},
                                                   {"max_joint_acceleration", max_joint_acceleration}};
  for (const auto& [name, value] : limits)
    if (!(value >= 0) || !std::isfinite(value))
      throw std::invalid_argument(std::string("ActuationFaults: '") + name + "' must be finite and >= 0 (0: no limit)");
}

DelayedDrive::DelayedDrive(int delay_periods, const common::Vector6d& max_speed, const common::Vector6d& max_acceleration)
    : delay_(delay_periods), max_speed_(max_speed), max_acceleration_(max_acceleration) {}

bool DelayedDrive::atRest() const {
  if (applied_.squaredNorm() > 0) return false;
  for (const auto& q : queue_)
    if (q.squaredNorm() > 0) return false;
  return true;
}

namespace {

// check(0), then zero commands (`stop`) until the drive is at rest, check(k) after each.
int brake(const std::function<bool()>& at_rest, const std::function<void()>& stop, const std::function<void(int)>& check,
          int max_periods) {
  int periods = 0;
  check(0);
  while (!at_rest() && periods < max_periods) {
    stop();
    check(++periods);
  }
  return periods;
}

}  // namespace

int brakeToRest(FaultySimulatorCamera& robot, const std::function<void(int)>& check, int max_periods) {
  const vpColVector zero(6, 0.0);
  return brake([&] { return robot.atRest(); }, [&] { robot.setVelocity(vpRobot::CAMERA_FRAME, zero); }, check,
               max_periods);
}

int brakeToRest(FaultyArm& arm, const std::function<void(int)>& check, int max_periods) {
  return brake([&] { return arm.atRest(); }, [&] { arm.setJointVelocity(Eigen::Matrix<double, 6, 1>::Zero()); }, check,
               max_periods);
}

common::Vector6d DelayedDrive::apply(const common::Vector6d& sent, double dt) {
  queue_.push_back(sent);
  common::Vector6d now = common::Vector6d::Zero();
  if (static_cast<int>(queue_.size()) > delay_) {
    now = queue_.front();
    queue_.pop_front();
  }
  bool clipped = false;
  for (int j = 0; j < 6; ++j) {
    const double speed = max_speed_(j);
    if (speed > 0 && std::abs(now(j)) > speed * (1 + 1e-12)) {
      now(j) = std::copysign(speed, now(j));
      clipped = true;
    }
    const double limit = max_acceleration_(j) * dt;
    if (limit <= 0) continue;
    const double change = now(j) - applied_(j);
    if (std::abs(change) > limit * (1 + 1e-12)) {
      now(j) = applied_(j) + std::copysign(limit, change);
      clipped = true;
    }
  }
  clipped_ += clipped;
  applied_ = now;
  return now;
}

namespace {

common::Vector6d perAxis(double linear, double angular) {
  common::Vector6d v;
  v << linear, linear, linear, angular, angular, angular;
  return v;
}

DelayedDrive twistDrive(const ActuationFaults& f) {
  f.validate();
  return {f.delay_periods, perAxis(f.max_linear_speed, f.max_angular_speed),
          perAxis(f.max_linear_acceleration, f.max_angular_acceleration)};
}

DelayedDrive jointDrive(const ActuationFaults& f) {
  f.validate();
  return {f.delay_periods, common::Vector6d::Constant(f.max_joint_speed), common::Vector6d::Constant(f.max_joint_acceleration)};
}

}  // namespace

FaultySimulatorCamera::FaultySimulatorCamera(const ActuationFaults& faults) : drive_(twistDrive(faults)) {}

void FaultySimulatorCamera::setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& v) {
  common::Vector6d sent;
  for (unsigned j = 0; j < 6; ++j) sent(j) = v[j];
  const common::Vector6d now = drive_.apply(sent, getSamplingTime());
  vpColVector acting(6);
  for (unsigned j = 0; j < 6; ++j) acting[j] = now(j);
  vpSimulatorCamera::setVelocity(frame, acting);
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

FaultyArm::FaultyArm(const Eigen::Matrix<double, 6, 1>& q0, double dt, const ActuationFaults& faults)
    : q_(q0), dt_(dt), drive_(jointDrive(faults)) {
  if (!(dt > 0)) throw std::invalid_argument("FaultyArm: dt must be > 0");
}

void FaultyArm::setJointVelocity(const Eigen::Matrix<double, 6, 1>& dq) { q_ += drive_.apply(dq, dt_) * dt_; }

servo::FaultHandlingOptions faultHandlingFor(const LoopFaults& faults) {
  servo::FaultHandlingOptions h;
  h.compensate_delay = faults.compensation;
  if (faults.compensation) {
    h.actuation_delay_periods = faults.actuation.delay_periods;
    h.robust = faults.measurement.any();
  }
  return h;
}

namespace {
// The tighter of two speed limits (0: none).
void tighter(double& mine, double robots) {
  if (robots > 0) mine = mine > 0 ? std::min(mine, robots) : robots;
}
// A camera robot's limits into a controller's: its accelerations, and the tighter of each speed limit.
void twistLimits(const ActuationFaults& a, double& linear_acceleration, double& angular_acceleration,
                 double& linear_speed, double& angular_speed) {
  linear_acceleration = a.max_linear_acceleration;
  angular_acceleration = a.max_angular_acceleration;
  tighter(linear_speed, a.max_linear_speed);
  tighter(angular_speed, a.max_angular_speed);
}
}  // namespace

void configureForFaults(const LoopFaults& faults, servo::IbvsControllerOptions& options) {
  options.faults = faultHandlingFor(faults);
  if (!faults.compensation) return;
  twistLimits(faults.actuation, options.max_linear_acceleration, options.max_angular_acceleration,
              options.law.max_linear_speed, options.law.max_angular_speed);
}

void configureForFaults(const LoopFaults& faults, homography::HomographyControllerOptions& options) {
  options.faults = faultHandlingFor(faults);
  if (!faults.compensation) return;
  twistLimits(faults.actuation, options.max_linear_acceleration, options.max_angular_acceleration,
              options.max_linear_speed, options.max_angular_speed);
}

void configureForFaults(const LoopFaults& faults, arm::ArmServoSettings& settings) {
  settings.faults = faultHandlingFor(faults);
  if (!faults.compensation) return;
  settings.max_joint_acceleration = faults.actuation.max_joint_acceleration;
  tighter(settings.law.max_joint_speed, faults.actuation.max_joint_speed);
}

}  // namespace uvs::sim
