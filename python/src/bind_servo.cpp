// uvs.servo in Python: the IBVS controller with its fault handling, the step status every controller
// returns, the two seams of an eye-in-hand loop (a robot and a point source, implementable in Python) and the
// loop; a simulated camera robot and its projected points, for prototyping.
#include <visp3/robot/vpSimulatorCamera.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/functional.h>

#include "bindings.h"
#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/FaultHandling.h"
#include "uvs/servo/IbvsController.h"
#include "uvs/servo/VpRobotAdapter.h"
#include "uvs/sim/Faults.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::python {

namespace {

using common::Vector6d;
using servo::PointMeasurement;

// A robot written in Python: apply_twist(v, dt), and odometry() if it has one.
class PyRobot : public servo::EyeInHandRobot {
 public:
  void applyTwist(const Vector6d& v, double dt) override {
    PYBIND11_OVERRIDE_PURE_NAME(void, servo::EyeInHandRobot, "apply_twist", applyTwist, v, dt);
  }
  std::optional<Eigen::Matrix4d> odometry() const override {
    PYBIND11_OVERRIDE_NAME(std::optional<Eigen::Matrix4d>, servo::EyeInHandRobot, "odometry", odometry, );
  }
};

// A point source written in Python: measure() returns a PointMeasurement, or None when it cannot measure.
class PyPointSource : public servo::PointSource {
 public:
  bool measure(PointMeasurement& out) override {
    py::gil_scoped_acquire gil;
    const py::function f = py::get_override(static_cast<const servo::PointSource*>(this), "measure");
    if (!f) throw std::runtime_error("PointSource.measure is not implemented");
    const py::object r = f();
    if (r.is_none()) {
      out.lost.clear();
      return false;
    }
    out = r.cast<PointMeasurement>();
    return out.lost.empty();
  }
};

// A simulated free-flying camera (ViSP's vpSimulatorCamera through the faulty drive) for Python prototypes:
// an EyeInHandRobot with its pose and odometry.
class SimulatedCameraRobot final : public servo::EyeInHandRobot {
 public:
  SimulatedCameraRobot(const Eigen::Matrix4d& wMc, double dt, const sim::ActuationFaults& faults)
      : camera_(faults), adapter_(camera_) {
    vpHomogeneousMatrix M;
    for (unsigned i = 0; i < 4; ++i)
      for (unsigned j = 0; j < 4; ++j) M[i][j] = wMc(i, j);
    sim::configureSimulatedCamera(camera_, dt, M);
  }
  void applyTwist(const Vector6d& v, double dt) override { adapter_.applyTwist(v, dt); }
  std::optional<Eigen::Matrix4d> odometry() const override { return adapter_.odometry(); }
  Eigen::Matrix4d pose() const { return *adapter_.odometry(); }
  const vpSimulatorCamera& simulator() const { return camera_; }
  int clippedPeriods() const { return camera_.clippedPeriods(); }

 private:
  sim::FaultySimulatorCamera camera_;
  servo::VpRobotAdapter adapter_;
};

// The world points a simulated camera sees, projected by the true camera with pixel noise: a PointSource.
class ProjectedPoints final : public servo::PointSource {
 public:
  ProjectedPoints(const camera::CentralCamera& camera, const Eigen::Ref<const RowsX3>& world_points,
                  const SimulatedCameraRobot& robot, double noise_px, std::uint64_t seed, double margin_px)
      : points_(columns3(world_points)), rng_(seed),
        source_(camera, points_, robot.simulator(), sim::PixelNoise{sim::PixelNoise::Model::uniform, noise_px}, rng_,
                margin_px, true) {}
  bool measure(PointMeasurement& out) override { return source_.measure(out); }
  py::array_t<double> truth() const { return rows2(source_.truth()); }

