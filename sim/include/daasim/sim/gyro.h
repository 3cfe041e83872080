#pragma once
// A three-axis MEMS rate gyro on the camera mount: it senses the camera's rotation
// (airframe attitude, turbulence and mount jitter together) in the camera frame
// (x right, y down, z forward), and the stabilisation stage integrates its samples into
// the rotation between two frames.
//
// Per sample n at t_n = n / sample_rate_hz, per axis:
//   w_meas = q · round(((1 + s) · w_true(t_n − time_offset_s) + b_n + noise_n) / q)
// with s a fixed scale-factor error (N(0, scale_factor_sigma) per axis, drawn once), b_n a
// bias that starts at N(0, bias_sigma_dps) and random-walks by
// bias_random_walk_dps_per_sqrt_s · sqrt(dt), white noise of noise_density · sqrt(rate),
// and quantum q. The true rate is piecewise constant between frames (the rotation from
// frame k−1 to frame k at constant angular velocity): the simulation knows poses only at
// frame times. The defaults are a Bosch BMI088-class flight-controller gyro (docs/sim.md,
// "Gyro"): 400 Hz, 0.014 °/s/√Hz, ±2000 °/s on 16 bits (0.061 °/s), 1 % scale factor,
// 0.1 °/s bias after a start-up calibration, 2.5 ms latency.

#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "daasim/core/rng.h"
#include "daasim/core/rotation.h"

namespace daasim::sim {

struct GyroConfig {
  double sample_rate_hz = 400;
  double noise_density_dps_per_sqrt_hz = 0.014;
  double bias_sigma_dps = 0.1;
  double bias_random_walk_dps_per_sqrt_s = 0.0005;
  double scale_factor_sigma = 0.01;
  double time_offset_s = 0.0025;  // latency: a sample stamped t measured the rate at t − this
  double quantum_dps = 2000.0 / 32768.0;  // 0: no quantisation
  // false: no samples are drawn and the "measurement" is the true rotation — for runs that
  // read no gyro (the closed loop's kinematic runs), where 400 Hz of noise draws would be
  // most of the cost.
  bool simulated = true;

  // A perfect gyro: every error term zero (the sample rate stays).
  static GyroConfig Perfect();
  // frame_rate_hz: the latency must stay under one frame interval.
  void Validate(double frame_rate_hz, std::string_view where = "GyroConfig") const;
};

class Gyro {
 public:
  Gyro(const GyroConfig& config, double frame_rate_hz, uint64_t seed);

  // Frame k's camera orientation R_WC. Returns the measured rotation from frame k−1's
  // camera to frame k's, R_prev_cur (maps vectors in the current camera frame into the
  // previous one), integrated from the samples stamped up to frame k's time. Frames come
  // in order; at frame 0, or when k does not follow the last frame measured, there is no
  // interval to integrate: the gyro restarts there and gives nullopt.
  std::optional<Eigen::Matrix3d> Measure(int k, const Eigen::Matrix3d& R_WC);
  void Reset();

 private:
  // The sample stamped t_s while the current frame interval starts at interval_start_s.
  Eigen::Vector3d Sample(double t_s, double interval_start_s);

  GyroConfig config_;
  double frame_dt_s_;
  uint64_t seed_;
  Rng rng_;
  Eigen::Vector3d scale_ = Eigen::Vector3d::Zero(), bias_rad_s_ = Eigen::Vector3d::Zero();
  int last_frame_ = -1;
  Eigen::Matrix3d R_WC_prev_ = Eigen::Matrix3d::Identity();
  // True body rates (rad/s, camera frame) over the current and the previous frame
  // interval: a latency reaches back into the previous one.
  Eigen::Vector3d rate_cur_ = Eigen::Vector3d::Zero(), rate_prev_ = Eigen::Vector3d::Zero();
  long next_sample_ = 1;  // index of the next sample to draw
  Eigen::Vector3d last_sample_ = Eigen::Vector3d::Zero();
};

}  // namespace daasim::sim
