// The trot policy: what PI2 learns. The WCPG set {H, L, d, f, V} and the GAIN set (Von Mises
// weights of the phase-scheduled KP/KD per joint group and the trunk roll/pitch PD gains).
//
// Default policy for a speed (no tuning per speed or per robot): the RCF running-trot profile
// (gait/wcpg.h RcfTrotParams) and the RCF joint and trunk gains, scaled from HyQ to the robot
// by dimensional analysis with its mass m and leg height l (hip-to-foot height at the home
// pose): lengths (H, origins) scale with l / l_HyQ, frequencies with sqrt(l_HyQ / l) (equal
// Froude number), joint stiffness with m l / (m_HyQ l_HyQ) (equal static joint sag), joint
// damping with that times sqrt(l / l_HyQ) (equal damping ratio), trunk gains with m w^2 /
// (m_HyQ w_HyQ^2) (w = half the lateral foot spread). For HyQ every factor is 1.
#pragma once

#include <string>

#include "gait/leg_kinematics.h"
#include "gait/von_mises.h"
#include "gait/wcpg.h"
#include "lib/config.h"
#include "plant/robot_model.h"

namespace gaitlab {

struct TrotPolicy {
  WcpgParams wcpg;
  GainPolicy gains;

  Json ToJsonValue() const;
  /// Reads {"wcpg": {...}, "gains": {...}}; missing fields keep the values already in *this.
  void FromJsonValue(const Json& j, const std::string& source);
  void Save(const std::string& path) const;  ///< atomic
  static TrotPolicy Load(const std::string& path, const TrotPolicy& defaults);
};

/// kg, HyQ's total mass (data/robots/hyq/hyq.urdf): the reference the default policy and the
/// TrotParams gains were tuned at, and the scale they are carried to other robots by.
constexpr double kHyqMass = 84.756;

/// Scale factors from HyQ to a robot (all 1 for HyQ).
struct RobotScale {
  double length = 1, frequency = 1, stiffness = 1, damping = 1, trunk = 1;
};
RobotScale ScaleFromHyq(const RobotModel& model, const Legs& legs);

/// The RCF default policy at `speed` (m/s), scaled to the robot.
TrotPolicy DefaultTrotPolicy(const RobotModel& model, const Legs& legs, double speed, int n_bases = 8);

}  // namespace gaitlab
