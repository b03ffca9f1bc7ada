// The trot policy: what PI2 learns. The WCPG set {H, L, d, f, V} and the GAIN set (Von Mises
// weights of the phase-scheduled KP/KD per joint group and the trunk roll/pitch PD gains).
//
// Default policy for a speed (no tuning per speed or per robot): the RCF running-trot profile
// (gait/wcpg.h RcfTrotParams) and the RCF joint and trunk gains, carried from HyQ to the robot
// by dynamic similarity (the rules and their derivation: gait/robot_defaults.h).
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
/// m, HyQ's leg height (HAA joint to foot centre, vertically, at the home pose) and half lateral
/// foot spread: the 4-digit reference figures HyQ's shipped table was learned with.
constexpr double kRefLegHeight = 0.5739;
constexpr double kRefHalfWidth = 0.3233;

/// The WCPG origin of each leg (m, in the base frame), in leg order: the home-pose foot
/// position, lifted toward the hip where the home pose stretches the leg beyond 80% of its reach
/// (e.g. ANYmal's all-zero pose) so that the HFE-to-foot distance is 75% of the reach.
std::array<Eigen::Vector3d, kNumLegs> StartFootPositions(const Legs& legs);

/// Scale factors from HyQ to a robot (all 1 for HyQ); λ (length) from the home pose.
/// The rules and their derivation: gait/robot_defaults.h.
struct RobotScale {
  double length = 1, frequency = 1;
  double stiffness = 1, damping = 1;  ///< joint KP and KD: μλ, μλ√λ
  double trunk = 1;                   ///< trunk roll/pitch KP: μ (w / w_HyQ)² / λ (KD × trunk × √λ)
};
RobotScale ScaleFromHyq(const RobotModel& model, const Legs& legs);

/// The RCF default policy at `speed` (m/s), scaled to the robot: the RCF schedule is read at
/// HyQ's speed of the same Froude number, speed / √λ (λ = RobotScale::length to 3 significant
/// figures), then H × λ, f × 1/√λ, V = speed and L = V d / f.
TrotPolicy DefaultTrotPolicy(const RobotModel& model, const Legs& legs, double speed, int n_bases = 8);

}  // namespace gaitlab
