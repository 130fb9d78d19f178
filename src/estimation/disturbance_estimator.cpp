#include "dockmpc/estimator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>
#include <vector>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"
#include "command_limits.hpp"
#include "dockmpc/model/dynamics_derivatives.hpp"
#include "prediction.hpp"

namespace dockmpc {

bool EstimatorOptions::IsValid(std::string* error) const {
  constexpr double kDegree = std::numbers::pi / 180.0;
  // Each field under its scenario name, with the factor that turns the value into that unit.
  const std::tuple<const char*, double, double> positive[] = {
      {"estimator.position_std_m", position_std, 1.0},
      {"estimator.heading_std_deg", heading_std, 1.0 / kDegree},
      {"estimator.speed_std_m_s", speed_std, 1.0},
      {"estimator.yaw_rate_std_deg_s", yaw_rate_std, 1.0 / kDegree},
      {"estimator.angle_std_deg", angle_std, 1.0 / kDegree},
      {"estimator.acceleration_std", acceleration_std, 1.0},
      {"estimator.yaw_acceleration_std", yaw_acceleration_std, 1.0},
      {"estimator.angle_rate_std", angle_rate_std, 1.0},
      {"estimator.bias_force_std_n", bias_force_std, 1.0},
      {"estimator.bias_moment_std_nm", bias_moment_std, 1.0},
      {"estimator.initial_bias_force_std_n", initial_bias_force_std, 1.0},
      {"estimator.initial_bias_moment_std_nm", initial_bias_moment_std, 1.0},
      {"estimator.max_gap_s", max_gap_s, 1.0}};
  if (!(model_uncertainty >= 0.0) || !std::isfinite(model_uncertainty)) {
    if (error) *error = "estimator.model_uncertainty: must be finite and >= 0, got " + format_number(model_uncertainty);
    return false;
  }
  for (const auto& [field, value, unit] : positive) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      if (error) *error = std::string(field) + ": must be finite and > 0, got " + format_number(value * unit);
      return false;
    }
  }
  return true;
}

namespace {

constexpr int kBiasSize = 3;
constexpr int kMaxFilterStates = kMaxStates + kBiasSize;
using FilterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxFilterStates, 1>;
using FilterMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFilterStates, kMaxFilterStates>;
using MeasurementMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;
using GainMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFilterStates, kMaxStates>;

const EstimatorOptions& checked(const EstimatorOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  return options;
}

}  // namespace

struct DisturbanceEstimator::Implementation {
  Implementation(const VesselParameters& vessel, const EstimatorOptions& o)
      : options(checked(o)),
        model(vessel),
        nx(model.state_size()),
        nz(nx + kBiasSize),
        status(model.thruster_count(), ThrusterStatus::kWorking),
        state(Eigen::VectorXd::Zero(nx)),
        covariance(Eigen::MatrixXd::Zero(nz, nz)) {
    filter_state.setZero(nz);
    filter_covariance.setZero(nz, nz);
    measurement_noise.setZero(nx);
    process_noise.setZero(nz);
    measurement_noise.head<3>() << o.position_std, o.position_std, o.heading_std;
    measurement_noise.segment<3>(kSurge) << o.speed_std, o.speed_std, o.yaw_rate_std;
    measurement_noise.tail(model.azimuth_count()).setConstant(o.angle_std);
    measurement_noise = measurement_noise.cwiseAbs2();
    process_noise.segment<3>(kSurge) << o.acceleration_std, o.acceleration_std, o.yaw_acceleration_std;
    process_noise.segment(kFirstAngle, model.azimuth_count()).setConstant(o.angle_rate_std);
    process_noise.tail<3>() << o.bias_force_std, o.bias_force_std, o.bias_moment_std;
    process_noise = process_noise.cwiseAbs2();
  }

  // Starts at the measurement; b and its uncertainty are kept after the first start.
  void restart(double time, const Eigen::VectorXd& measurement) {
    const FilterMatrix bias_block = filter_covariance.bottomRightCorner<3, 3>();
    filter_covariance.setZero(nz, nz);
    filter_covariance.diagonal().head(nx) = measurement_noise;
    if (has_started) {
      filter_covariance.bottomRightCorner<3, 3>() = bias_block;
    } else {
      filter_state.tail<3>().setZero();
      const double f = options.initial_bias_force_std, m = options.initial_bias_moment_std;
      filter_covariance.diagonal().tail<3>() << f * f, f * f, m * m;
    }
    filter_state.head(nx) = measurement;
    last_time = time;
    has_started = initialised = true;
  }

  // The command as the plant applies it, failed thrusters included (internal::applied_force, applied_rate).
  void held_control(const Command& held, ControlVector<double>& u) const {
    u.setZero(model.control_size());
    for (int i = 0; i < model.thruster_count(); ++i)
      if (i < held.forces.size()) u(model.force_control(i)) = internal::applied_force(model, i, held.forces(i), status[i]);
    for (int a = 0; a < model.azimuth_count(); ++a)
      if (a < held.azimuth_rates.size())
        u(model.rate_control(a)) =
            internal::applied_rate(model, a, held.azimuth_rates(a), status[model.azimuth_thruster(a)]);
  }

