// Analytic inverse kinematics of a three-joint (HAA, HFE, KFE) quadruped leg, with the leg's
// geometry read from the loaded RobotModel: no robot's numbers are written here.
//
// Frames.  B is the frame of the model's root body (the trunk / base: Plant::BasePose() is
// X_GB).  Every vector of this file is expressed in B, in metres; F is the centre of the foot's
// contact sphere (the point Plant::FootPosition() reports in G).  Joint angles are in rad with
// the URDF signs.  v_BF, a_BF are the velocity and acceleration of F *relative to B*, i.e. the
// time derivatives of p_BF taken in B (not the foot's motion in the world).
//
// Geometry.  Walking from the foot's body to the root must meet exactly three 1-DoF revolute
// (or continuous) joints; from the root they are HAA, HFE and KFE.  At q = 0 the HFE and KFE
// axes must be parallel (or antiparallel) and the HAA axis perpendicular to them, each within
// 1e-3 rad (a URDF writing π/2 as 1.5708 still loads; the small remaining skew is removed by
// Newton polishing, below).  With e_x = HAA axis, e_y = HFE axis, e_z = e_x × e_y, all taken at
// q = 0, the leg is
//
//     p_BF = p_BHaa + R_x(q_haa) ( b + R_y(q_hfe) ( t + R_y(±q_kfe) s ) )
//
// where b is the HFE axis offset from the HAA origin plus the foot's constant offset along e_y
// (the *lateral offset* b_y: HyQ 0, ANYmal B about 0.13 m), and t (thigh: HFE → KFE) and s
// (shank: KFE → foot centre) are the in-plane vectors perpendicular to e_y, offsets included.
//
// Ik, in closed form:
//   1. HAA: the target's projection perpendicular to e_x must lie on the circle of radius
//      |b_y| about the HAA axis after rotating the leg plane: q_haa = atan2(r_z, r_y) −
//      atan2(h, b_y), with h = ±√(r_y² + r_z² − b_y²) the height of the leg plane's foot below
//      the HAA axis.  The sign of h (the leg hangs down rather than up) is taken from the
//      home pose.
//   2. HFE/KFE: a planar two-link problem in the leg plane: the knee from the law of cosines
//      on |t|, |s| and the distance D from the HFE axis to the target, the hip from the
//      direction of the target.  The knee bends to the side it bends to at the model's home
//      pose (HyQ: front knees backward, hind knees forward; ANYmal B at q = 0: the "X"
//      configuration, knees toward the trunk centre).  Pass knee = ±1 to override.
//   3. Each angle is taken as the 2π-equivalent nearest the home pose (inside the joint limits
//      if one is), then polished by at most two Newton steps on Fk when the axes were only
//      approximately perpendicular/parallel (skew above 1e-12 rad; below it the step is
//      skipped and the closed form meets Fk to ~1e-13 m: HyQ's π/2 written to 12 digits).
//
// Unreachable targets.  A target closer to the HAA axis than |b_y| ("inside the hip"), or
// whose in-plane distance D from the HFE axis is above |t| + |s| ("too far") or below
// ||t| − |s|| ("too close"), is moved onto that boundary: radially in the leg plane (the
// knee fully stretched or fully folded), keeping the HAA angle the target asks for.  This is
// the nearest workspace point when b_y = 0 and close to it otherwise.  reachable = false then.
// Angles outside the URDF limits are clamped into them and clamped = true.  error is the
// distance left between Fk(q) and the requested target, in m.  These are results, not
// exceptions: the controller commands q either way and may count the flags.
//
// Rates.  JointRates solves J q̇ = v_BF and JointAccelerations J q̈ = a_BF − J̇ q̇ (J̇ q̇ in
// closed form from the joint axes and origins).  Near a singularity (stretched or folded
// knee, foot on the HAA axis) the solve is damped: each singular value σ of J below
// σ₀ = kSingularFraction · (|t| + |s|) is inverted as σ / σ₀² instead of 1 / σ, so q̇ stays
// bounded by |v| / σ₀; away from singularities (all σ ≥ σ₀) the solve is exact.
//
// Cost.  Fk, Jacobian, Ik, JointRates and JointAccelerations use fixed-size Eigen types only:
// no heap allocation, safe for every control tick and for parallel rollouts (the objects are
// immutable after construction).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "gait/wcpg.h"
#include "lib/error.h"
#include "plant/robot_model.h"

