// The trot controller (Pontón 2014 §II, on the RCF of Barasuol 2013), one call per control tick:
//
//   1. WCPG: per leg a half-ellipse swing and a straight stance line at ground speed, relative to
//      the leg's origin (its home-pose foot position), in the horizontal frame H.
//   2. Inverse kinematics: foot targets in the base frame -> qd, qd_dot, qd_ddot per leg.
//   3. Impedance + inverse dynamics:
//        tau = InvDyn(q, qdot, qdd_d) + KP(phase) (qd - q) + KD(phase) (qd_dot - qdot),
//      InvDyn floating-base: the trunk's load is distributed over the stance feet (minimum-norm
//      ground forces; a least-squares fit with moments weighed as force × trot.wrench_length
//      where the feet cannot meet it) and mapped through the foot Jacobians; the legs' own
//      dynamics from Simbody (plant/statics.h SolveStanceDynamics, the controller's dynamics model).
//   4. Trunk stabilisation: a roll/pitch PD (GAIN set), plus yaw, height and forward-speed
//      terms (TrotParams), as a desired trunk wrench that the same force distribution realises
//      through the stance legs only, so the foot trajectories are not disturbed.  The forward
//      term is the RCF's damping toward V, kd_speed (V − v), and, with trot.speed_loop, its
//      integral kd_speed / speed_loop_time × ∫ (v_c − v) dt toward the commanded speed v_c
//      (SetSpeedCommand), capped at speed_loop_limit × the weight.  The damping alone needs a
//      standing shortfall to push with — every stride loses forward momentum at touch-down and
//      in the compliant stance, so the RCF default runs 8–15% slow on HyQ, ANYmal B and Solo12 —
//      the integral supplies that mean push (≈ 70 N on HyQ at 1 m/s) with no shortfall.  It is
//      off by default: PI2 learned worse policies at low speeds with it (README, "Speed loop"),
//      and the shipped gait tables were learned without it.
//   5. Phase estimation: an adaptive frequency oscillator on the roll angle with phase resetting
//      at touch-down schedules the gains (or the WCPG's own phase, `trot.gain_phase = wcpg`).
//
// The controller sees the robot through a RobotMeasurement (gait/measurement.h: joint q, q̇,
// trunk pose and velocity, contact flags) and queries the plant's Simbody model only as its
// dynamics model (inverse dynamics, Jacobians). Compute(plant) fills the measurement exactly
// from the plant, with no realization of its own.
//
// Tuning guide (TrotParams): the trot falls over sideways -> raise trunk roll gains (GAIN set);
// the trunk sags -> raise kp_height; speed lags the command -> speed_loop = true, or raise kd_speed;
// with the loop the speed oscillates -> lengthen speed_loop_time; the start is violent -> lengthen
// speed_ramp.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "gait/leg_kinematics.h"
#include "gait/measurement.h"
#include "gait/phase_estimator.h"
#include "gait/trot_policy.h"
#include "plant/plant.h"
#include "plant/statics.h"

