// The base's pose and twist from the robot's own sensors: an error-state EKF of the Bloesch et al. 2012 / Pronto
// (Camurri et al. 2020) family, run in the 1 kHz tick.
//   Prediction: the trunk IMU (specific force f, angular rate w) with bias states:
//     R <- R exp((w - b_g) dt),  v <- v + (R (f - b_a) + g) dt,  p <- p + v dt       (world: REP-103, z up)
//   Update: leg odometry. A stance foot's contact point does not move (the spherical foot rolls), so each foot in
//     contact measures the base velocity
//     v = w_foot x (r_foot z) - w_world x (p_foot - p_base) - J_l qd_l   (J_l: the foot centre's world Jacobian
//     w.r.t. its leg; w_foot = w_world + Jr_l qd_l, the shank's angular velocity; r_foot its radius)
//   as Pronto's leg odometry does; a foot whose measurement disagrees with the prediction beyond a chi-square
//   gate is taken as slipping and dropped from this tick's update.
//   Height: a stance foot's centre stays at an anchor (the floor's height with flat_ground), so each stance foot
//   measures the base's height, p_z = anchor - (R r)_z; the anchors correct neither the attitude nor the yaw.
// Error state (15): position, velocity, attitude (world frame, R = exp([dtheta]x) R_hat), gyro bias, accel bias.
// Horizontal position and yaw are not observable from these sensors: the position drifts with the odometry's
// errors; the yaw's gain is zeroed in every update, so it drifts with the gyro's alone.
// Allocation-free; fixed sizes.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/io.h"
#include "robot/estimation/contact_estimator.h"
#include "robot/model/robot_model.h"

namespace sag::estimation {

struct BaseEstimatorParams {
  // IMU noise as continuous densities and bias random walks (a tactical-grade MEMS unit by default).
  double gyro_noise = 1e-3;         // [rad/s/sqrt(Hz)]
  double accel_noise = 2e-2;        // [m/s^2/sqrt(Hz)]
  double gyro_bias_walk = 1e-5;     // [rad/s^2/sqrt(Hz)]
  double accel_bias_walk = 1e-4;    // [m/s^3/sqrt(Hz)]
  double position_walk = 0.01;      // [m/sqrt(s)]
  double leg_velocity_sigma = 0.125; // one stance foot's velocity measurement, per axis [m/s]
  double foot_height_sigma = 0.005;
  bool flat_ground = true;          // the feet stand on one flat floor (the scenes' floor)
  int anchor_delay_ticks = 30;      // the anchor is taken this long after the touchdown [ticks]
  int velocity_delay_ticks = 40;    // a stance foot measures the velocity from this long after its touchdown [ticks]
  double slip_gate = 16.27;         // chi-square, 3 dof, 0.1%: beyond, the foot is taken as slipping ...
  double slip_sigma = 0.05;         // ... against one tick's noise of a still foot's velocity, per axis [m/s]
  // Initial uncertainty.
  double init_attitude_sigma_rad = 0.01, init_velocity_sigma = 0.05, init_gyro_bias_sigma = 1e-5,
         init_accel_bias_sigma = 0.01;
};

struct BaseEstimate {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();                  // trunk origin, odometry frame [m]
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();       // odometry <- trunk
  Eigen::Vector3d linvel_world = Eigen::Vector3d::Zero();         // [m/s]
  Eigen::Vector3d angvel_body = Eigen::Vector3d::Zero();          // the gyro less its bias, trunk frame [rad/s]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero(), accel_bias = Eigen::Vector3d::Zero();
  int feet_used = 0;     // stance feet in this tick's update
  int feet_slipping = 0; // stance feet dropped by the gate at this tick
};

class BaseEstimator {
 public:
  using Vector15 = Eigen::Matrix<double, 15, 1>;
  using Matrix15 = Eigen::Matrix<double, 15, 15>;

  explicit BaseEstimator(const BaseEstimatorParams& p = {});
  // Starts the odometry at this pose and twist (start_alignment.h: the pose the robot stands at).
  void reset(const Eigen::Vector3d& pos, const Eigen::Quaterniond& quat, const Eigen::Vector3d& linvel_world,
             const Eigen::Vector3d& angvel_body = Eigen::Vector3d::Zero());
  bool initialised() const { return initialised_; }
  // (IMU reading, tick period) => the predicted state.
  void predict(const ImuReading& imu, double dt);
  // (model updated with the predicted state, encoders' velocities, feet in contact) => the corrected state.
  void update(const RobotModel& model, const JointVector& qd, const ContactEstimator& feet);
  const BaseEstimate& estimate() const { return x_; }
  const Matrix15& covariance() const { return P_; }

 private:
  void correct(const Vector15& dx);
  void holdHeight(int leg, double rel_z);
  template <int M>
  void apply(const Eigen::Matrix<double, M, 15>& H, const Eigen::Matrix<double, M, 1>& y,
             const Eigen::Matrix<double, M, M>& Rm, bool tilt);

  BaseEstimatorParams p_;
  BaseEstimate x_;
  Matrix15 P_ = Matrix15::Zero();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();  // the last IMU angular rate, trunk frame
  std::array<double, kNumLegs> anchor_z_{};    // each stance foot's centre height at its touchdown [m]
  std::array<bool, kNumLegs> anchored_{};
  std::array<int, kNumLegs> stance_ticks_{};   // ticks since the touchdown (or the slip)
  double ground_z_ = 0;       // the floor's height under the first anchored foot (flat_ground) [m]
  bool ground_known_ = false;
  bool initialised_ = false;
};

}  // namespace sag::estimation