namespace gaitlab {

/// Outcome of LegKinematics::Ik.  Not an error: q is always a usable, in-limit command.
struct IkResult {
  bool reachable = true;  ///< false: the target was outside the leg's workspace and was moved
                          ///< onto its boundary (see header notes)
  bool clamped = false;   ///< true: at least one angle was clamped into its URDF limits
  double error = 0;       ///< m, |Fk(q) − target| left after both corrections
  bool ok() const { return reachable && !clamped; }
};

/// The leg's geometry as extracted from the model; all vectors in B at q = 0 (m).
struct LegGeometry {
  Eigen::Vector3d p_BHaa = Eigen::Vector3d::Zero();  ///< HAA joint origin (a point on its axis)
  Eigen::Vector3d p_BHfe = Eigen::Vector3d::Zero();  ///< HFE joint origin
  Eigen::Vector3d p_BKfe = Eigen::Vector3d::Zero();  ///< KFE joint origin
  Eigen::Vector3d p_BF0 = Eigen::Vector3d::Zero();   ///< foot sphere centre
  Eigen::Vector3d axis_haa = Eigen::Vector3d::UnitX();  ///< unit HAA axis (e_x)
  Eigen::Vector3d axis_hfe = Eigen::Vector3d::UnitY();  ///< unit HFE axis
  Eigen::Vector3d axis_kfe = Eigen::Vector3d::UnitY();  ///< unit KFE axis (±axis_hfe)
  double kfe_sign = 1;        ///< +1: KFE axis parallel to the HFE axis, −1: antiparallel
  double lateral_offset = 0;  ///< m, b_y: foot offset from the HAA origin along the HFE axis
  double thigh_length = 0;    ///< m, |t|: in-plane distance HFE axis → KFE axis
  double shank_length = 0;    ///< m, |s|: in-plane distance KFE axis → foot centre
  double max_reach = 0;       ///< m, |t| + |s|: largest in-plane distance HFE axis → foot
  double min_reach = 0;       ///< m, ||t| − |s||: smallest one
  int knee = 1;   ///< knee bend used by Ik: sign of the thigh→shank angle about e_y
  int hip = 1;    ///< side of the HAA axis the leg hangs on: sign of h along e_z
};

/// Kinematics of one leg: the chain from the root body to one foot of a RobotModel.
/// Immutable after construction; copyable; no reference to the model is kept.
class LegKinematics {
 public:
  /// Singular values of J below this fraction of max_reach (m/rad) are damped (header notes).
  static constexpr double kSingularFraction = 0.01;

  /// Builds the leg ending at model.feet[foot].  knee = 0 takes the knee direction from the
  /// model's home pose; +1/−1 forces it.  Throws Error naming the robot, foot and joint when
  /// the chain is not three revolute joints HAA ⟂ HFE ∥ KFE, or is degenerate.
  LegKinematics(const RobotModel& model, int foot, int knee = 0);

  // ---- description ----
  const std::string& FootLink() const { return foot_link_; }
  int Foot() const { return foot_; }  ///< index into RobotModel::feet (= Plant foot index)
  /// Joint names, HAA, HFE, KFE.
  const std::array<std::string, 3>& JointNames() const { return joint_names_; }
  /// Indices of HAA, HFE, KFE in RobotModel::JointBodies() order (= Plant joint indices).
  const std::array<int, 3>& JointIndices() const { return joint_index_; }
  const LegGeometry& Geometry() const { return geo_; }
  const Eigen::Vector3d& Lower() const { return lower_; }  ///< rad, URDF limits
  const Eigen::Vector3d& Upper() const { return upper_; }
  const Eigen::Vector3d& HomeJoints() const { return q_home_; }  ///< rad, model home pose
  /// p_BF at the home pose: the leg's nominal foot position (the WCPG origin).
  const Eigen::Vector3d& HomeFoot() const { return p_home_; }

