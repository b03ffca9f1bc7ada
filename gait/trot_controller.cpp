#include "gait/trot_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lib/math.h"
#include "gait/robot_defaults.h"
#include "plant/statics.h"

namespace gaitlab {

using SimTK::Rotation;
using SimTK::Vec3;
using SimTK::Vector;

bool TrotParams::IsValid(std::string* why) const {
  auto fail = [why](const std::string& t) {
    if (why) *why = t;
    return false;
  };
  auto nonneg = [](double x) { return std::isfinite(x) && x >= 0; };
  if (!nonneg(speed_ramp)) return fail("trot.speed_ramp must be >= 0 s");
  if (!nonneg(kp_height) || !nonneg(kd_height) || !nonneg(kd_speed) || !nonneg(kp_yaw) || !nonneg(kd_yaw))
    return fail("trot gains (kp_height, kd_height, kd_speed, kp_yaw, kd_yaw) must be >= 0");
  if (!(std::isfinite(wrench_length) && wrench_length > 0)) return fail("trot.wrench_length must be > 0 m");
  if (!nonneg(speed_loop_time)) return fail("trot.speed_loop_time must be >= 0 s");
  if (!nonneg(speed_loop_limit)) return fail("trot.speed_loop_limit must be >= 0");
  if (!nonneg(contact_force)) return fail("trot.contact_force must be >= 0 N");
  GainPhase g;
  if (!ParseGainPhase(gain_phase, &g)) return fail("trot.gain_phase must be estimator or wcpg");
  if (!(max_foot_accel > 0) || !std::isfinite(max_foot_accel)) return fail("trot.max_foot_accel must be > 0");
  if (!(kinematic_adjustment >= 0 && kinematic_adjustment <= 1))
    return fail("trot.kinematic_adjustment must be in [0, 1]");
  return true;
}

bool ParseGainPhase(const std::string& name, GainPhase* out) {
  if (name == "estimator") *out = GainPhase::kEstimator;
  else if (name == "wcpg") *out = GainPhase::kWcpg;
  else return false;
  return true;
}

TrotController::TrotController(std::shared_ptr<const RobotModel> model, const TrotPolicy& policy,
                               const TrotParams& params)
    : model_(std::move(model)), legs_(*model_), policy_(policy), params_(params), est_params_(params.estimator),
      wcpg_(policy.wcpg), estimator_(params.estimator) {
  RequireValid(params_);
  RequireValid(policy_.wcpg, "wcpg");
  RequireValid(policy_.gains, "gains");
  ParseGainPhase(params_.gain_phase, &gain_phase_);
  // The estimator starts at the policy's frequency (Reset), so it must lie in its range.
  if (!(policy_.wcpg.f >= est_params_.f_min && policy_.wcpg.f <= est_params_.f_max)) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "wcpg.f = %g Hz is outside the phase estimator's range [%g, %g] Hz",
                  policy_.wcpg.f, est_params_.f_min, est_params_.f_max);
    throw Error(msg);
  }
  mass_scale_ = model_->TotalMass() / kHyqMass;
  origin_ = StartFootPositions(legs_);
}

SimTK::Vector TrotController::StartPosture(const Plant& plant) const {
  SimTK::Vector q(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) q[j] = model_->home_pose[j];
  for (int i = 0; i < kNumLegs; ++i) {
    Eigen::Vector3d ql;
    legs_.leg(i).Ik(origin_[i], &ql);
    legs_.Scatter(i, ql, &q);
  }
  return q;
}

void TrotController::Reset(const Plant& plant) {
  MeasureRobot(plant, legs_, params_.contact_force, &meas_);
  yaw0_ = meas_.rpy.yaw;
  z0_ = meas_.X_GB.p()[2] - meas_.ground_height;  // above the ground under the trunk
  t_ = 0;
  ramp_ = -1;
  speed_integral_ = 0;
  if (params_.speed_loop_time > 0) {
    speed_loop_gain_ = mass_scale_ * params_.kd_speed / params_.speed_loop_time;
    speed_integral_cap_ =
        params_.speed_loop_limit * model_->TotalMass() * plant.Params().sim.gravity / speed_loop_gain_;
  }
  wcpg_.SetParams(policy_.wcpg);
  wcpg_.Reset();
  PhaseEstimatorParams ep = est_params_;
  ep.f0 = policy_.wcpg.f;
  estimator_ = PhaseEstimator(ep);
  tau_ = Vector(plant.NumJoints(), 0.0);
  diag_.q_des = meas_.q;
  diag_.qd_des = Vector(plant.NumJoints(), 0.0);
  diag_.tau_ff = Vector(plant.NumJoints(), 0.0);
  stance_.assign(plant.NumFeet(), false);
  udot_ = Vector(plant.NumMobilities(), 0.0);
  kp_ = kd_ = Eigen::VectorXd::Zero(plant.NumJoints());
}