  // x and P over `duration` under u: RK4 for the mean, F = I + h A for the covariance, with
  // A the analytic Jacobian of [f(x, u, b); 0] (dynamics_jacobian and disturbance_jacobian); the
// mean by the advanced step's predict_state, one sub-step at a time.
  void predict(double duration, const ControlVector<double>& u) {
    const int steps = internal::substep_count(duration, 0.1);
    const double h = duration / steps;
    StateMatrix dfdx;
    StateByControl dfdu;
    FilterMatrix transition(nz, nz);
    for (int step = 0; step < steps; ++step) {
      const StateVector<double> x = filter_state.head(nx);
      const Eigen::Vector3d bias = filter_state.tail<3>();
      dynamics_jacobian(model, x, u, bias, dfdx, dfdu);
      transition.setIdentity(nz, nz);
      transition.topLeftCorner(nx, nx) += h * dfdx;
      transition.block(kSurge, nx, 3, 3) = disturbance_jacobian(model, x(kHeading), h);
      filter_state.head(nx) = internal::predict_state(model, x, u, h, bias, h);
      filter_covariance = transition * filter_covariance * transition.transpose();
      filter_covariance.diagonal() += h * process_noise;
      // The model's own uncertainty: its thrust and damping accelerations are known only to a
      // fraction, so the larger they are the less an innovation says about b.
      const Eigen::Vector3d thrust = model.inverse_mass() * model.thrust(x, u);
      const Eigen::Vector3d damping = model.inverse_mass() * model.damping() * x.segment<3>(kSurge);
      const Eigen::Vector3d uncertain = options.model_uncertainty * (thrust.cwiseAbs() + damping.cwiseAbs());
      filter_covariance.diagonal().segment<3>(kSurge) += h * uncertain.cwiseAbs2();
    }
  }

  // The Kalman correction with H = [I 0], in Joseph form (keeps P symmetric positive definite).
  void correct(const Eigen::VectorXd& measurement) {
    FilterVector innovation = measurement - filter_state.head(nx);
    innovation(kHeading) = wrap_heading(innovation(kHeading));
    MeasurementMatrix innovation_covariance = filter_covariance.topLeftCorner(nx, nx);
    innovation_covariance.diagonal() += measurement_noise;
    const Eigen::LLT<MeasurementMatrix> factor(innovation_covariance);
    if (factor.info() != Eigen::Success) return;
    const GainMatrix gain = factor.solve(filter_covariance.topRows(nx)).transpose();
    filter_state += gain * innovation.head(nx);
    FilterMatrix keep = FilterMatrix::Identity(nz, nz);
    keep.leftCols(nx) -= gain;
    filter_covariance = keep * filter_covariance * keep.transpose();
    filter_covariance.noalias() += gain * measurement_noise.asDiagonal() * gain.transpose();
    filter_covariance = 0.5 * (filter_covariance + filter_covariance.transpose()).eval();
  }

  EstimatorOptions options;
  VesselModel model;
  int nx, nz;
  std::vector<ThrusterStatus> status;
  FilterVector filter_state, measurement_noise, process_noise;
  FilterMatrix filter_covariance;
  bool initialised = false, has_started = false;
  double last_time = 0.0;
  // What the accessors return, copied after each update (no allocation: sizes are fixed).
  Eigen::VectorXd state;
  Eigen::MatrixXd covariance;
};

DisturbanceEstimator::DisturbanceEstimator(const VesselParameters& vessel, const EstimatorOptions& options)
    : implementation_(std::make_unique<Implementation>(vessel, options)) {}
DisturbanceEstimator::~DisturbanceEstimator() = default;

bool DisturbanceEstimator::update(double time, const Eigen::VectorXd& measurement, const Command& held) {
  Implementation& im = *implementation_;
  if (!std::isfinite(time) || measurement.size() != im.nx || !measurement.allFinite()) return false;
  const double elapsed = time - im.last_time;
  if (!im.initialised || elapsed < 0.0 || elapsed > im.options.max_gap_s) {
    im.restart(time, measurement);
  } else {
    if (elapsed > 0.0) {
      ControlVector<double> u(im.model.control_size());
      im.held_control(held, u);
      im.predict(elapsed, u);
    }
    im.correct(measurement);
    im.last_time = time;
  }
  im.state = im.filter_state.head(im.nx);
  im.covariance = im.filter_covariance;
  return true;
}

void DisturbanceEstimator::reset() {
  implementation_->initialised = implementation_->has_started = false;
  implementation_->filter_state.setZero();
}

void DisturbanceEstimator::set_thruster_status(int thruster, ThrusterStatus status) {
  if (thruster >= 0 && thruster < implementation_->model.thruster_count()) implementation_->status[thruster] = status;
}

bool DisturbanceEstimator::initialised() const { return implementation_->initialised; }
const Eigen::VectorXd& DisturbanceEstimator::state() const { return implementation_->state; }
Eigen::Vector3d DisturbanceEstimator::disturbance() const { return implementation_->filter_state.tail<3>(); }
const Eigen::MatrixXd& DisturbanceEstimator::covariance() const { return implementation_->covariance; }

}  // namespace dockmpc