  // ---- kinematics (no allocation) ----
  /// Foot sphere centre p_BF (m, in B) at joint angles q (HAA, HFE, KFE).
  Eigen::Vector3d Fk(const Eigen::Vector3d& q) const;
  /// ∂p_BF/∂q (m/rad), columns HAA, HFE, KFE.
  Eigen::Matrix3d Jacobian(const Eigen::Vector3d& q) const;
  /// v_BF = J q̇ (m/s).
  Eigen::Vector3d FootVelocity(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const;
  /// J̇ q̇ (m/s²): the foot acceleration at q̈ = 0.
  Eigen::Vector3d JdotQdot(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const;
  /// a_BF = J q̈ + J̇ q̇ (m/s²).
  Eigen::Vector3d FootAcceleration(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                   const Eigen::Vector3d& qdd) const;

  /// Joint angles placing the foot at p_BF (header notes).  *q is written in every case.
  IkResult Ik(const Eigen::Vector3d& p_BF, Eigen::Vector3d* q) const;
  /// q̇ (rad/s) with J(q) q̇ = v_BF (damped near singularities).
  Eigen::Vector3d JointRates(const Eigen::Vector3d& q, const Eigen::Vector3d& v_BF) const;
  /// q̈ (rad/s²) with J(q) q̈ + J̇(q, q̇) q̇ = a_BF (damped near singularities).
  Eigen::Vector3d JointAccelerations(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                     const Eigen::Vector3d& a_BF) const;
  /// Both at once, the leg's chain, Jacobian and its SVD computed once (what the controller
  /// calls every tick): *qd = JointRates(q, v_BF), *qdd = JointAccelerations(q, *qd, a_BF).
  void JointRatesAndAccelerations(const Eigen::Vector3d& q, const Eigen::Vector3d& v_BF, const Eigen::Vector3d& a_BF,
                                  Eigen::Vector3d* qd, Eigen::Vector3d* qdd) const;
  /// Ik(p_BF, q) and then JointRatesAndAccelerations(*q, v_BF, a_BF, qd, qdd), the leg's chain at
  /// the IK's answer evaluated once for both (bit-identical to the two calls).
  IkResult IkRatesAndAccelerations(const Eigen::Vector3d& p_BF, const Eigen::Vector3d& v_BF,
                                   const Eigen::Vector3d& a_BF, Eigen::Vector3d* q, Eigen::Vector3d* qd,
                                   Eigen::Vector3d* qdd) const;

 private:
  struct Chain {  // joint origins o, current axes w and the foot p, all in B at some q
    Eigen::Vector3d o[3], w[3], p;
  };
  Chain Evaluate(const Eigen::Vector3d& q) const;
  IkResult Ik(const Eigen::Vector3d& p_BF, Eigen::Vector3d* q, Chain* chain) const;  // *chain at the answer
  void RatesAndAccelerations(const Chain& c, const Eigen::Vector3d& v_BF, const Eigen::Vector3d& a_BF,
                             Eigen::Vector3d* qd, Eigen::Vector3d* qdd) const;
  // J^-1 into *J_inv when J's smallest singular value is provably >= sigma0_ (no SVD needed).
  bool WellConditioned(const Eigen::Matrix3d& J, Eigen::Matrix3d* J_inv) const;
  Eigen::Vector3d Solve(const Eigen::Matrix3d& J, const Eigen::Vector3d& b) const;
  Eigen::Vector3d Solve(const Eigen::JacobiSVD<Eigen::Matrix3d>& svd, const Eigen::Vector3d& b) const;
  Eigen::Vector3d JdotQdot(const Chain& c, const Eigen::Vector3d& qd) const;
  double NearHome(int joint, double angle) const;

  std::string foot_link_;
  int foot_ = -1;
  std::array<std::string, 3> joint_names_;
  std::array<int, 3> joint_index_{};
  LegGeometry geo_;
  Eigen::Vector3d lower_, upper_, q_home_, p_home_;
  // IK frame and constants (see header notes): e_x, e_y, e_z orthonormal; b = (b_x, b_y, b_z);
  // in-plane 2-vectors use coordinates (along e_z, along e_x).
  Eigen::Vector3d ex_, ey_, ez_;
  Eigen::Vector3d a_, l3_, lf_;  // HAA→HFE, HFE→KFE, KFE→foot origins at q = 0 (Fk)
  double bx_ = 0, by_ = 0, bz_ = 0;
  Eigen::Vector2d t_, s_;
  double angle_t_ = 0, angle_s_ = 0;
  Eigen::Vector2d w_home_dir_;  // in-plane direction HFE axis → foot at home
  bool needs_polish_ = false;   // axes only approximately perpendicular/parallel
  double sigma0_ = 0;
};

/// The four legs of a quadruped in the order of gait/wcpg.h: LF, RF, LH, RH, found from the
/// feet's positions at the home pose relative to their centroid (front = +x of B, left = +y).
class Legs {
 public:
  /// Throws Error naming the robot unless it has exactly four feet, one per quadrant, each on
  /// a valid three-joint leg.  knee[i] as in LegKinematics (0 = from the home pose).
  explicit Legs(const RobotModel& model, const std::array<int, kNumLegs>& knee = {});

  const LegKinematics& leg(int leg) const { return legs_[leg]; }
  /// Index of the leg's foot in RobotModel::feet (= Plant foot index).
  int Foot(int leg) const { return legs_[leg].Foot(); }
  /// Plant joint indices of the leg's HAA, HFE, KFE.
  const std::array<int, 3>& Joints(int leg) const { return legs_[leg].JointIndices(); }
  /// p_BF at the home pose (m, in B): the leg's nominal foot position, the WCPG origin.
  const Eigen::Vector3d& HomeFoot(int leg) const { return legs_[leg].HomeFoot(); }

  /// The leg's three angles out of a full joint vector (SimTK::Vector, Eigen::VectorXd,
  /// std::vector<double>: anything indexable with operator[]), in Plant joint order.
  template <class V>
  Eigen::Vector3d Gather(int leg, const V& all) const {
    const auto& j = Joints(leg);
    return {all[j[0]], all[j[1]], all[j[2]]};
  }
  /// Writes the leg's three values into a full joint vector.
  template <class V>
  void Scatter(int leg, const Eigen::Vector3d& values, V* all) const {
    const auto& j = Joints(leg);
    for (int k = 0; k < 3; ++k) (*all)[j[k]] = values[k];
  }

 private:
  std::vector<LegKinematics> legs_;  // kNumLegs, in leg order
};

}  // namespace gaitlab