const Vector& TrotController::Compute(const Plant& plant) {
  MeasureRobot(plant, legs_, params_.contact_force, &meas_);
  return Compute(meas_, plant);
}

const Vector& TrotController::Compute(const RobotMeasurement& m, const Plant& plant) {
  const double dt = plant.Params().sim.control_period;
  // ---- the measurement ----
  const SimTK::Transform& X_GB = m.X_GB;
  const SimTK::SpatialVec& V_GB = m.V_GB;
  const Rpy& rpy = m.rpy;
  const Vector& q = m.q;
  const Vector& qd = m.qd;
  const std::array<bool, kNumLegs>& contact = m.contact;
  const int nj = plant.NumJoints();
  Require(tau_.size() == nj && udot_.size() == plant.NumMobilities(), "TrotController: Compute before Reset");
  std::vector<bool>& stance = stance_;
  for (int i = 0; i < kNumLegs; ++i) stance[legs_.Foot(i)] = contact[i];

  // ---- WCPG, with the step length and speed ramped in ----
  const double ramp = params_.speed_ramp > 0 ? std::min(1.0, t_ / params_.speed_ramp) : 1.0;
  if (ramp != ramp_) {
    WcpgParams p = policy_.wcpg;
    p.L *= ramp;
    p.V *= ramp;
    wcpg_.SetParams(p);
    ramp_ = ramp;
  }
  wcpg_.Step(dt, contact);
  estimator_.Update(dt, rpy.roll, contact[0]);

  // Horizontal frame H: the base's heading, gravity-aligned. R_BH maps H vectors into B.
  const Rotation R_GH(rpy.yaw, SimTK::ZAxis);
  const Rotation R_BH = ~X_GB.R() * R_GH;
  const double k = params_.kinematic_adjustment;
  // Targets move with the base (k = 0) or keep the ellipse gravity-aligned (k = 1).
  Eigen::Matrix3d R_target = Eigen::Matrix3d::Identity();
  if (k > 0) {
    const Rotation R = R_BH * Rotation(SimTK::BodyRotationSequence, (1 - k) * rpy.roll, SimTK::XAxis,
                                       (1 - k) * rpy.pitch, SimTK::YAxis);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R_target(r, c) = R[r][c];
  }
  // ---- IK per leg ----
  // Targets and gains go straight into the diagnostics' and scratch vectors (sized by Reset).
  Vector& q_des = diag_.q_des;
  Vector& qd_des = diag_.qd_des;
  Vector& udot = udot_;
  q_des = q;
  qd_des = 0;
  udot = 0;
  diag_.ik_unreachable = diag_.ik_clamped = 0;
  const bool use_est = gain_phase_ == GainPhase::kEstimator;
  JointGains jg;
  Eigen::VectorXd& kp = kp_;
  Eigen::VectorXd& kd = kd_;
  kp.setZero();
  kd.setZero();
  double* q_des_data = VectorData(q_des);
  double* qd_des_data = VectorData(qd_des);
  double* udot_data = VectorData(udot);
  for (int i = 0; i < kNumLegs; ++i) {
    const FootCommand& cmd = wcpg_.foot(i);
    const LegKinematics& leg = legs_.leg(i);
    Eigen::Vector3d a_OF = cmd.a_OF_H;
    const double an = a_OF.norm();
    if (an > params_.max_foot_accel) a_OF *= params_.max_foot_accel / an;
    const Eigen::Vector3d p_B = origin_[i] + R_target * cmd.p_OF_H;
    Eigen::Vector3d ql, qdl, qddl;
    const IkResult ik = leg.IkRatesAndAccelerations(p_B, R_target * cmd.v_OF_H, R_target * a_OF, &ql, &qdl, &qddl);
    diag_.ik_unreachable += !ik.reachable;
    diag_.ik_clamped += ik.clamped;
    const auto& joints = legs_.Joints(i);
    for (int c = 0; c < 3; ++c) {
      q_des_data[joints[c]] = ql[c];
      qd_des_data[joints[c]] = qdl[c];
      udot_data[plant.JointU(joints[c])] = qddl[c];
    }
    // Gains at this leg's phase.
    const double phase = use_est ? estimator_.LegPhase(i) : wcpg_.Phase(i);
    policy_.gains.Evaluate(phase, &jg);
    for (int c = 0; c < 3; ++c) {
      kp[legs_.Joints(i)[c]] = std::max(0.0, jg.kp[c]);
      kd[legs_.Joints(i)[c]] = std::max(0.0, jg.kd[c]);
    }
    diag_.wcpg_phase[i] = wcpg_.Phase(i);
    diag_.gain_phase[i] = phase;
    diag_.stance_cmd[i] = cmd.stance;
    diag_.contact[i] = contact[i];
  }

  // ---- trunk stabilisation wrench (in H, then G), moments about the base origin ----
  const Vec3 w_H = ~R_GH * V_GB[0], v_H = ~R_GH * V_GB[1];
  const GainPolicy& g = policy_.gains;
  const Vec3 M_H(g.kp_roll * (0 - rpy.roll) - g.kd_roll * w_H[0], g.kp_pitch * (0 - rpy.pitch) - g.kd_pitch * w_H[1],
                 params_.kp_yaw * WrapPi(yaw0_ - rpy.yaw) - params_.kd_yaw * w_H[2]);
  // Forward speed: the RCF's damping toward V, plus (TrotParams::speed_loop) the integral of the
  // shortfall from the commanded speed (SetSpeedCommand), its force capped at speed_loop_limit x
  // the weight.
  const double v_cmd = policy_.wcpg.V * ramp;
  double f_loop = 0;
  if (params_.speed_loop && params_.speed_loop_time > 0) {
    const double v_loop = (speed_command_ >= 0 ? speed_command_ : policy_.wcpg.V) * ramp;
    speed_integral_ = std::clamp(speed_integral_ + dt * (v_loop - v_H[0]), -speed_integral_cap_, speed_integral_cap_);
    f_loop = speed_loop_gain_ * speed_integral_;
  }
  const Vec3 F_H(mass_scale_ * params_.kd_speed * (v_cmd - v_H[0]) + f_loop, mass_scale_ * params_.kd_speed * (0 - v_H[1]),
                 mass_scale_ * (params_.kp_height * (z0_ - (X_GB.p()[2] - m.ground_height)) -
                                params_.kd_height * (v_H[2] - (m.ground_dhdx * V_GB[1][0] + m.ground_dhdy * V_GB[1][1]))));
  const SimTK::SpatialVec W_G(R_GH * M_H, R_GH * F_H);

  // ---- InvDyn with the trunk load and the stabilisation wrench on the stance feet ----
  Vector& tau_ff = diag_.tau_ff;
  if (params_.inverse_dynamics) {
    SolveStanceDynamics(plant, udot, stance, W_G, params_.wrench_length, &stance_solve_, &stance_scratch_);
    tau_ff = stance_solve_.joint_torques;
  } else {
    tau_ff = 0;
  }
  // Element access through SimTK's Vector operator[] is an out-of-line, index-checked call:
  // the sum runs over the contiguous data.
  const double *ff = &tau_ff[0], *qs = &q_des[0], *qds = &qd_des[0], *qm = &q[0], *qdm = &qd[0];
  double* tau = &tau_[0];
  for (int j = 0; j < nj; ++j) tau[j] = ff[j] + kp[j] * (qs[j] - qm[j]) + kd[j] * (qds[j] - qdm[j]);

  diag_.speed_loop_force = f_loop;
  diag_.phase_error = WrapPi(estimator_.LegPhase(0) - wcpg_.Phase(0));
  diag_.frequency = estimator_.frequency();
  t_ += dt;
  return tau_;
}

}  // namespace gaitlab
