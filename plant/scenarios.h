// Passive contact scenarios (rest, drop, slope) for any URDF with contact spheres, and the
// joint hold used to keep an articulated robot in its home posture while it stands. The hold
// is a test fixture, not a controller: it needs only the plant, and the scenarios, the
// benchmarks and the trot run's settle phase (gait/trot_sim.h) use it to stand a robot up.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plant/plant.h"
#include "plant/statics.h"

namespace gaitlab {

/// Joint PD about a reference posture plus a constant feed-forward:
/// tau = tau_ff + kp (q_ref - q) - kd qdot (per joint gains).
struct JointHold {
  SimTK::Vector q_ref, tau_ff, kp, kd;
  SimTK::Vector Torques(const Plant& plant) const;
  /// The same from joint positions and rates (for another simulator's state, bench --compare mujoco).
  SimTK::Vector Torques(const SimTK::Vector& q, const SimTK::Vector& qd) const;
};

/// Gains for holding a posture, scaled from the robot: kp = 0.5 m g l (Nm/rad), kd = kp / 40
/// (Nm s/rad), with m the total mass and l the mean hip-to-foot distance in the home pose.
/// For HyQ (84.8 kg, l ~ 0.6 m) this gives ~250 Nm/rad and ~6 Nm s/rad, the RCF range.
void ScaledHoldGains(const Plant& plant, double* kp, double* kd);

/// Puts the plant in its home posture on the ground (lowest sphere touching with `clearance`,
/// m) and returns a hold with gravity compensation for standing on all feet.
/// `posture` (plant joint order) replaces the home pose when given.
JointHold StandOnGround(Plant& plant, double clearance = 0.0, const SimTK::Vector* posture = nullptr);

/// Puts a floating robot standing on its feet (placed as StandOnGround does) into static
/// equilibrium: sunk to the Hertz depth of its static load and with every foot's friction
/// anchor pre-loaded with its static ground force (SolveStaticStance), so that "released at
/// rest" means at rest in equilibrium — no drop into the ground, no tangential spring to load.
/// Sliding still starts wherever the static solution needs more than mu_s F_n.
void SettleAtStaticEquilibrium(Plant& plant);

struct FootLoad {
  std::string link;
  double normal_force = 0;  ///< N
  double penetration = 0;   ///< m
};

struct RestResult {
  double weight = 0;              ///< N, m g
  double total_normal_force = 0;  ///< N, sum over feet at the end
  std::vector<FootLoad> feet;
  bool settled = false;           ///< base speed < 1 mm/s and no foot sliding at the end
  double base_speed = 0;          ///< m/s at the end
  double height_drift = 0;        ///< m/s, mean base height rate over the last half
  StepResult status;
};
/// Robot in its home posture (held by JointHold) released on flat or sloped ground.
RestResult RunRest(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration = 2.0);

struct DropResult {
  std::vector<double> apex_heights;  ///< m, clearance of the lowest sphere at each apex after a bounce
  double restitution = 0;            ///< sqrt(first apex / drop height)
  double max_energy_increase = 0;    ///< J, largest rise of mechanical energy over one tick
  StepResult status;
};
/// Released from rest with the lowest sphere `height` m above the ground.
DropResult RunDrop(std::shared_ptr<const RobotModel> model, const PlantParams& params, double height,
                   double duration = 2.0);

struct SlopeResult {
  double angle = 0;              ///< rad
  double slide_distance = 0;     ///< m, down the slope, start to end
  double mean_acceleration = 0;  ///< m/s^2 down the slope (least-squares over the run after 0.1 s)
  StepResult status;
};
/// Released at rest in static equilibrium (SettleAtStaticEquilibrium), its base tilted with the
/// ground so that every foot touches, on ground inclined by params.ground.slope.
SlopeResult RunSlope(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration = 2.0);

}  // namespace gaitlab