namespace gaitlab {

/// The phase that schedules the impedance gains (TrotParams::gain_phase, parsed once).
enum class GainPhase { kEstimator, kWcpg };
/// "estimator" | "wcpg" -> *out; false for any other name.
bool ParseGainPhase(const std::string& name, GainPhase* out);

/// Controller settings beside the policy. Field docs (units, meaning): VisitFields, which
/// --help and errors print.
struct TrotParams {
  double speed_ramp = 1.0;
  double kp_height = 3000.0;
  double kd_height = 300.0;
  double kd_speed = 300.0;
  bool speed_loop = false;
  double speed_loop_time = 0.5;
  double speed_loop_limit = 0.2;
  double kp_yaw = 100.0;
  double kd_yaw = 100.0;
  double wrench_length = 1.0;
  double contact_force = 20.0;
  std::string gain_phase = "estimator";  // parsed once by the controller (GainPhase)
  double max_foot_accel = 50.0;
  double kinematic_adjustment = 0.0;
  bool inverse_dynamics = true;
  PhaseEstimatorParams estimator;  // derived per robot (gait/robot_defaults.h); not a --set group
  template <class V>
  void VisitFields(V& v) {
    v("speed_ramp", speed_ramp, "s, ramp of WCPG step length and speed from 0 at the start");
    v("kp_height", kp_height, "N/m, trunk height stiffness (HyQ; scaled by mass)");
    v("kd_height", kd_height, "N s/m, trunk height damping (HyQ; scaled by mass)");
    v("kd_speed", kd_speed, "N s/m, forward/lateral velocity damping toward the command (HyQ; scaled by mass)");
    v("speed_loop", speed_loop,
      "add the speed loop: the forward force kd_speed (V - v) gets kd_speed / speed_loop_time x the integral of the "
      "shortfall from the commanded speed (off by default: see gait/trot_controller.h)");
    v("speed_loop_time", speed_loop_time, "s, the speed loop's integral time (HyQ; scaled by time)");
    v("speed_loop_limit", speed_loop_limit, "the speed loop's integral force at most this fraction of the weight");
    v("kp_yaw", kp_yaw, "Nm/rad, heading hold");
    v("kd_yaw", kd_yaw, "Nm s/rad, yaw rate damping");
    v("wrench_length", wrench_length,
      "m, the stance force distribution weighs a moment error against a force error as force x this length "
      "(HyQ 1 m; scaled with the robot's standing leg height, gait/robot_defaults.h)");
    v("contact_force", contact_force, "N, normal force above which a foot counts as in stance");
    v("gain_phase", gain_phase, "estimator | wcpg: the phase that schedules the gains");
    v("max_foot_accel", max_foot_accel, "m/s^2, clamp of the WCPG foot acceleration fed to InvDyn");
    v("kinematic_adjustment", kinematic_adjustment, "0..1, rotate foot targets by this fraction of roll/pitch");
    v("inverse_dynamics", inverse_dynamics, "include the inverse-dynamics feed-forward term");
  }
  bool IsValid(std::string* why) const;
};

/// What the controller did on its last tick (for logs and tests).
struct TrotDiagnostics {
  std::array<double, kNumLegs> wcpg_phase{}, gain_phase{};
  std::array<bool, kNumLegs> stance_cmd{}, contact{};
  double phase_error = 0;  ///< rad, estimator phase - WCPG phase of leg LF, wrapped to (-pi, pi]
  double frequency = 0;    ///< Hz, estimated stride frequency
  int ik_unreachable = 0, ik_clamped = 0;  ///< legs this tick
  double speed_loop_force = 0;  ///< N, the speed loop's integral force along the heading
  SimTK::Vector q_des, qd_des, tau_ff;
};

class TrotController {
 public:
  /// The phase estimator's settings are params.estimator.
  TrotController(std::shared_ptr<const RobotModel> model, const TrotPolicy& policy, const TrotParams& params = {});

  /// Call once with the plant standing in its start posture (sets heading and height targets).
  void Reset(const Plant& plant);
  /// Joint torques (Nm, plant joint order) for this tick; call exactly once per control period.
  /// Measures the plant exactly (MeasureRobot) and calls Compute(measurement, plant).
  const SimTK::Vector& Compute(const Plant& plant);
  /// The same from a given measurement; `plant` serves only as the dynamics model (its state
  /// is where inverse dynamics and Jacobians are evaluated) and for the control period.
  const SimTK::Vector& Compute(const RobotMeasurement& m, const Plant& plant);

  /// The speed (m/s) the speed loop holds (TrotParams::speed_loop): the task's commanded
  /// speed, where it is not the policy's V (a learned or generalised policy's V is a parameter
  /// like L).  Negative: the policy's V (the default).  Ramped in like V.
  void SetSpeedCommand(double speed) { speed_command_ = speed; }
  const TrotDiagnostics& Diagnostics() const { return diag_; }
  const Legs& LegSet() const { return legs_; }
  const TrotPolicy& Policy() const { return policy_; }
  const Wcpg& Cpg() const { return wcpg_; }
  /// The WCPG origin of each leg (m, in the base frame): StartFootPositions (gait/robot_defaults.h).
  const Eigen::Vector3d& Origin(int leg) const { return origin_[leg]; }
  /// Joint angles (plant joint order) that put every foot at its origin: the start posture.
  SimTK::Vector StartPosture(const Plant& plant) const;

 private:
  std::shared_ptr<const RobotModel> model_;
  Legs legs_;
  TrotPolicy policy_;
  TrotParams params_;
  PhaseEstimatorParams est_params_;
  GainPhase gain_phase_ = GainPhase::kEstimator;
  RobotMeasurement meas_;
  Wcpg wcpg_;
  PhaseEstimator estimator_;
  double mass_scale_ = 1;
  std::array<Eigen::Vector3d, kNumLegs> origin_;
  double t_ = 0, yaw0_ = 0, z0_ = 0, ramp_ = -1;
  double speed_integral_ = 0;  // m, ∫ (v_loop − v) dt of the speed loop
  // The speed loop's force per metre of integral (N/m) and the integral's bound (m), set by Reset.
  double speed_loop_gain_ = 0, speed_integral_cap_ = 0;
  double speed_command_ = -1;  // m/s, SetSpeedCommand
  SimTK::Vector tau_;
  TrotDiagnostics diag_;
  // Per-tick scratch, sized by Reset (no allocation in Compute): stance flags per plant foot,
  // the legs' joint accelerations as mobility rates, and the scheduled joint gains.
  std::vector<bool> stance_;
  SimTK::Vector udot_;
  Eigen::VectorXd kp_, kd_;
  StaticStance stance_solve_;  ///< the stance inverse dynamics' answer and scratch, reused per tick
  StanceScratch stance_scratch_;
};

}  // namespace gaitlab