 private:
  Eigen::Matrix3Xd points_;
  sim::Random rng_;
  sim::ProjectedPointSource source_;
};

void bindStatus(py::module_& m) {
  py::enum_<servo::Stop>(m, "Stop", "Why a controller stopped (none: it runs)")
      .value("none", servo::Stop::none)
      .value("converged", servo::Stop::converged)
      .value("rank_lost", servo::Stop::rank_lost)
      .value("outside_domain", servo::Stop::outside_domain)
      .value("stale_measurement", servo::Stop::stale_measurement)
      .value("estimation_failed", servo::Stop::estimation_failed)
      .value("no_jacobian", servo::Stop::no_jacobian)
      .value("features_lost", servo::Stop::features_lost)
      .value("diverged", servo::Stop::diverged)
      .value("time_limit", servo::Stop::time_limit)
      .value("stalled", servo::Stop::stalled)
      .value("stalled_at_limit", servo::Stop::stalled_at_limit);
  py::class_<servo::StepStatus>(m, "StepStatus", "A controller's period: its stop (none while running) and why")
      .def_readonly("stop", &servo::StepStatus::stop)
      .def_readonly("message", &servo::StepStatus::message)
      .def("running", &servo::StepStatus::running)
      .def("converged", &servo::StepStatus::converged)
      .def("failed", &servo::StepStatus::failed)
      .def("__repr__", [](const servo::StepStatus& s) {
        return std::string("StepStatus(") + servo::toString(s.stop) + (s.message.empty() ? "" : ": " + s.message) + ")";
      });
}

void bindMeasurement(py::module_& m) {
  py::class_<PointMeasurement>(m, "PointMeasurement", "What a point source gives for one instant.")
      .def(py::init([](const Eigen::Ref<const RowsX2>& pixels, std::vector<int> lost, int age_periods, bool fresh,
                       const Eigen::VectorXd& ranges) {
             PointMeasurement p;
             p.pixels = columns2(pixels);
             p.lost = std::move(lost);
             p.age_periods = age_periods;
             p.fresh = fresh;
             p.ranges = ranges;
             return p;
           }),
           py::arg("pixels"), py::arg("lost") = std::vector<int>{}, py::arg("age_periods") = 0, py::arg("fresh") = true,
           py::arg("ranges") = Eigen::VectorXd(),
           "pixels (N, 2) in the points' order (NaN: not measured); the 0-based points lost; the frame's age in "
           "periods and whether it is new; the ranges |X| if a sensor gives them")
      .def_property(
          "pixels", [](const PointMeasurement& p) { return rows2(p.pixels); },
          [](PointMeasurement& p, const Eigen::Ref<const RowsX2>& px) { p.pixels = columns2(px); })
      .def_readwrite("lost", &PointMeasurement::lost)
      .def_readwrite("age_periods", &PointMeasurement::age_periods)
      .def_readwrite("fresh", &PointMeasurement::fresh)
      .def_readwrite("ranges", &PointMeasurement::ranges);
}

void bindOptions(py::module_& m) {
  py::class_<servo::FaultHandlingOptions>(m, "FaultHandlingOptions", "What a controller does about faults")
      .def(py::init<>())
      .def_readwrite("actuation_delay_periods", &servo::FaultHandlingOptions::actuation_delay_periods)
      .def_readwrite("compensate_delay", &servo::FaultHandlingOptions::compensate_delay)
      .def_readwrite("robust", &servo::FaultHandlingOptions::robust)
      .def_readwrite("robust_min_sigma_px", &servo::FaultHandlingOptions::robust_min_sigma_px)
      .def("validate", &servo::FaultHandlingOptions::validate);
  py::class_<servo::IbvsLawOptions>(m, "IbvsLawOptions")
      .def(py::init<>())
      .def_readwrite("gain", &servo::IbvsLawOptions::lambda)
      .def_readwrite("damping", &servo::IbvsLawOptions::damping)
      .def_readwrite("rank_tolerance", &servo::IbvsLawOptions::rank_tolerance)
      .def_readwrite("max_linear_speed", &servo::IbvsLawOptions::max_linear_speed)
      .def_readwrite("max_angular_speed", &servo::IbvsLawOptions::max_angular_speed);
  py::enum_<servo::Interaction>(m, "Interaction")
      .value("current", servo::Interaction::current)
      .value("desired", servo::Interaction::desired)
      .value("mean", servo::Interaction::mean);
  py::class_<servo::IbvsControllerOptions>(m, "IbvsControllerOptions")
      .def(py::init<>())
      .def_readwrite("law", &servo::IbvsControllerOptions::law)
      .def_readwrite("interaction", &servo::IbvsControllerOptions::interaction)
      .def_readwrite("convergence_px", &servo::IbvsControllerOptions::convergence_px)
      .def_readwrite("min_points", &servo::IbvsControllerOptions::min_points)
      .def_readwrite("max_condition", &servo::IbvsControllerOptions::max_condition)
      .def_readwrite("dt", &servo::IbvsControllerOptions::dt, "the control period (s): the loop runs at it")
      .def_readwrite("faults", &servo::IbvsControllerOptions::faults)
      .def_readwrite("max_linear_acceleration", &servo::IbvsControllerOptions::max_linear_acceleration)
      .def_readwrite("max_angular_acceleration", &servo::IbvsControllerOptions::max_angular_acceleration)
      .def("validate", &servo::IbvsControllerOptions::validate);
}

void bindControllers(py::module_& m) {
  py::class_<servo::ImageReference, std::shared_ptr<servo::ImageReference>>(m, "ImageReference",
                                                                              "What an image-based controller servoes to")
      .def_property_readonly("points", &servo::ImageReference::points)
      .def_property_readonly("end_time", &servo::ImageReference::endTime)
      .def(
          "at",
          [](const servo::ImageReference& r, double t) {
            servo::ImageReferenceSample s;
            const Eigen::Index n = r.points();
            s.s.setZero(2 * n);
            s.s_dot.setZero(2 * n);
            s.rho.setZero(n);
            s.pixels.setZero(2, n);
            r.at(t, s);
            py::dict d;
            d["pixels"] = rows2(s.pixels);
            d["s"] = s.s;
            d["s_dot"] = s.s_dot;
            d["rho"] = s.rho;
            d["w"] = s.w;
            return d;
          },
          py::arg("t"), "the reference at t: pixels (N, 2), normalised s and ds/dt (2N), ranges (N), path parameter w");
  py::class_<servo::FixedImageReference, servo::ImageReference, std::shared_ptr<servo::FixedImageReference>>(
      m, "FixedImageReference", "Regulation to one desired image (teach by showing)")
      .def(py::init([](const camera::CentralCamera& camera, const Eigen::Ref<const RowsX2>& pixels, const Eigen::VectorXd& rho) {
             return std::make_shared<servo::FixedImageReference>(camera, columns2(pixels), rho);
           }),
           py::arg("camera"), py::arg("desired_pixels"), py::arg("ranges"));

  py::class_<servo::EyeInHandController>(m, "EyeInHandController", "A measurement in, a camera twist out")
      .def_property_readonly("period", &servo::EyeInHandController::period)
      .def(
          "update",
          [](servo::EyeInHandController& c, double t, const PointMeasurement& meas) {
            Vector6d v;
            const servo::StepStatus s = c.update(t, meas, v);
            return py::make_tuple(s, v);
          },
          py::arg("t"), py::arg("measurement"), "one period at time t: (StepStatus, twist (6,): v then w, camera frame)")
      .def(
          "update",
          [](servo::EyeInHandController& c, double t, const Eigen::Ref<const RowsX2>& pixels) {
            PointMeasurement meas;
            meas.pixels = columns2(pixels);
            Vector6d v;
            const servo::StepStatus s = c.update(t, meas, v);
            return py::make_tuple(s, v);
          },
          py::arg("t"), py::arg("pixels"), "one period from the pixels (N, 2) alone (a fresh frame, no point lost)");
  py::class_<servo::IbvsController, servo::EyeInHandController>(m, "IbvsController", R"doc(
Image-based visual servoing of any central camera: regulation to a desired image or tracking of a planned
image trajectory with feed-forward, with delay compensation, robust weighting and acceleration limits.)doc")
      .def(py::init<const camera::CentralCamera&, const servo::ImageReference&, const servo::IbvsControllerOptions&>(),
           py::arg("camera"), py::arg("reference"), py::arg("options") = servo::IbvsControllerOptions{},
           py::keep_alive<1, 3>())
      .def_property_readonly("error_px", &servo::IbvsController::errorPx)
      .def_property_readonly("failed_point", &servo::IbvsController::failedPoint)
      .def_property_readonly("measured_points", &servo::IbvsController::measuredPoints)
      .def_property_readonly("weights", &servo::IbvsController::weights)
      .def_property_readonly("rejected_features", &servo::IbvsController::rejectedFeatures)
      .def_property_readonly("swaps_detected", &servo::IbvsController::swapsDetected)
      .def_property_readonly("reference_time", &servo::IbvsController::referenceTime);
}

void bindLoop(py::module_& m) {
  py::class_<servo::EyeInHandRobot, PyRobot>(m, "EyeInHandRobot", R"doc(
The plant of an eye-in-hand loop: subclass it and implement apply_twist(v, dt), the camera twist (v, w) in the
camera frame (ViSP's convention, m/s and rad/s) for one control period of dt seconds; odometry() may return
the camera's pose wMc (4 x 4) as the robot measures it.)doc")
      .def(py::init<>())
      .def("apply_twist", &servo::EyeInHandRobot::applyTwist, py::arg("v"), py::arg("dt"))
      .def("odometry", &servo::EyeInHandRobot::odometry);
  py::class_<servo::PointSource, PyPointSource>(m, "PointSource", R"doc(
The measurement of an eye-in-hand loop: subclass it and implement measure(), returning a PointMeasurement
(or None when nothing could be measured: the loop stops, features lost).)doc")
      .def(py::init<>());
  py::class_<sim::ActuationFaults>(m, "ActuationFaults", "A simulated robot's drive: delay, per-axis limits (0: none)")
      .def(py::init<>())
      .def_readwrite("delay_periods", &sim::ActuationFaults::delay_periods)
      .def_readwrite("max_linear_speed", &sim::ActuationFaults::max_linear_speed)
      .def_readwrite("max_angular_speed", &sim::ActuationFaults::max_angular_speed)
      .def_readwrite("max_linear_acceleration", &sim::ActuationFaults::max_linear_acceleration)
      .def_readwrite("max_angular_acceleration", &sim::ActuationFaults::max_angular_acceleration)
      .def("validate", &sim::ActuationFaults::validate);
  py::class_<SimulatedCameraRobot, servo::EyeInHandRobot>(m, "SimulatedCameraRobot", R"doc(
A simulated free-flying camera (ViSP's vpSimulatorCamera) at pose wMc, integrating each twist over dt, with
the drive's faults (uvs.ActuationFaults: delay, per-axis speed and acceleration limits).)doc")
      .def(py::init<const Eigen::Matrix4d&, double, const sim::ActuationFaults&>(), py::arg("wMc"), py::arg("dt"),
           py::arg("faults") = sim::ActuationFaults{})
      .def_property_readonly("pose", &SimulatedCameraRobot::pose, "wMc, 4 x 4")
      .def_property_readonly("clipped_periods", &SimulatedCameraRobot::clippedPeriods);
  py::class_<ProjectedPoints, servo::PointSource>(m, "ProjectedPoints", R"doc(
The world points (N, 3) a SimulatedCameraRobot sees, projected by the true camera, with uniform pixel noise
of +-noise_px; a point outside the image shrunk by margin_px is lost. The ranges are reported.)doc")
      .def(py::init<const camera::CentralCamera&, const Eigen::Ref<const RowsX3>&, const SimulatedCameraRobot&, double,
                    std::uint64_t, double>(),
           py::arg("camera"), py::arg("world_points"), py::arg("robot"), py::arg("noise_px") = 0.0, py::arg("seed") = 1,
           py::arg("margin_px") = 0.0, py::keep_alive<1, 4>())
      .def("measure",
           [](ProjectedPoints& s) -> py::object {
             PointMeasurement meas;
             if (!s.measure(meas)) return py::none();
             return py::cast(meas);
           })
      .def_property_readonly("truth", &ProjectedPoints::truth, "the noise-free pixels of the last measurement (N, 2)");

  py::class_<sim::Occlusion>(m, "Occlusion", "A feature (0-based) hidden from from_s to to_s (loop time)")
      .def(py::init([](int feature, double from_s, double to_s) { return sim::Occlusion{feature, from_s, to_s}; }),
           py::arg("feature"), py::arg("from_s"), py::arg("to_s"));
  py::class_<sim::MeasurementFaults>(m, "MeasurementFaults", "What a real camera's measurement meets")
      .def(py::init<>())
      .def_readwrite("latency_periods", &sim::MeasurementFaults::latency_periods)
      .def_readwrite("drop_rate", &sim::MeasurementFaults::drop_rate)
      .def_readwrite("outlier_rate", &sim::MeasurementFaults::outlier_rate)
      .def_readwrite("outlier_min_px", &sim::MeasurementFaults::outlier_min_px)
      .def_readwrite("outlier_max_px", &sim::MeasurementFaults::outlier_max_px)
      .def_readwrite("swap_rate", &sim::MeasurementFaults::swap_rate)
      .def_readwrite("occlusions", &sim::MeasurementFaults::occlusions)
      .def("validate", &sim::MeasurementFaults::validate);
  py::class_<sim::FaultyPointSource, servo::PointSource>(m, "FaultyPointSource", R"doc(
Any point source (the library's or one written in Python) with a camera's faults: latency, dropped frames,
wrong detections, swaps, occlusions, every draw from the seed.)doc")
      .def(py::init<servo::PointSource&, const sim::MeasurementFaults&, double, std::uint64_t, int>(), py::arg("inner"),
           py::arg("faults"), py::arg("dt"), py::arg("seed") = 1, py::arg("images") = 1, py::keep_alive<1, 2>())
      .def("measure",
           [](sim::FaultyPointSource& s) -> py::object {
             PointMeasurement meas;
             if (!s.measure(meas)) return py::none();
             return py::cast(meas);
           })
      .def_property_readonly("dropped", &sim::FaultyPointSource::dropped)
      .def_property_readonly("outliers", &sim::FaultyPointSource::outliers)
      .def_property_readonly("swaps", &sim::FaultyPointSource::swaps);

  py::enum_<servo::LoopStop>(m, "LoopStop")
      .value("converged", servo::LoopStop::converged)
      .value("controller_failed", servo::LoopStop::controller_failed)
      .value("features_lost", servo::LoopStop::features_lost)
      .value("iteration_limit", servo::LoopStop::iteration_limit)
      .value("time_limit", servo::LoopStop::time_limit);
  py::class_<servo::EyeInHandLoopLimits>(m, "EyeInHandLoopLimits")
      .def(py::init([](int max_iterations, double max_time_s) {
             servo::EyeInHandLoopLimits l;
             l.max_iterations = max_iterations;
             l.max_time_s = max_time_s;
             return l;
           }),
           py::arg("max_iterations") = std::numeric_limits<int>::max(),
           py::arg("max_time_s") = std::numeric_limits<double>::infinity())
      .def_readwrite("max_iterations", &servo::EyeInHandLoopLimits::max_iterations)
      .def_readwrite("max_time_s", &servo::EyeInHandLoopLimits::max_time_s);
  py::class_<servo::EyeInHandPeriod>(m, "EyeInHandPeriod", "one period, as the loop's observer sees it")
      .def_readonly("k", &servo::EyeInHandPeriod::k)
      .def_readonly("t", &servo::EyeInHandPeriod::t)
      .def_readonly("command", &servo::EyeInHandPeriod::command)
      .def_readonly("last", &servo::EyeInHandPeriod::last)
      .def_property_readonly("pixels", [](const servo::EyeInHandPeriod& p) { return rows2(p.measurement->pixels); });
  py::class_<servo::EyeInHandLoopEnd>(m, "EyeInHandLoopEnd")
      .def_readonly("stop", &servo::EyeInHandLoopEnd::stop)
      .def_readonly("controller", &servo::EyeInHandLoopEnd::controller)
      .def_readonly("iterations", &servo::EyeInHandLoopEnd::iterations)
      .def_readonly("last_period", &servo::EyeInHandLoopEnd::last_period)
      .def_readonly("t", &servo::EyeInHandLoopEnd::t)
      .def_readonly("lost", &servo::EyeInHandLoopEnd::lost);
  m.def("run_eye_in_hand_loop", &servo::runEyeInHandLoop, py::arg("robot"), py::arg("source"), py::arg("controller"),
        py::arg("limits") = servo::EyeInHandLoopLimits{}, py::arg("observer") = servo::EyeInHandObserver{},
        py::call_guard<py::gil_scoped_release>(), R"doc(
Runs the loop at the controller's period: measures, asks the controller, applies the twist, until the
controller converges or stops, a point is lost or a limit is reached; observer(period) sees every period.)doc");
}

}  // namespace

void bindServo(py::module_& m) {
  bindStatus(m);
  bindMeasurement(m);
  bindOptions(m);
  bindControllers(m);
  bindLoop(m);
}

}  // namespace uvs::python
