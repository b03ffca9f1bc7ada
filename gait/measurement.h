// What the trot controller knows of the robot's state: the measurement it reads each tick.
//
// This is the seam between the plant (ground truth) and the controller. Today it is exact:
// MeasureRobot copies the plant's current state, which Plant::Step left realized, so filling
// it costs no realization. Sensor noise, latency or a state estimator go here later: anything
// that fills a RobotMeasurement can drive the controller. The controller still keeps a
// dynamics model (the Plant's Simbody model queries: inverse dynamics, foot Jacobians, in
// plant/statics.h); that model is evaluated at the plant's state, which equals the
// measurement only while the measurement is exact.
#pragma once

#include <array>

#include "gait/leg_kinematics.h"
#include "plant/plant.h"

namespace gaitlab {

struct RobotMeasurement {
  double time = 0;                  ///< s, plant time of the sample
  SimTK::Vector q, qd;              ///< rad (m), rad/s (m/s): joint positions and rates, plant joint order
  SimTK::Transform X_GB;            ///< trunk pose in G: orientation (IMU) and position (m; the height
                                    ///< hold reads p_z, e.g. from leg odometry on a real robot)
  SimTK::SpatialVec V_GB;           ///< trunk (angular rad/s, linear m/s) velocity in G: gyro and
                                    ///< velocity estimate (the speed and height terms read the linear part)
  Rpy rpy;                          ///< rad, trunk roll, pitch, yaw of X_GB.R()
  std::array<bool, kNumLegs> contact{};  ///< per leg: foot in contact with a normal force above the threshold
  /// The ground under the trunk (a terrain map, as a perceptive robot keeps one): its height
  /// (m) and gradient at the base's (x, y); 0 on the default plane. The height hold reads the
  /// trunk's height and vertical rate relative to it.
  double ground_height = 0, ground_dhdx = 0, ground_dhdy = 0;
};

/// Fills `m` from the plant's current state, exactly (no realization): contact[i] is true when
/// the foot of leg i touches the ground with a normal force above `contact_force` (N).
void MeasureRobot(const Plant& plant, const Legs& legs, double contact_force, RobotMeasurement* m);

}  // namespace gaitlab
